// Fault injection as decorators: each wraps a device of any board (the CAN drivers of the Linux
// board, the plants of host-sim) and misbehaves as FaultSwitches says, from the tick a switch is
// set. A campaign sets the switches; the board's runtime sees only devices, so one campaign
// definition runs on any board. Faults the devices cannot make (a seized joint: the plant's) are
// the lab's own.
#pragma once

#include <limits>

#include "ntrfc/hal/axis_select.hpp"
#include "ntrfc/hal/devices.hpp"
#include "ntrfc/hal/servo_amps.hpp"

namespace ntrfc::hal {

struct FaultSwitches {
  // The master device.
  bool master_silent = false;  ///< no new command: stale, the last one repeated
  bool estop = false;          ///< the emergency-stop input asserted
  // The F/T sensor.
  bool ft_silent = false;      ///< no new sample: stale, the last one repeated
  bool ft_frozen = false;      ///< the last sample repeated, reported fresh
  double ft_offset = 0;        ///< added to the first axis (N): a large value saturates the gauges
  bool ft_nan = false;         ///< NaN on the third axis (the last, on fewer)
  // The servo amplifiers.
  ServoCondition servo = ServoCondition::kOk;  ///< reported instead of the amplifiers' own when not kOk
  int encoder_joint = 0;       ///< the joint whose position reading is offset
  double encoder_offset = 0;   ///< rad or m, added to that reading (a glitch)
  int velocity_joint = 0;      ///< the joint whose velocity reading is scaled
  double velocity_gain = 1;    ///< that reading multiplied (a glitch)
  // The buses.
  BusCondition bus = BusCondition::kErrorActive;  ///< reported when worse than the buses' own
  // The board's loop (not a device: the loop passes it in its TickContext).
  bool overrun = false;        ///< every tick misses its deadline
};

template <class Scalar, int NCart>
class FaultyMaster final : public PassThrough<MasterDevice<Scalar, NCart>, MasterDevice<Scalar, NCart>> {
 public:
  FaultyMaster(MasterDevice<Scalar, NCart>& inner, const FaultSwitches& f)
      : PassThrough<MasterDevice<Scalar, NCart>, MasterDevice<Scalar, NCart>>(inner), f_(f) {}
  DeviceStatus read_rate(Cartesian<Scalar, NCart>& xdot_C) override {
    DeviceStatus s = this->inner_.read_rate(xdot_C);
    if (f_.master_silent) {
      xdot_C = last_;
      s = DeviceStatus::kStale;
    }
    last_ = xdot_C;
    return s;
  }
  bool write_reflection(const Cartesian<Scalar, NCart>& F_M) override { return this->inner_.write_reflection(F_M); }
  bool estop() const override { return f_.estop || this->inner_.estop(); }
  std::uint32_t reset_requests() const override { return this->inner_.reset_requests(); }

 private:
  const FaultSwitches& f_;
  Cartesian<Scalar, NCart> last_ = Cartesian<Scalar, NCart>::Zero();
};

template <class Scalar, int NCart>
class FaultyForceTorque final : public PassThrough<ForceTorqueSensor<Scalar, NCart>, ForceTorqueSensor<Scalar, NCart>> {
 public:
  FaultyForceTorque(ForceTorqueSensor<Scalar, NCart>& inner, const FaultSwitches& f)
      : PassThrough<ForceTorqueSensor<Scalar, NCart>, ForceTorqueSensor<Scalar, NCart>>(inner), f_(f) {}
  DeviceStatus read_wrench(Cartesian<Scalar, NCart>& F_S) override {
    DeviceStatus s = this->inner_.read_wrench(F_S);
    if (f_.ft_silent) {
      F_S = last_;
      s = DeviceStatus::kStale;
    } else if (f_.ft_frozen) {
      F_S = last_;
    }
    F_S(0) += static_cast<Scalar>(f_.ft_offset);
    if (f_.ft_nan) F_S(NCart > 2 ? 2 : NCart - 1) = std::numeric_limits<Scalar>::quiet_NaN();
    last_ = F_S;
    return s;
  }
  void tare() override { this->inner_.tare(); }

 private:
  const FaultSwitches& f_;
  Cartesian<Scalar, NCart> last_ = Cartesian<Scalar, NCart>::Zero();
};

template <class Scalar, int N>
class FaultyServoAmps final : public PassThrough<ServoAmplifiers<Scalar, N>, ServoAmplifiers<Scalar, N>> {
 public:
  FaultyServoAmps(ServoAmplifiers<Scalar, N>& inner, const FaultSwitches& f)
      : PassThrough<ServoAmplifiers<Scalar, N>, ServoAmplifiers<Scalar, N>>(inner), f_(f) {}
  DeviceStatus read_state(JointState<Scalar, N>& s) override {
    const DeviceStatus r = this->inner_.read_state(s);
    if (f_.encoder_joint >= 0 && f_.encoder_joint < N) s.theta_A(f_.encoder_joint) += static_cast<Scalar>(f_.encoder_offset);
    if (f_.velocity_joint >= 0 && f_.velocity_joint < N) s.thetadot_A(f_.velocity_joint) *= static_cast<Scalar>(f_.velocity_gain);
    return r;
  }
  DeviceStatus write_command(const JointCommand<Scalar, N>& c) override { return this->inner_.write_command(c); }
  void quick_stop() override { this->inner_.quick_stop(); }
  ServoPhase phase() const override { return this->inner_.phase(); }
  ServoFault fault() const override { return this->inner_.fault(); }
  int fault_joint() const override { return this->inner_.fault_joint(); }
  JointCommandMode mode() const override { return this->inner_.mode(); }
  ServoCondition condition() const override { return f_.servo != ServoCondition::kOk ? f_.servo : this->inner_.condition(); }

 private:
  const FaultSwitches& f_;
};

class FaultyBus final : public BusMonitor {
 public:
  /// `inner`: the board's buses, or none (error-active).
  FaultyBus(const BusMonitor* inner, const FaultSwitches& f) : inner_(inner), f_(f) {}
  BusCondition condition() const override {
    const BusCondition own = inner_ ? inner_->condition() : BusCondition::kErrorActive;
    return static_cast<int>(f_.bus) > static_cast<int>(own) ? f_.bus : own;
  }

 private:
  const BusMonitor* inner_;
  const FaultSwitches& f_;
};

/// A board's devices, each behind its decorator: what a board hands its runtime under fault
/// injection.
template <class Scalar, int NCart, int NJoint>
struct FaultDecorators {
  FaultDecorators(MasterDevice<Scalar, NCart>& m, ForceTorqueSensor<Scalar, NCart>& f, ServoAmplifiers<Scalar, NJoint>& a,
                  const BusMonitor* b, const FaultSwitches& sw)
      : master(m, sw), ft(f, sw), amps(a, sw), bus(b, sw) {}
  FaultyMaster<Scalar, NCart> master;
  FaultyForceTorque<Scalar, NCart> ft;
  FaultyServoAmps<Scalar, NJoint> amps;
  FaultyBus bus;
};

}  // namespace ntrfc::hal
