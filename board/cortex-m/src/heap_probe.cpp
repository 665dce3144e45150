// Calls malloc, which an image must never do: the runtime's trap reports it (exit code 4), and
// check-no-heap must fail this image (ctest expects both).
#include <cstdlib>

#include "ntrfc/cm/runtime.hpp"

int main() {
  ntrfc::cm::Line().s("heap probe: calling malloc").end();
  void* volatile p = std::malloc(16);
  return p != nullptr ? ntrfc::cm::kPass : ntrfc::cm::kCheckFailed;
}
