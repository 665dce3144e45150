// The servo-amplifier HAL over six emulated CiA 402 drives: lifecycle, the loop's read/write
// halves, quick stop, disable, fault reset, encoder scaling.
#include "ntrfc/hal/canopen/cia402_servo_amps.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "ntrfc/hal/can/virtual_bus.hpp"
#include "ntrfc/sim/cia402_drive_emulator.hpp"

namespace {

using namespace ntrfc::hal;
using ntrfc::sim::Cia402DriveEmulator;
using Bus = VirtualCanBus<512, 8, 8>;
constexpr int kN = 6;
using Amps = Cia402ServoAmps<double, kN>;

// Joint i: counts_per_rad alternates sign (an encoder mounted the other way), zero offsets differ.
double cpr(int i) { return (i % 2 ? -1.0 : 1.0) * 10000.0 * (i + 1); }
std::int32_t zero(int i) { return 500 * i - 1000; }

struct Rig {
  Bus bus;
  Bus::Endpoint master_ep;
  std::array<Bus::Endpoint, kN> drive_ep;
  std::vector<std::unique_ptr<Cia402DriveEmulator>> drives;
  ManualClock clock;  ///< 1 ms a tick (the drives' poll)
  std::unique_ptr<Amps> amps;

  Rig() {
    bus.attach(master_ep);
    std::array<Cia402DriveConfig, kN> cfg;
    for (int i = 0; i < kN; ++i) {
      bus.attach(drive_ep[static_cast<size_t>(i)]);
      drives.push_back(std::make_unique<Cia402DriveEmulator>(drive_ep[static_cast<size_t>(i)], static_cast<std::uint8_t>(i + 11)));
      drives.back()->set_position_counts(zero(i) + static_cast<std::int32_t>(std::lround(0.1 * (i + 1) * cpr(i))));
      cfg[static_cast<size_t>(i)] = {static_cast<std::uint8_t>(i + 11), cpr(i), zero(i)};
    }
    amps = std::make_unique<Amps>(master_ep, cfg, Cia402MasterConfig{}, clock);
  }
  Cia402DriveEmulator& drive(int i) { return *drives[static_cast<size_t>(i)]; }
  void drives_poll() {
    for (auto& d : drives) d->poll();
    clock.advance_ns(1000000);
  }
  /// Outside the loop: service() then the drives.
  int service_until(ServoPhase p, int max_ticks) {
    for (int k = 0; k < max_ticks; ++k) {
      amps->service();
      drives_poll();
      if (amps->phase() == p) return k;
    }
    return -1;
  }
  /// One control-loop tick: read, command, drives.
  DeviceStatus loop(const JointCommand<double, kN>& cmd, JointState<double, kN>& state) {
    const DeviceStatus s = amps->read_state(state);
    amps->write_command(cmd);
    drives_poll();
    return s;
  }
  /// A lifecycle call once a tick (the drives answering) until it is no longer busy.
  Result call_until_done(Result (Amps::*call)(), int max_ticks) {
    for (int k = 0; k < max_ticks; ++k) {
      const Result r = (amps.get()->*call)();
      drives_poll();
      if (r != Result::kBusy) return r;
    }
    return Result::kBusy;
  }
  void bring_up_and_enable() {
    ASSERT_EQ(call_until_done(&Amps::configure, 2000), Result::kOk) << to_string(amps->fault());
    ASSERT_EQ(call_until_done(&Amps::activate, 100), Result::kOk) << to_string(amps->fault());
  }
  /// Enabled, then one loop tick commanding the measured position.
  void enabled_and_holding(JointState<double, kN>& st, JointCommand<double, kN>& cmd) {
    bring_up_and_enable();
    amps->read_state(st);
    cmd.theta_C = st.theta_A;
    amps->write_command(cmd);
    drives_poll();
  }
};

TEST(ServoAmps, LifecycleGatesTheControlTick) {
  Rig r;
  EXPECT_EQ(r.amps->phase(), ServoPhase::kIdle);
  EXPECT_EQ(r.amps->configure(), Result::kBusy);  // the bring-up starts: NMT reset, then boot-up
  r.drives_poll();
  ASSERT_EQ(r.call_until_done(&Amps::configure, 2000), Result::kOk);
  EXPECT_EQ(r.amps->phase(), ServoPhase::kConfigured);
  for (int i = 0; i < kN; ++i) EXPECT_GE(r.amps->tpdos(i), 3u) << "configured before the actual position is known";
  JointCommand<double, kN> cmd;
  EXPECT_EQ(r.amps->write_command(cmd), DeviceStatus::kFault);  // communication up, not enabled: no commands
  r.drives_poll();
  EXPECT_EQ(r.amps->activate(), Result::kBusy);  // the enable sequence takes ticks
  r.drives_poll();
  ASSERT_EQ(r.call_until_done(&Amps::activate, 100), Result::kOk);
  EXPECT_EQ(r.amps->phase(), ServoPhase::kEnabled);
  for (int i = 0; i < kN; ++i) EXPECT_EQ(r.drive(i).state(), cia402::State::kOperationEnabled);
  EXPECT_EQ(r.amps->deactivate(), Result::kOk);
  r.service_until(ServoPhase::kIdle, 3);
  for (int i = 0; i < kN; ++i) EXPECT_EQ(r.drive(i).state(), cia402::State::kSwitchOnDisabled);
  EXPECT_EQ(r.amps->phase(), ServoPhase::kConfigured);
}

TEST(ServoAmps, PositionsInRadiansThroughEachJointsScaleAndZero) {
  Rig r;
  r.bring_up_and_enable();
  JointState<double, kN> st;
  JointCommand<double, kN> cmd;
  r.amps->read_state(st);
  for (int i = 0; i < kN; ++i) EXPECT_NEAR(st.theta_A(i), 0.1 * (i + 1), 1e-4) << i;
  cmd.theta_C = st.theta_A;
  r.amps->write_command(cmd);
  r.drives_poll();
  for (int i = 0; i < kN; ++i)  // enabling moved nothing, rounding included
    EXPECT_EQ(r.drive(i).position_counts(), zero(i) + std::lround(0.1 * (i + 1) * cpr(i))) << i;
}

TEST(ServoAmps, TargetsAreTakenAtThisTicksSyncAndVelocityIsEstimated) {
  Rig r;
  JointState<double, kN> st;
  JointCommand<double, kN> cmd;
  r.enabled_and_holding(st, cmd);
  const auto start = st.theta_A;
  // rad/s on every joint: (i + 1) / 3 counts a tick, so no target lies on a half count, where
  // the rounding would depend on whether the compiler fuses theta * cpr + zero into one
  // multiply-add (aarch64 does by default, x86-64 without FMA cannot).
  const double rate = 1.0 / 30.0;
  for (int k = 1; k <= 200; ++k) {
    cmd.theta_C = start.array() + rate * 1e-3 * k;
    ASSERT_EQ(r.loop(cmd, st), DeviceStatus::kOk) << k;
    for (int i = 0; i < kN; ++i)  // this tick's target is where the drive is after its SYNC
      ASSERT_EQ(r.drive(i).position_counts(), zero(i) + std::lround(cmd.theta_C(i) * cpr(i))) << i;
  }
  // Window 8: one count of quantisation over 8 ms at most (plus rounding).
  for (int i = 0; i < kN; ++i) EXPECT_NEAR(st.thetadot_A(i), rate, 1.0 / (std::fabs(cpr(i)) * 8e-3) + 1e-9) << i;
}

TEST(ServoAmps, QuickStopHoldsUntilEnabledAgain) {
  Rig r;
  JointState<double, kN> st;
  JointCommand<double, kN> cmd;
  r.enabled_and_holding(st, cmd);
  r.amps->quick_stop();
  std::array<std::int32_t, kN> held{};
  for (int i = 0; i < kN; ++i) held[static_cast<size_t>(i)] = r.drive(i).position_counts();
  cmd.theta_C.array() += 0.2;  // a command arriving after the stop must not move anything
  for (int k = 0; k < 100; ++k) {
    r.amps->read_state(st);
    EXPECT_EQ(r.amps->write_command(cmd), DeviceStatus::kFault);
    r.drives_poll();
  }
  for (int i = 0; i < kN; ++i) {
    EXPECT_EQ(r.drive(i).state(), cia402::State::kQuickStopActive) << i;
    EXPECT_EQ(r.drive(i).position_counts(), held[static_cast<size_t>(i)]) << i;
  }
  EXPECT_EQ(r.amps->phase(), ServoPhase::kConfigured);
  ASSERT_EQ(r.call_until_done(&Amps::activate, 100), Result::kOk) << to_string(r.amps->fault());
  for (int i = 0; i < kN; ++i) EXPECT_EQ(r.drive(i).position_counts(), held[static_cast<size_t>(i)]) << i;
}

TEST(ServoAmps, FaultResetThenEnableAgain) {
  Rig r;
  r.bring_up_and_enable();
  r.drive(2).inject_fault(0x7121);  // motor blocked, momentary
  r.service_until(ServoPhase::kFault, 10);
  ASSERT_EQ(r.amps->phase(), ServoPhase::kFault);
  EXPECT_EQ(r.amps->fault(), ServoFault::kEmcy);
  EXPECT_EQ(r.amps->fault_joint(), 2);
  // Held in fault: no timeout leaves it.
  r.service_until(ServoPhase::kConfigured, 500);
  EXPECT_EQ(r.amps->phase(), ServoPhase::kFault);
  EXPECT_EQ(r.drive(2).state(), cia402::State::kFault);
  EXPECT_EQ(r.amps->activate(), Result::kError);
  r.drives_poll();
  Text why;
  r.amps->describe_error(why);
  EXPECT_STREQ(why.c_str(), "EMCY (joint 2)");
  // recover() starts the reset; the loop's reads and writes (here service()) carry it out.
  ASSERT_EQ(r.amps->recover(), Result::kBusy);
  EXPECT_GE(r.service_until(ServoPhase::kConfigured, 100), 0) << to_string(r.amps->fault());
  EXPECT_EQ(r.amps->recover(), Result::kOk);
  for (int i = 0; i < kN; ++i) EXPECT_EQ(r.drive(i).state(), cia402::State::kSwitchOnDisabled) << i;
  EXPECT_EQ(r.call_until_done(&Amps::activate, 100), Result::kOk) << to_string(r.amps->fault());
}

TEST(ServoAmps, APersistentFaultSurvivesTheResetUntilItsCauseIsGone) {
  Rig r;
  r.bring_up_and_enable();
  r.drive(4).inject_fault(0x4310, /*persistent=*/true);  // over-temperature
  r.service_until(ServoPhase::kFault, 10);
  ASSERT_EQ(r.amps->recover(), Result::kBusy);
  r.service_until(ServoPhase::kFault, 200);
  EXPECT_EQ(r.amps->phase(), ServoPhase::kFault);
  EXPECT_EQ(r.amps->fault(), ServoFault::kResetTimeout);
  r.drive(4).clear_fault_cause();
  ASSERT_EQ(r.amps->recover(), Result::kBusy);
  EXPECT_GE(r.service_until(ServoPhase::kConfigured, 100), 0) << to_string(r.amps->fault());
}

TEST(ServoAmps, HeartbeatLossComesBackAfterAResetWhileTheDriveIsSilent) {
  Rig r;
  r.bring_up_and_enable();
  r.drive(0).set_silent(true);
  r.service_until(ServoPhase::kFault, 1000);
  ASSERT_EQ(r.amps->fault(), ServoFault::kHeartbeatLost);
  ASSERT_EQ(r.amps->recover(), Result::kBusy);
  r.service_until(ServoPhase::kFault, 300);
  EXPECT_EQ(r.amps->fault(), ServoFault::kHeartbeatLost);
  EXPECT_EQ(r.amps->fault_joint(), 0);
}

TEST(ServoAmps, ANonFiniteTargetHoldsThePosition) {
  Rig r;
  JointState<double, kN> st;
  JointCommand<double, kN> cmd;
  r.enabled_and_holding(st, cmd);
  const std::int32_t before = r.drive(1).position_counts();
  cmd.theta_C(1) = std::numeric_limits<double>::quiet_NaN();
  cmd.theta_C(3) = 1e9;  // beyond the 32-bit count range
  const std::int32_t before3 = r.drive(3).position_counts();
  r.loop(cmd, st);
  EXPECT_EQ(r.drive(1).position_counts(), before);
  EXPECT_EQ(r.drive(3).position_counts(), before3);
}

TEST(ServoAmps, StaleWhenATpdoIsMissing) {
  Rig r;
  JointState<double, kN> st;
  JointCommand<double, kN> cmd;
  r.enabled_and_holding(st, cmd);
  r.amps->read_state(st);
  r.amps->write_command(cmd);
  // The drives do not run this tick: no TPDO answers the SYNC.
  EXPECT_EQ(r.amps->read_state(st), DeviceStatus::kStale);
}

}  // namespace
