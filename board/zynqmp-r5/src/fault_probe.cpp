// ntrfc-r5-fault-probe: an undefined instruction, then a data abort is never reached: the
// exception must land in the runtime's handler (the vectors copied to 0x0), which names it and
// the faulting address on UART0 and exits with status 3.
#include "ntrfc/r5/runtime.hpp"

int main() {
  ntrfc::r5::Line().s("ntrfc-r5: executing an undefined instruction").out();
  __asm volatile(".word 0xE7F000F0");  // UDF #0 in ARM state
  ntrfc::r5::Line().s("ntrfc-r5: the undefined instruction returned").out();
  return 0;
}
