// The control step allocates nothing after initialisation: every allocation made by the
// process is counted through replaced malloc/calloc/realloc and operator new, and the count
// over 20,000 control ticks must be zero.
#include <cstdlib>

#include <gtest/gtest.h>

#include "../support/alloc_counter.hpp"
#include "ntrfc/controller.hpp"
#include "ntrfc/hal/control_tick.hpp"
#include "ntrfc/identity_kinematics.hpp"
#include "ntrfc/sim/devices_1p.hpp"

using ntrfc::test::start_counting_allocations;
using ntrfc::test::stop_counting_allocations;

namespace {

template <class S>
long allocations_over_ticks(int ticks) {
  using namespace ntrfc;
  using Controller = NtrfcController<S, IdentityKinematics<S, 1>>;
  sim::Plant1P plant(sim::Plant1PParams{}, 1e-4);
  sim::SimClock clock;
  sim::ScriptedMaster1P<S> master(clock, sim::RateProfile{});
  sim::PlantForceSensor1P<S> ft(plant);
  sim::PlantActuator1P<S> act(plant);
  Controller c;
  typename Controller::Params p;
  p.law.K_F(0) = S(-0.0225);
  p.servo.kP(0) = S(500);
  p.servo.kD(0) = S(75);
  EXPECT_EQ(c.configure(p), ConfigStatus::kOk);
  hal::ControlTick<Controller, S> tick(c, master, ft, act);
  EXPECT_TRUE(tick.start());

  long during_ticks = 0;
  for (int k = 0; k < ticks; ++k) {
    clock.t_s = k * 1e-3;
    start_counting_allocations();
    tick.tick();
    during_ticks += stop_counting_allocations();
    plant.advance(act.f_A_N(), 1e-3);
  }
  EXPECT_TRUE(plant.in_contact());  // free motion, the transition and contact all exercised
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

TEST(NoAlloc, ControlTickAllocatesNothingDouble) { EXPECT_EQ(allocations_over_ticks<double>(20000), 0); }
TEST(NoAlloc, ControlTickAllocatesNothingFloat) { EXPECT_EQ(allocations_over_ticks<float>(20000), 0); }

}  // namespace
