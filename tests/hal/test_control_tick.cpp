#include "ntrfc/hal/control_tick.hpp"

#include <gtest/gtest.h>

#include "ntrfc/identity_kinematics.hpp"

namespace {

using S = double;
using Controller = ntrfc::NtrfcController<S, ntrfc::IdentityKinematics<S, 1>>;
using ntrfc::hal::DeviceStatus;

struct FakeMaster : ntrfc::hal::MasterDevice<S, 1> {
  S rate = 0;
  DeviceStatus status = DeviceStatus::kOk;
  bool configure_ok = true;
  int activations = 0;
  bool configure() override { return configure_ok; }
  bool activate() override { ++activations; return true; }
  DeviceStatus read_rate(ntrfc::Cartesian<S, 1>& x) override { x(0) = rate; return status; }
};

struct FakeFt : ntrfc::hal::ForceTorqueSensor<S, 1> {
  S force = 0;
  DeviceStatus status = DeviceStatus::kOk;
  DeviceStatus read_wrench(ntrfc::Cartesian<S, 1>& f) override { f(0) = force; return status; }
};

struct FakeJoints : ntrfc::hal::JointActuators<S, 1> {
  S position = 0.02;
  int writes = 0;
  bool deactivated = false;
  ntrfc::hal::JointCommand<S, 1> last;
  DeviceStatus read_state(ntrfc::hal::JointState<S, 1>& s) override {
    s.theta_A(0) = position;
    s.thetadot_A(0) = 0;
    return DeviceStatus::kOk;
  }
  DeviceStatus write_command(const ntrfc::hal::JointCommand<S, 1>& c) override {
    last = c;
    ++writes;
    return DeviceStatus::kOk;
  }
  void deactivate() override { deactivated = true; }
};

Controller::Params params() {
  Controller::Params p;
  p.dt_s = 0.001;
  p.law.K_F(0) = -0.02;
  p.servo.kP(0) = 500;
  p.servo.kD(0) = 75;
  return p;
}

/// A configured controller, fake devices and the tick that joins them.
struct Rig {
  Controller c;
  FakeMaster m;
  FakeFt ft;
  FakeJoints j;
  ntrfc::hal::ControlTick<Controller, S> tick{c, m, ft, j};
  Rig() { EXPECT_EQ(c.configure(params()), ntrfc::ConfigStatus::kOk); }
};

TEST(ControlTick, StartArmsAtTheMeasuredPosition) {
  Rig r;
  auto& [c, m, ft, j, tick] = r;
  ASSERT_TRUE(tick.start());
  EXPECT_EQ(m.activations, 1);
  EXPECT_DOUBLE_EQ(c.theta_C()(0), 0.02);
  tick.tick();
  EXPECT_EQ(j.writes, 1);
  EXPECT_DOUBLE_EQ(j.last.theta_C(0), 0.02);
  EXPECT_DOUBLE_EQ(j.last.effort(0), 0.0);
  tick.stop();
  EXPECT_TRUE(j.deactivated);
}

TEST(ControlTick, StartFailsWhenADeviceDoesNotConfigure) {
  Rig r;
  auto& [c, m, ft, j, tick] = r;
  m.configure_ok = false;
  EXPECT_FALSE(tick.start());
  EXPECT_EQ(m.activations, 0);
  EXPECT_FALSE(c.armed());
}

TEST(ControlTick, ReadsStepsAndWrites) {
  Rig r;
  auto& [c, m, ft, j, tick] = r;
  ASSERT_TRUE(tick.start());
  m.rate = 0.1;
  ft.force = -2.0;  // K_F F = 0.04: xdot_M = 0.06
  const auto& out = tick.tick();
  EXPECT_EQ(out.status, ntrfc::StepStatus::kRunning);
  EXPECT_NEAR(out.xdot_M(0), 0.06, 1e-12);
  EXPECT_NEAR(j.last.theta_C(0), 0.02 + 0.06 * 0.001, 1e-12);
  EXPECT_NEAR(j.last.thetadot_C(0), 0.06, 1e-9);
  EXPECT_NEAR(j.last.effort(0), 500 * 0.06 * 0.001 + 75 * 0.06, 1e-9);
  EXPECT_EQ(tick.count(), 1u);
}

TEST(ControlTick, StaleSensorHolds) {
  Rig r;
  auto& [c, m, ft, j, tick] = r;
  ASSERT_TRUE(tick.start());
  m.rate = 0.1;
  ft.status = DeviceStatus::kStale;
  EXPECT_EQ(tick.tick().status, ntrfc::StepStatus::kHoldInvalidInput);
  EXPECT_DOUBLE_EQ(j.last.theta_C(0), 0.02);
  ft.status = DeviceStatus::kOk;
  EXPECT_EQ(tick.tick().status, ntrfc::StepStatus::kRunning);
  EXPECT_GT(j.last.theta_C(0), 0.02);
}

}  // namespace
