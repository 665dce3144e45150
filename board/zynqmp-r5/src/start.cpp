// From the reset handler (startup.S): the constructors, main, its return value as the exit status.
#include "ntrfc/r5/runtime.hpp"

extern "C" {
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();

[[noreturn]] void ntrfc_r5_start() {
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  ntrfc::r5::uart_init();
  ntrfc::r5::exit(main());
}
}
