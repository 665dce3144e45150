// The safety supervisor's state machine and each of its watchdogs and limits, on a 1-axis and a
// 6-axis instance.
#include "ntrfc/supervisor.hpp"

#include "ntrfc/fixed.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace {

using namespace ntrfc;
using Sup1 = Supervisor<double, 1, 1>;
using Sup6 = Supervisor<double, 6, 6>;

template <class S>
void bring_to_enabled(S& s, typename S::Inputs& in) {
  ASSERT_TRUE(s.enable());
  s.update(in);
  ASSERT_TRUE(s.drives_enabled());
  s.update(in);
  ASSERT_EQ(s.state(), SupervisorState::kEnabled);
}

Sup1::Limits limits1() {
  Sup1::Limits l;
  l.contact_force_max = 20;
  l.ft_range.setConstant(100);
  l.theta_min.setConstant(-0.1);
  l.theta_max.setConstant(0.5);
  l.thetadot_max.setConstant(1.0);
  l.following_error_max.setConstant(0.05);
  return l;
}

TEST(Supervisor, StartsDisabledAndPassesNothingUntilEnabled) {
  Sup1 s(limits1());
  Sup1::Inputs in;
  in.xdot_C(0) = 0.1;
  EXPECT_EQ(s.state(), SupervisorState::kDisabled);
  EXPECT_EQ(s.update(in)(0), 0.0);
  EXPECT_TRUE(s.stop_motion());
  EXPECT_FALSE(s.drives_enabled());  // not from disabled
  ASSERT_TRUE(s.enable());
  EXPECT_EQ(s.update(in)(0), 0.0);   // enabling: still nothing
  ASSERT_TRUE(s.drives_enabled());
  // Enabled: the command ramps up over hold_ramp_s (a step never reaches the arm at once).
  double last = 0;
  for (int k = 0; k < 100; ++k) last = s.update(in)(0);
  EXPECT_NEAR(last, 0.1, 1e-9);
  EXPECT_FALSE(s.stop_motion());
  EXPECT_EQ(s.count(StopReason::kEnableRequested), 1u);
  EXPECT_EQ(s.count(StopReason::kDrivesEnabled), 1u);
}

TEST(Supervisor, MasterTimeoutHoldsWithTheCommandRampedToZeroWithin100ms) {
  Sup1 s(limits1());
  Sup1::Inputs in;
  in.xdot_C(0) = 0.1;
  bring_to_enabled(s, in);
  for (int k = 0; k < 200; ++k) s.update(in);
  in.master = LinkStatus::kStale;  // the link device keeps the last command
  int k = 0;
  double cmd = 1;
  for (; k < 1000 && cmd > 0; ++k) cmd = s.update(in)(0);
  EXPECT_EQ(s.state(), SupervisorState::kHolding);
  EXPECT_EQ(s.last_reason(), StopReason::kMasterTimeout);
  EXPECT_LE(k, 20 + 1 + 100 + 1);  // timeout, then 100 ms of ramp
  EXPECT_FALSE(s.stop_motion());    // the NTRFC keeps running (the FMA relieves the contact)
  in.master = LinkStatus::kOk;
  s.update(in);
  EXPECT_EQ(s.state(), SupervisorState::kEnabled);
  EXPECT_EQ(s.last_reason(), StopReason::kRecovered);
  EXPECT_LT(s.update(in)(0), 0.01);  // and the command ramps up again, no step
}

struct FaultCase {
  const char* name;
  void (*inject)(Sup1::Inputs&);
  StopReason expect;
};

