// The 6-dof host-sim board's drivers: the HAL's device interfaces backed by the MuJoCo
// laboratory and a simulated operator. The control tick reaches the plant only through these.
#pragma once

#include <algorithm>

#include "ntrfc/hal/devices.hpp"
#include "ntrfc/hal/mock/plant_1p_devices.hpp"  // rate_profile
#include "ntrfc/hal/servo_amps.hpp"
#include "ntrfc/sim/arm_plant_6dof.hpp"

namespace ntrfc::sim {

/// The operator's intent: the twist in {M} the script asks for at t.
inline Vec<double, 6> scripted_twist(const Scenario6& s, double t_s) {
  Vec<double, 6> v;
  for (int i = 0; i < 3; ++i) {
    const size_t k = static_cast<size_t>(i);
    v(i) = hal::mock::rate_profile(s.linear_m_per_s[k], s.linear_start_s[k], s.ramp_s, s.hold_s, t_s);
    v(3 + i) = hal::mock::rate_profile(s.angular_rad_per_s[k], s.angular_start_s[k], s.ramp_s, s.hold_s, t_s);
  }
  return v;
}

/// The master: scripted (the twist as written) or a 3-dof PHANToM-like device whose stylus,
/// held by the operator's hand (a spring-damper pulling it to the set point script/scale), is
/// pushed by the force reflection; its scaled displacement is the translational command.
template <class Scalar>
class SimMaster6 final : public hal::MasterDevice<Scalar, 6> {
 public:
  explicit SimMaster6(const Scenario6& s) : s_(s) {}

  hal::DeviceStatus read_rate(Cartesian<Scalar, 6>& xdot_C) override {
    Vec<double, 6> v = scripted_twist(s_, t_s_);
    if (s_.master == MasterKind::kPhantom) {
      for (int i = 0; i < 3; ++i) v(i) = s_.phantom_scale_per_s * p_(i);
      v.tail<3>().setZero();  // three encoders: translation only
    }
    xdot_C = v.cast<Scalar>();
    return hal::DeviceStatus::kOk;
  }

  /// The force the master's motors apply to the stylus: reflect_scale F_M (translational).
  bool write_reflection(const Cartesian<Scalar, 6>& F_M) override {
    for (int i = 0; i < 3; ++i) reflection_N_(i) = s_.reflect_scale * static_cast<double>(F_M(i));
    return true;
  }

  /// Advances the stylus and the hand over one control period.
  void advance(double dt_s) {
    const int sub = 10;
    const double h = dt_s / sub;
    for (int k = 0; k < sub && s_.master == MasterKind::kPhantom; ++k) {
      const Vec<double, 6> want = scripted_twist(s_, t_s_ + k * h);
      const Vec3<double> set = want.head<3>() / s_.phantom_scale_per_s;
      hand_N_ = s_.hand_N_per_m * (set - p_) - s_.hand_damping_Ns_per_m * pdot_;
      pdot_ += (hand_N_ + reflection_N_) / s_.stylus_mass_kg * h;
      p_ += pdot_ * h;
    }
    t_s_ += dt_s;
  }

  const Vec3<double>& reflection_N() const { return reflection_N_; }
  const Vec3<double>& stylus_m() const { return p_; }
  /// The force of the operator's hand on the stylus (N): what the operator feels, reversed.
  const Vec3<double>& hand_N() const { return hand_N_; }

 private:
  const Scenario6& s_;
  double t_s_ = 0;
  Vec3<double> p_ = Vec3<double>::Zero(), pdot_ = Vec3<double>::Zero();
  Vec3<double> reflection_N_ = Vec3<double>::Zero();
  Vec3<double> hand_N_ = Vec3<double>::Zero();
};

/// The wrist F/T sensor: MuJoCo's force/torque sensors with noise, bias and quantisation.
template <class Scalar>
class SimForceTorque6 final : public hal::ForceTorqueSensor<Scalar, 6> {
 public:
  explicit SimForceTorque6(ArmPlant6& plant) : plant_(plant) {}
  hal::DeviceStatus read_wrench(Cartesian<Scalar, 6>& F_S) override {
    F_S = plant_.wrench_S_measured().cast<Scalar>();
    return hal::DeviceStatus::kOk;
  }

 private:
  ArmPlant6& plant_;
};

/// The arm's servo amplifiers (N = 6 or 7, the plant's joint count): position mode (CSP) takes theta_C; torque mode applies the
/// firmware's PD effort plus the board's gravity feed-forward (the model's, as a board would
/// compute from its own). A following error faults the drives (they hold where they are); a
/// quick stop holds every joint where it found it until activate(). recover() clears the fault.
template <class Scalar, int N = 6>
class SimServoAmps6 final : public hal::ServoAmplifiers<Scalar, N> {
 public:
  SimServoAmps6(ArmPlant6& plant, ServoMode mode) : plant_(plant), mode_(mode) {}

  hal::Result activate() override {
    if (plant_.amps().quick_stopped) plant_.release_quick_stop(plant_.q());
    active_ = true;
    return hal::Result::kOk;
  }
  hal::Result deactivate() override {
    active_ = false;
    return hal::Result::kOk;
  }
  hal::Result recover() override {
    plant_.clear_fault();
    return hal::Result::kOk;
  }
  hal::DeviceStatus read_state(hal::JointState<Scalar, N>& s) override {
    s.theta_A = plant_.q().head(N).template cast<Scalar>();
    s.thetadot_A = plant_.qdot().head(N).template cast<Scalar>();
    return plant_.amps().fault ? hal::DeviceStatus::kFault : hal::DeviceStatus::kOk;
  }
  hal::DeviceStatus write_command(const hal::JointCommand<Scalar, N>& c) override {
    if (!active_) return hal::DeviceStatus::kFault;
    if (mode_ == ServoMode::kCsp) plant_.command_position(c.theta_C.template cast<double>());
    else plant_.command_effort(QArm(c.effort.template cast<double>()) + plant_.gravity_Nm());
    return plant_.amps().fault ? hal::DeviceStatus::kFault : hal::DeviceStatus::kOk;
  }
  void quick_stop() override { plant_.quick_stop(); }
  hal::ServoPhase phase() const override {
    if (plant_.amps().fault) return hal::ServoPhase::kFault;
    return active_ && !plant_.amps().quick_stopped ? hal::ServoPhase::kEnabled : hal::ServoPhase::kConfigured;
  }
  hal::ServoFault fault() const override { return plant_.amps().fault ? hal::ServoFault::kFollowingError : hal::ServoFault::kNone; }
  int fault_joint() const override { return plant_.amps().fault_joint; }
  hal::JointCommandMode mode() const override {
    return mode_ == ServoMode::kCsp ? hal::JointCommandMode::kPosition : hal::JointCommandMode::kEffort;
  }

 private:
  ArmPlant6& plant_;
  ServoMode mode_;
  bool active_ = false;
};

}  // namespace ntrfc::sim
