// Mock hardware for the paper's 1P device (as ros2_control's mock components): the board's
// devices backed by a plant model and a scripted operator, for host-sim's 1P laboratory and the
// bare-metal self-test image, which run them through the one board runtime. Templates on the
// plant, which provides L_A(), Ldot_A() and contact_force() (host-sim's Plant1P, the
// self-test's Plant1PLite). Static memory, no heap.
#pragma once

#include "ntrfc/hal/clock.hpp"
#include "ntrfc/hal/devices.hpp"
#include "ntrfc/hal/servo_amps.hpp"

namespace ntrfc::hal::mock {

/// One axis of an operator's script: 0 until start, ramped to `rate` over ramp_s, held for
/// hold_s (0: until the end), ramped back to 0.
inline double rate_profile(double rate, double start_s, double ramp_s, double hold_s, double t_s) {
  if (t_s < start_s) return 0.0;
  const double up = ramp_s > 0 ? ((t_s - start_s) / ramp_s < 1.0 ? (t_s - start_s) / ramp_s : 1.0) : 1.0;
  if (hold_s <= 0) return rate * up;
  const double t_down = start_s + ramp_s + hold_s;
  if (t_s < t_down) return rate * up;
  const double down = ramp_s > 0 ? 1.0 - (t_s - t_down) / ramp_s : 0.0;
  return rate * (down > 0.0 ? down : 0.0);
}

/// The operator's rate command: 0 until start_time, then ramped linearly to `rate` over
/// `ramp_time` (a step if ramp_time is 0), then held (for hold_time, then ramped down; 0: to the
/// end).
struct RateProfile {
  double rate_mps = 0.1;
  double ramp_time_s = 1.0;
  double start_time_s = 0.0;
  double hold_time_s = 0.0;

  double at(double t_s) const { return rate_profile(rate_mps, start_time_s, ramp_time_s, hold_time_s, t_s); }
};

/// The operator's station: the profile at the clock's time.
template <class Scalar>
class ScriptedMaster1P final : public MasterDevice<Scalar, 1> {
 public:
  ScriptedMaster1P(const Clock& clock, const RateProfile& profile) : clock_(clock), profile_(profile) {}
  DeviceStatus read_rate(Cartesian<Scalar, 1>& xdot_C) override {
    xdot_C(0) = static_cast<Scalar>(profile_.at(static_cast<double>(clock_.now_ns()) * 1e-9));
    return DeviceStatus::kOk;
  }

 private:
  const Clock& clock_;
  RateProfile profile_;
};

/// A perfect force sensor on the device: the contact force f_M on it.
template <class Scalar, class Plant>
class PlantForceSensor1P final : public ForceTorqueSensor<Scalar, 1> {
 public:
  explicit PlantForceSensor1P(const Plant& plant) : plant_(plant) {}
  DeviceStatus read_wrench(Cartesian<Scalar, 1>& F_S) override {
    F_S(0) = static_cast<Scalar>(plant_.contact_force());
    return DeviceStatus::kOk;
  }

 private:
  const Plant& plant_;
};

/// The prismatic joint's amplifier in effort mode: it reports L_A and L_A' and applies the
/// firmware's effort as f_A until the next command (zero-order hold). A quick stop holds the
/// position where it found the joint with the amplifier's own PD (hold_kP, hold_kD), targets
/// ignored, until activate() or deactivate().
template <class Scalar, class Plant>
class PlantEffortAmps1P final : public ServoAmplifiers<Scalar, 1> {
 public:
  PlantEffortAmps1P(const Plant& plant, double hold_kP, double hold_kD) : plant_(plant), kP_(hold_kP), kD_(hold_kD) {}

  Result activate() override {
    active_ = true;
    stopped_ = false;
    return Result::kOk;
  }
  Result deactivate() override {
    active_ = false;
    f_A_N_ = 0.0;
    return Result::kOk;
  }
  DeviceStatus read_state(JointState<Scalar, 1>& s) override {
    s.theta_A(0) = static_cast<Scalar>(plant_.L_A());
    s.thetadot_A(0) = static_cast<Scalar>(plant_.Ldot_A());
    return DeviceStatus::kOk;
  }
  DeviceStatus write_command(const JointCommand<Scalar, 1>& c) override {
    if (stopped_) hold();
    else f_A_N_ = active_ ? static_cast<double>(c.effort(0)) : 0.0;
    return active_ ? DeviceStatus::kOk : DeviceStatus::kFault;
  }
  /// Outside the loop the amplifier's own hold keeps running.
  void service() override {
    if (stopped_) hold();
  }
  void shutdown() override {
    active_ = stopped_ = false;
    f_A_N_ = 0.0;  // disabled: the joint coasts
  }
  void quick_stop() override {
    if (!stopped_) hold_m_ = plant_.L_A();
    stopped_ = true;
    hold();
  }
  ServoPhase phase() const override { return active_ && !stopped_ ? ServoPhase::kEnabled : ServoPhase::kConfigured; }
  ServoFault fault() const override { return ServoFault::kNone; }
  int fault_joint() const override { return -1; }
  JointCommandMode mode() const override { return JointCommandMode::kEffort; }

  /// The force the amplifier applies over the coming period, N.
  double f_A_N() const { return f_A_N_; }

 private:
  void hold() { f_A_N_ = kP_ * (hold_m_ - plant_.L_A()) - kD_ * plant_.Ldot_A(); }

  const Plant& plant_;
  double kP_, kD_;
  double f_A_N_ = 0.0, hold_m_ = 0.0;
  bool active_ = false, stopped_ = false;
};

}  // namespace ntrfc::hal::mock
