// The control tick every board calls once per control period:
//
//   read the HAL's inputs -> NtrfcController::step -> write the HAL's outputs
//
// It lives in hal/ because it joins the firmware's controller (below it) to the device
// interfaces (here); the firmware itself knows nothing of devices. A board owns the devices,
// the controller and one ControlTick, and calls tick() from its timer (SysTick, a Linux
// timerfd, or the simulator's clock).
#pragma once

#include <cstdint>

#include "ntrfc/controller.hpp"
#include "ntrfc/hal/devices.hpp"

namespace ntrfc::hal {

template <class Controller, class Scalar>
class ControlTick {
 public:
  static constexpr int kCart = Controller::kCart;
  static constexpr int kJoints = Controller::kJoints;
  using Outputs = typename Controller::Outputs;

  ControlTick(Controller& controller, MasterDevice<Scalar, kCart>& master,
              ForceTorqueSensor<Scalar, kCart>& ft, JointActuators<Scalar, kJoints>& joints)
      : controller_(controller), master_(master), ft_(ft), joints_(joints) {}

  /// Configure and activate every device, read the joints and arm the controller at the
  /// measured position. The controller must already be configured. Returns false if any
  /// device or the first joint reading fails; nothing is commanded then.
  bool start() {
    if (!master_.configure() || !ft_.configure() || !joints_.configure()) return false;
    JointState<Scalar, kJoints> state;
    if (joints_.read_state(state) != DeviceStatus::kOk) return false;
    if (!controller_.reset(state.theta_A)) return false;
    return master_.activate() && ft_.activate() && joints_.activate();
  }

  void stop() {
    joints_.deactivate();
    ft_.deactivate();
    master_.deactivate();
  }

  /// One control period. Returns the outputs of this step (also kept as last()).
  const Outputs& tick() {
    typename Controller::Inputs in;
    in.master_ok = master_.read_rate(in.xdot_C) == DeviceStatus::kOk;
    in.ft_ok = ft_.read_wrench(in.F_S) == DeviceStatus::kOk;
    JointState<Scalar, kJoints> state;
    in.joints_ok = joints_.read_state(state) == DeviceStatus::kOk;
    in.theta_A = state.theta_A;
    in.thetadot_A = state.thetadot_A;

    controller_.step(in, out_);

    JointCommand<Scalar, kJoints> cmd;
    cmd.theta_C = out_.theta_C;
    cmd.thetadot_C = out_.thetadot_C;
    cmd.effort = out_.effort;
    write_ok_ = joints_.write_command(cmd) == DeviceStatus::kOk;
    ++count_;
    return out_;
  }

  const Outputs& last() const { return out_; }
  std::uint64_t count() const { return count_; }
  bool last_write_ok() const { return write_ok_; }

 private:
  Controller& controller_;
  MasterDevice<Scalar, kCart>& master_;
  ForceTorqueSensor<Scalar, kCart>& ft_;
  JointActuators<Scalar, kJoints>& joints_;
  Outputs out_{};
  std::uint64_t count_ = 0;
  bool write_ok_ = false;
};

}  // namespace ntrfc::hal
