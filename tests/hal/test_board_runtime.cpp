// The one board runtime against fake devices: the lifecycle through its phases (busy and error
// answers included), arming at the measured position, the supervised tick's order and its
// outputs, the controlled stop, the reset path and the requested stop.
#include "ntrfc/hal/board_runtime.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ntrfc/identity_kinematics.hpp"

namespace {

using namespace ntrfc;
using namespace ntrfc::hal;
using S = double;
using Controller = NtrfcController<S, IdentityKinematics<S, 1>>;
using Runtime = BoardRuntime<Controller>;

// Each fake logs its calls, so that a test can read the order the runtime makes them in.
struct Log {
  std::vector<std::string> calls;
  void add(const std::string& c) { calls.push_back(c); }
  bool has(const std::string& c) const {
    for (const auto& x : calls)
      if (x == c) return true;
    return false;
  }
};

struct FakeMaster : MasterDevice<S, 1> {
  Log& log;
  S rate = 0;
  DeviceStatus status = DeviceStatus::kOk;
  int configure_busy = 0;
  bool estop_on = false;
  std::uint32_t resets = 0;
  S reflected = -1;
  explicit FakeMaster(Log& l) : log(l) {}
  Result configure() override {
    log.add("master.configure");
    return configure_busy-- > 0 ? Result::kBusy : Result::kOk;
  }
  Result activate() override {
    log.add("master.activate");
    return Result::kOk;
  }
  void service() override { log.add("master.service"); }
  DeviceStatus read_rate(Cartesian<S, 1>& x) override {
    log.add("master.read");
    x(0) = rate;
    return status;
  }
  bool write_reflection(const Cartesian<S, 1>& F) override {
    log.add("master.reflect");
    reflected = F(0);
    return true;
  }
  bool estop() const override { return estop_on; }
  std::uint32_t reset_requests() const override { return resets; }
};

struct FakeFt : ForceTorqueSensor<S, 1> {
  Log& log;
  S force = 0;
  DeviceStatus status = DeviceStatus::kOk;
  bool configure_fails = false;
  int tares = 0;
  explicit FakeFt(Log& l) : log(l) {}
  Result configure() override {
    log.add("ft.configure");
    return configure_fails ? Result::kError : Result::kOk;
  }
  void describe_error(Text& out) const override { out.add("calibration read-out timed out at step 3"); }
  DeviceStatus read_wrench(Cartesian<S, 1>& f) override {
    log.add("ft.read");
    f(0) = force;
    return status;
  }
  void tare() override { ++tares; }
};

struct FakeAmps : ServoAmplifiers<S, 1> {
  Log& log;
  S position = 0.02;
  int activate_busy = 2;
  bool active = false, stopped = false, faulted = false, recovering = false;
  int writes = 0, quick_stops = 0, shutdowns = 0;
  JointCommand<S, 1> last;
  explicit FakeAmps(Log& l) : log(l) {}
  Result configure() override {
    log.add("amps.configure");
    return Result::kOk;
  }
  Result activate() override {
    log.add("amps.activate");
    if (activate_busy-- > 0) return Result::kBusy;
    active = true;
    stopped = false;
    return Result::kOk;
  }
  Result deactivate() override {
    log.add("amps.deactivate");
    active = false;
    return Result::kOk;
  }
  Result recover() override {
    log.add("amps.recover");
    if (faulted) {
      faulted = false;
      recovering = true;
      return Result::kBusy;
    }
    recovering = false;
    return Result::kOk;
  }
  void service() override { log.add("amps.service"); }
  void shutdown() override { ++shutdowns; }
  DeviceStatus read_state(JointState<S, 1>& s) override {
    log.add("amps.read");
    s.theta_A(0) = position;
    s.thetadot_A(0) = 0;
    return DeviceStatus::kOk;
  }
  DeviceStatus write_command(const JointCommand<S, 1>& c) override {
    log.add("amps.write");
    if (!stopped) last = c;
    ++writes;
    if (recovering) recovering = false;
    return active ? DeviceStatus::kOk : DeviceStatus::kFault;
  }
  void quick_stop() override {
    log.add("amps.quick_stop");
    stopped = true;
    ++quick_stops;
  }
  ServoPhase phase() const override {
    if (faulted) return ServoPhase::kFault;
    if (recovering) return ServoPhase::kResetting;
    return active && !stopped ? ServoPhase::kEnabled : ServoPhase::kConfigured;
  }
  ServoFault fault() const override { return faulted ? ServoFault::kEmcy : ServoFault::kNone; }
  int fault_joint() const override { return faulted ? 0 : -1; }
};

Controller::Params params() {
  Controller::Params p;
  p.dt_s = 0.001;
  p.law.K_F(0) = -0.02;
  p.servo.kP(0) = 500;
  p.servo.kD(0) = 75;
  return p;
}

struct Rig {
  Log log;
  FakeMaster m{log};
  FakeFt ft{log};
  FakeAmps amps{log};
  Controller c;
  Runtime::Sup::Limits limits;
  RuntimeOptions options;
  std::unique_ptr<Runtime> rt;
  explicit Rig(RuntimeOptions o = RuntimeOptions()) : options(o) {
    EXPECT_EQ(c.configure(params()), ConfigStatus::kOk);
    limits.dt_s = 0.001;
    limits.hold_ramp_s = 0.001;  // the supervisor's soft start in one tick
    rt = std::make_unique<Runtime>(c, Runtime::Devices{m, ft, amps, nullptr}, limits, options);
  }
  int run_until(RuntimePhase p, int max_ticks) {
    for (int k = 0; k < max_ticks; ++k) {
      rt->tick();
      if (rt->phase() == p) return k + 1;
    }
    return -1;
  }
};

TEST(BoardRuntime, BringsUpThroughBusyDevicesThenArmsAtTheMeasuredPosition) {
  Rig r;
  r.m.configure_busy = 2;
  // Bring-up: the master is busy for two ticks; enabling: the amps for two more; then arming.
  EXPECT_EQ(r.run_until(RuntimePhase::kRunning, 20), 3 + 3 + 1);
  EXPECT_TRUE(r.c.armed());
  EXPECT_DOUBLE_EQ(r.c.theta_C()(0), 0.02);
  // Arming writes the measured position: no jump when the drives are enabled.
  EXPECT_DOUBLE_EQ(r.amps.last.theta_C(0), 0.02);
  EXPECT_DOUBLE_EQ(r.amps.last.effort(0), 0.0);
  EXPECT_EQ(r.rt->supervisor().state(), SupervisorState::kEnabled);
  // A configured device is serviced while the others finish; the master and sensor activate once.
  EXPECT_TRUE(r.log.has("amps.service"));
  int activations = 0;
  for (const auto& c : r.log.calls) activations += c == "master.activate";
  EXPECT_EQ(activations, 1);
}

TEST(BoardRuntime, TheSupervisedTickReadsSupervisesStepsCommandsAndReflects) {
  Rig r;
  ASSERT_GT(r.run_until(RuntimePhase::kRunning, 20), 0);
  r.m.rate = 0.1;
  r.ft.force = -2.0;  // K_F F = 0.04: xdot_M = 0.06
  r.log.calls.clear();
  r.rt->tick();
  const std::vector<std::string> order = {"master.read", "ft.read", "amps.read", "amps.write", "master.reflect"};
  EXPECT_EQ(r.log.calls, order);
  const auto& rec = r.rt->last();
  EXPECT_TRUE(rec.stepped);
  EXPECT_EQ(rec.out.status, StepStatus::kRunning);
  EXPECT_NEAR(rec.out.xdot_M(0), 0.06, 1e-12);
  EXPECT_NEAR(r.amps.last.theta_C(0), 0.02 + 0.06 * 0.001, 1e-12);
  EXPECT_NEAR(r.amps.last.thetadot_C(0), 0.06, 1e-9);
  EXPECT_NEAR(r.amps.last.effort(0), 500 * 0.06 * 0.001 + 75 * 0.06, 1e-9);
  EXPECT_DOUBLE_EQ(r.m.reflected, -2.0);
  EXPECT_DOUBLE_EQ(rec.xdot_C_operator(0), 0.1);
}

TEST(BoardRuntime, AStaleSensorHoldsTheStepAndTheReflectionKeepsTheLastForce) {
  Rig r;
  ASSERT_GT(r.run_until(RuntimePhase::kRunning, 20), 0);
  r.m.rate = 0.1;
  r.ft.force = -3.0;
  r.rt->tick();
  r.ft.status = DeviceStatus::kStale;
  r.rt->tick();
  EXPECT_EQ(r.rt->last().out.status, StepStatus::kHoldInvalidInput);
  EXPECT_DOUBLE_EQ(r.m.reflected, -3.0) << "one stale reading dropped the reflected force";
  r.ft.status = DeviceStatus::kOk;
  r.rt->tick();
  EXPECT_EQ(r.rt->last().out.status, StepStatus::kRunning);
}

TEST(BoardRuntime, ADeviceErrorAtBringUpIsAFaultNamingTheDeviceThenShutdown) {
  Rig r;
  r.ft.configure_fails = true;
  r.rt->tick();
  ASSERT_EQ(r.rt->phase(), RuntimePhase::kFault);
  EXPECT_STREQ(r.rt->fault_reason().c_str(), "F/T sensor: calibration read-out timed out at step 3");
  for (int k = 0; k < 60; ++k) r.rt->tick();
  EXPECT_TRUE(r.rt->done());
  EXPECT_EQ(r.amps.shutdowns, 1);
  EXPECT_FALSE(r.c.armed());
}

TEST(BoardRuntime, ASupervisorStopQuickStopsOnceHoldsThetaAndShutsDown) {
  Rig r;
  ASSERT_GT(r.run_until(RuntimePhase::kRunning, 20), 0);
  r.m.rate = 0.1;
  for (int k = 0; k < 20; ++k) r.rt->tick();
  const S theta = r.rt->last().out.theta_C(0);
  r.ft.status = DeviceStatus::kFault;  // the sensor's fault bit: a supervisor fault
  r.rt->tick();
  EXPECT_EQ(r.rt->phase(), RuntimePhase::kFault);
  EXPECT_EQ(r.rt->stop_tick(), r.rt->ticks());
  EXPECT_EQ(r.amps.quick_stops, 1);
  EXPECT_STREQ(r.rt->fault_reason().c_str(), "supervisor: F/T sensor fault");
  EXPECT_DOUBLE_EQ(r.rt->last().out.theta_C(0), theta) << "the stop tick integrated a step";
  for (int k = 0; k < 100; ++k) r.rt->tick();
  EXPECT_EQ(r.amps.quick_stops, 1);
  EXPECT_TRUE(r.rt->done());
  EXPECT_EQ(r.amps.shutdowns, 1);
}

TEST(BoardRuntime, WaitingForResetRefusesItWhileTheCauseIsPresentThenReEnables) {
  RuntimeOptions o;
  o.wait_for_reset = true;
  Rig r(o);
  ASSERT_GT(r.run_until(RuntimePhase::kRunning, 20), 0);
  r.m.estop_on = true;
  r.rt->tick();
  ASSERT_EQ(r.rt->phase(), RuntimePhase::kFault);
  EXPECT_EQ(r.rt->supervisor().state(), SupervisorState::kEmergencyStop);
  ++r.m.resets;  // the operator asks while the button is still pressed
  for (int k = 0; k < 5; ++k) r.rt->tick();
  EXPECT_EQ(r.rt->resets_refused(), 1u);
  EXPECT_FALSE(r.rt->done()) << "shut down instead of waiting";
  r.m.estop_on = false;
  r.amps.faulted = true;  // and a drive faulted meanwhile: the reset recovers it first
  r.amps.position = 0.03;
  r.rt->tick();
  r.rt->request_reset();
  EXPECT_EQ(r.run_until(RuntimePhase::kRunning, 20) > 0, true) << r.rt->fault_reason().c_str();
  EXPECT_TRUE(r.log.has("amps.recover"));
  EXPECT_EQ(r.rt->resets(), 1u);
  EXPECT_DOUBLE_EQ(r.c.theta_C()(0), 0.03) << "re-armed elsewhere than the measured position";
  EXPECT_EQ(r.rt->stop_tick(), 0u);
}

TEST(BoardRuntime, ARequestedStopQuickStopsHoldsThenDisablesAndShutsDown) {
  RuntimeOptions o;
  o.stop_hold_ticks = 5;
  o.run_ticks = 10;
  Rig r(o);
  ASSERT_GT(r.run_until(RuntimePhase::kRunning, 20), 0);
  EXPECT_EQ(r.run_until(RuntimePhase::kStopping, 20), 10);
  EXPECT_EQ(r.amps.quick_stops, 1);
  EXPECT_EQ(r.run_until(RuntimePhase::kStopped, 20), 5);
  EXPECT_TRUE(r.log.has("amps.deactivate"));
  EXPECT_EQ(r.amps.shutdowns, 1);
  EXPECT_TRUE(r.rt->done());
}

}  // namespace
