// The 1P host-sim board's drivers: HAL devices backed by the plant model and a scripted
// operator. The controller reaches the plant only through these, exactly as a real board
// reaches its amplifiers and sensor.
#pragma once

#include <algorithm>

#include "ntrfc/hal/devices.hpp"
#include "ntrfc/sim/plant_1p.hpp"

namespace ntrfc::sim {

/// Simulated time, advanced by the simulation loop.
struct SimClock {
  double t_s = 0.0;
};

/// One axis of the operator's script: 0 until start, ramped to `rate` over ramp_s, held for
/// hold_s (0: until the end), ramped back to 0.
inline double rate_profile(double rate, double start_s, double ramp_s, double hold_s, double t_s) {
  if (t_s < start_s) return 0.0;
  const double up = ramp_s > 0 ? std::min(1.0, (t_s - start_s) / ramp_s) : 1.0;
  if (hold_s <= 0) return rate * up;
  const double t_down = start_s + ramp_s + hold_s;
  if (t_s < t_down) return rate * up;
  const double down = ramp_s > 0 ? std::max(0.0, 1.0 - (t_s - t_down) / ramp_s) : 0.0;
  return rate * down;
}

/// The operator's rate command: 0 until start_time, then ramped linearly to `rate` over
/// `ramp_time` (a step if ramp_time is 0), then held.
struct RateProfile {
  double rate_mps = 0.1;
  double ramp_time_s = 1.0;
  double start_time_s = 0.0;

  double at(double t_s) const { return rate_profile(rate_mps, start_time_s, ramp_time_s, 0.0, t_s); }
};

template <class Scalar>
class ScriptedMaster1P final : public hal::MasterDevice<Scalar, 1> {
 public:
  ScriptedMaster1P(const SimClock& clock, const RateProfile& profile) : clock_(clock), profile_(profile) {}
  hal::DeviceStatus read_rate(Cartesian<Scalar, 1>& xdot_C) override {
    xdot_C(0) = static_cast<Scalar>(profile_.at(clock_.t_s));
    return hal::DeviceStatus::kOk;
  }

 private:
  const SimClock& clock_;
  RateProfile profile_;
};

/// A perfect force sensor on the 1P device: reads the contact force f_M on the device.
template <class Scalar>
class PlantForceSensor1P final : public hal::ForceTorqueSensor<Scalar, 1> {
 public:
  explicit PlantForceSensor1P(const Plant1P& plant) : plant_(plant) {}
  hal::DeviceStatus read_wrench(Cartesian<Scalar, 1>& F_S) override {
    F_S(0) = static_cast<Scalar>(plant_.contact_force());
    return hal::DeviceStatus::kOk;
  }

 private:
  const Plant1P& plant_;
};

/// The prismatic joint's actuator in effort mode: it reports L_A and L_A' and applies the
/// firmware's effort as f_A until the next command (zero-order hold).
template <class Scalar>
class PlantActuator1P final : public hal::JointActuators<Scalar, 1> {
 public:
  explicit PlantActuator1P(const Plant1P& plant) : plant_(plant) {}
  hal::DeviceStatus read_state(hal::JointState<Scalar, 1>& s) override {
    s.theta_A(0) = static_cast<Scalar>(plant_.L_A());
    s.thetadot_A(0) = static_cast<Scalar>(plant_.Ldot_A());
    return hal::DeviceStatus::kOk;
  }
  hal::DeviceStatus write_command(const hal::JointCommand<Scalar, 1>& c) override {
    f_A_N_ = active_ ? static_cast<double>(c.effort(0)) : 0.0;
    return hal::DeviceStatus::kOk;
  }
  bool activate() override { active_ = true; return true; }
  void deactivate() override { active_ = false; f_A_N_ = 0.0; }

  /// The force the amplifier applies over the coming period.
  double f_A_N() const { return f_A_N_; }

 private:
  const Plant1P& plant_;
  double f_A_N_ = 0.0;
  bool active_ = false;
};

}  // namespace ntrfc::sim