const FaultCase kFaults[] = {
    {"NaN force", [](Sup1::Inputs& i) { i.F_S(0) = std::numeric_limits<double>::quiet_NaN(); }, StopReason::kNonFiniteInput},
    {"Inf rate", [](Sup1::Inputs& i) { i.xdot_C(0) = std::numeric_limits<double>::infinity(); }, StopReason::kNonFiniteInput},
    {"NaN joint", [](Sup1::Inputs& i) { i.theta_A(0) = std::numeric_limits<double>::quiet_NaN(); }, StopReason::kNonFiniteInput},
    {"F/T fault bit", [](Sup1::Inputs& i) { i.ft = LinkStatus::kFault; }, StopReason::kFtFault},
    {"F/T saturated", [](Sup1::Inputs& i) { i.F_S(0) = -100; }, StopReason::kFtSaturated},
    {"heartbeat", [](Sup1::Inputs& i) { i.servo = ServoCondition::kHeartbeatLost; }, StopReason::kServoHeartbeatLost},
    {"EMCY", [](Sup1::Inputs& i) { i.servo = ServoCondition::kEmcy; }, StopReason::kServoEmcy},
    {"402 state", [](Sup1::Inputs& i) { i.servo = ServoCondition::kUnexpectedState; }, StopReason::kServoUnexpectedState},
    {"bus-off", [](Sup1::Inputs& i) { i.bus = BusCondition::kBusOff; }, StopReason::kCanBusOff},
    {"joint position", [](Sup1::Inputs& i) { i.theta_A(0) = 0.53; i.theta_C(0) = 0.53; }, StopReason::kJointPositionLimit},
    {"joint velocity", [](Sup1::Inputs& i) { i.thetadot_A(0) = 1.6; }, StopReason::kJointVelocityLimit},
    {"following error", [](Sup1::Inputs& i) { i.theta_C(0) = i.theta_A(0) + 0.06; }, StopReason::kServoFollowingError},
    {"contact force", [](Sup1::Inputs& i) { i.F_M(0) = -20.5; }, StopReason::kContactForceLimit},
    {"fixed-point saturation", [](Sup1::Inputs& i) { i.saturations = 1; }, StopReason::kNumericSaturation},
};

TEST(Supervisor, EveryFaultStopsAtOnceNamesItsReasonAndNeedsResetAndEnable) {
  for (const auto& c : kFaults) {
    Sup1 s(limits1());
    Sup1::Inputs in;
    in.xdot_C(0) = 0.1;
    in.theta_A(0) = in.theta_C(0) = 0.2;
    bring_to_enabled(s, in);
    Sup1::Inputs bad = in;
    c.inject(bad);
    EXPECT_EQ(s.update(bad)(0), 0.0) << c.name;  // the same tick
    EXPECT_EQ(s.state(), SupervisorState::kFault) << c.name;
    EXPECT_EQ(s.last_reason(), c.expect) << c.name << ": " << to_string(s.last_reason());
    EXPECT_TRUE(s.stop_motion() && s.quick_stop()) << c.name;
    EXPECT_EQ(s.count(c.expect), 1u) << c.name;
    // No timeout leaves fault, and a reset is refused while the cause is there.
    for (int k = 0; k < 2000; ++k) s.update(bad);
    EXPECT_EQ(s.state(), SupervisorState::kFault) << c.name;
    EXPECT_FALSE(s.reset()) << c.name;
    s.update(in);  // cause gone
    ASSERT_TRUE(s.reset()) << c.name;
    EXPECT_EQ(s.state(), SupervisorState::kDisabled) << c.name;
    EXPECT_EQ(s.update(in)(0), 0.0) << c.name;  // reset is not enable
    EXPECT_TRUE(s.enable()) << c.name;
  }
}

// A fixed-point supervisor with its limits left at their defaults (the scalar's largest value)
// must not saturate its own arithmetic: it would count as the controller's fault otherwise.
TEST(Supervisor, InFixedPointItsDefaultLimitsSaturateNothing) {
  using SupQ = Supervisor<Q20, 1, 1>;
  SupQ s;
  SupQ::Inputs in;
  in.xdot_C(0) = Q20(0.1);
  in.F_S(0) = in.F_M(0) = Q20(-40.0);
  in.theta_A(0) = in.theta_C(0) = Q20(0.2);
  in.thetadot_A(0) = Q20(0.005);  // at rest (a still sensor is not frozen)
  reset_fixed_overflows();
  bring_to_enabled(s, in);
  for (int k = 0; k < 1000; ++k) s.update(in);
  EXPECT_EQ(fixed_overflows(), 0u);
  EXPECT_EQ(s.state(), SupervisorState::kEnabled);
  // With limits set, a force beyond one is still found (compared without squaring 40 N).
  SupQ::Limits l;
  l.contact_force_max = Q20(30.0);
  SupQ t(l);
  SupQ::Inputs quiet = in;
  quiet.F_M(0) = Q20(0.0);
  bring_to_enabled(t, quiet);
  t.update(in);
  EXPECT_EQ(t.state(), SupervisorState::kFault);
  EXPECT_EQ(t.last_reason(), StopReason::kContactForceLimit);
  EXPECT_EQ(fixed_overflows(), 0u);
}

