// The control step allocates nothing after initialisation: every allocation made by the
// process is counted through replaced malloc/calloc/realloc and operator new, and the count
// over 20,000 ticks of the board runtime (the 1P laboratory) must be zero.
#include <cstdlib>

#include <gtest/gtest.h>

#include "../support/alloc_counter.hpp"
#include "ntrfc/sim/lab_1p.hpp"

using ntrfc::test::start_counting_allocations;
using ntrfc::test::stop_counting_allocations;

namespace {

template <class S>
long allocations_over_ticks(int ticks) {
  using namespace ntrfc;
  sim::Lab1P<S> lab(sim::Scenario1P{});  // the paper's scenario, built in code
  EXPECT_TRUE(lab.ok());
  long during_ticks = 0;
  for (int k = 0; k < ticks; ++k) {
    start_counting_allocations();
    lab.control();  // the board runtime's tick: devices, supervisor, controller, command
    during_ticks += stop_counting_allocations();
    lab.advance();
  }
  EXPECT_TRUE(lab.plant().in_contact());  // free motion, the transition and contact all exercised
  EXPECT_EQ(lab.runtime().phase(), hal::RuntimePhase::kRunning);
  return during_ticks;
}

TEST(NoAlloc, HookCountsAllocations) {
  // The hook itself works: an allocation while counting is seen.
  start_counting_allocations();
  void* volatile p = std::malloc(64);
  const long n = stop_counting_allocations();
  std::free(p);
  EXPECT_GE(n, 1);
}

TEST(NoAlloc, BoardTickAllocatesNothingDouble) { EXPECT_EQ(allocations_over_ticks<double>(20000), 0); }
TEST(NoAlloc, BoardTickAllocatesNothingFloat) { EXPECT_EQ(allocations_over_ticks<float>(20000), 0); }

}  // namespace
