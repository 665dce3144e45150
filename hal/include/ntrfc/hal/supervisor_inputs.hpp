// What a board's supervised tick hands the supervisor: the controller's inputs as read this tick,
// last tick's outputs, and the devices' status as the supervisor's link conditions. One place for
// every board (the Linux board's Board1P, host-sim's 6-dof Lab6).
#pragma once

#include "ntrfc/controller.hpp"
#include "ntrfc/hal/devices.hpp"
#include "ntrfc/supervisor.hpp"

namespace ntrfc::hal {

constexpr LinkStatus link_status(DeviceStatus s) {
  return s == DeviceStatus::kOk ? LinkStatus::kOk : s == DeviceStatus::kStale ? LinkStatus::kStale : LinkStatus::kFault;
}

/// The supervisor's inputs from this tick's readings; servo, bus, overrun and emergency stop are
/// the board's to fill in.
template <class Scalar, int NCart, int NJoint>
SupervisorInputs<Scalar, NCart, NJoint> supervisor_inputs(const NtrfcInputs<Scalar, NCart, NJoint>& in,
                                                          const NtrfcOutputs<Scalar, NCart, NJoint>& last,
                                                          DeviceStatus master, DeviceStatus ft) {
  SupervisorInputs<Scalar, NCart, NJoint> si;
  si.xdot_C = in.xdot_C;
  si.F_S = in.F_S;
  si.F_M = last.F_M;
  si.theta_A = in.theta_A;
  si.thetadot_A = in.thetadot_A;
  si.theta_C = last.theta_C;
  si.master = link_status(master);
  si.ft = link_status(ft);
  return si;
}

}  // namespace ntrfc::hal