TEST(Supervisor, StaleSensorAndOverrunsCountTicksInARow) {
  Sup1 s(limits1());
  Sup1::Inputs in;
  bring_to_enabled(s, in);
  Sup1::Inputs stale = in;
  stale.ft = LinkStatus::kStale;
  for (int k = 0; k < 5; ++k) s.update(stale);  // tolerated: ft_stale_ticks = 5
  s.update(in);                                  // a fresh sample resets the count
  for (int k = 0; k < 5; ++k) s.update(stale);
  EXPECT_EQ(s.state(), SupervisorState::kEnabled);
  s.update(stale);
  EXPECT_EQ(s.last_reason(), StopReason::kFtStale);

  Sup1 t(limits1());
  bring_to_enabled(t, in);
  Sup1::Inputs late = in;
  late.overran = true;
  t.update(late);
  t.update(late);
  t.update(in);
  t.update(late);
  t.update(late);
  EXPECT_EQ(t.state(), SupervisorState::kEnabled);
  t.update(late);
  EXPECT_EQ(t.last_reason(), StopReason::kDeadlineOverruns);
}

TEST(Supervisor, AFrozenSensorIsAFaultOnlyWhileTheArmMoves) {
  Sup6::Limits l;
  Sup6 s(l);
  Sup6::Inputs in;
  in.F_S << 1, 2, 3, 0.1, 0.2, 0.3;
  bring_to_enabled(s, in);
  for (int k = 0; k < 2000; ++k) s.update(in);  // at rest, constant readings are fine
  EXPECT_EQ(s.state(), SupervisorState::kEnabled);
  in.thetadot_A(2) = 0.1;  // moving
  int k = 0;
  for (; k < 1000 && s.state() == SupervisorState::kEnabled; ++k) {
    in.F_S(0) += 0.001;  // five axes change, one (Fy) is stuck
    in.F_S(2) -= 0.001;
    in.F_S(3) += 1e-4;
    in.F_S(4) -= 1e-4;
    in.F_S(5) += 1e-4;
    s.update(in);
  }
  EXPECT_EQ(s.last_reason(), StopReason::kFtFrozen);
  EXPECT_EQ(k, 500);  // 0.5 s at 1 kHz
}

TEST(Supervisor, EmergencyStopFromAnyStateAndOnlyLeftWhenReleased) {
  Sup6 s;
  Sup6::Inputs in;
  bring_to_enabled(s, in);
  in.estop = true;
  s.update(in);
  EXPECT_EQ(s.state(), SupervisorState::kEmergencyStop);
  EXPECT_TRUE(s.quick_stop());
  EXPECT_FALSE(s.reset());
  in.estop = false;
  s.update(in);
  EXPECT_TRUE(s.reset());
  EXPECT_EQ(s.state(), SupervisorState::kDisabled);
  // The transition log has the whole story, newest first.
  EXPECT_EQ(s.recent(0).reason, StopReason::kReset);
  EXPECT_EQ(s.recent(1).reason, StopReason::kEmergencyStop);
  EXPECT_EQ(s.recent(1).from, SupervisorState::kEnabled);
  EXPECT_EQ(s.recent(2).reason, StopReason::kDrivesEnabled);
  EXPECT_EQ(s.transitions(), 4u);
}

TEST(Supervisor, ContactMomentLimitOnTheSixAxisInstance) {
  Sup6::Limits l;
  l.contact_force_max = 50;
  l.contact_moment_max = 5;
  Sup6 s(l);
  Sup6::Inputs in;
  bring_to_enabled(s, in);
  in.F_M << 30, 30, 0, 3, 3, 3;  // |f| = 42.4 < 50, |m| = 5.2 > 5
  s.update(in);
  EXPECT_EQ(s.last_reason(), StopReason::kContactMomentLimit);
}

}  // namespace
