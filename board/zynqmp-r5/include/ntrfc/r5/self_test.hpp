// The board image's power-on self-test of its numerics, before the control loop starts: a copy of
// the controller, configured with the baked parameters, and a copy of the supervisor with the
// baked limits, run a few hundred steps of a free-motion command (from the joints' mid-range, or an
// arm's start pose) and must give finite commands that stay inside the limits, with the
// supervisor enabled throughout.
//
// Under QEMU it has a second use: the emulator translates code the first time it runs (0.5 to
// 6.5 ms for the first ticks of the running phase, measured on rpu-cpu[0]), so without a
// rehearsal the first running ticks overrun their deadlines three in a row, which is a
// supervisor stop. The self-test runs the same instantiations, so the loop starts warm. On
// silicon it costs a few hundred microseconds once.
#pragma once

#include <cmath>

#include "ntrfc/config/controller_setup.hpp"
#include "ntrfc/supervisor.hpp"

namespace ntrfc::r5 {

template <class Controller, class Config>
bool controller_self_test(const Config& c) {
  using S = typename Controller::ScalarType;
  constexpr int kCart = Controller::kCart, kJoints = Controller::kJoints;
  using Sup = Supervisor<S, kCart, kJoints>;
  Controller ctl = [&] {
    if constexpr (kCart == 1) return Controller();
    else return Controller(typename Controller::KinematicsType(config::arm_kinematics<S, kJoints>(c)));
  }();
  if (ctl.configure(config::controller_params<typename Controller::Params, kCart, kJoints>(c)) != ConfigStatus::kOk) return false;
  Sup sup(config::supervisor_limits<typename Sup::Limits, kCart, kJoints>(c));
  typename Controller::Inputs in;
  typename Controller::Outputs out;
  for (int j = 0; j < kJoints; ++j) {  // the 1P: mid-range; an arm: its start pose, clear of singularities
    const auto& jc = c.joints[static_cast<std::size_t>(j)];
    if constexpr (kCart == 1) in.theta_A(j) = static_cast<S>(0.5 * (jc.min + jc.max));
    else in.theta_A(j) = static_cast<S>(c.arm().start_q[static_cast<std::size_t>(j)]);
  }
  if (!ctl.reset(in.theta_A) || !sup.enable() || !sup.drives_enabled()) return false;
  typename Sup::Inputs si;
  si.theta_A = si.theta_C = in.theta_A;
  in.master_ok = in.ft_ok = in.joints_ok = true;
  bool ok = true;
  for (int k = 0; k < 200 && ok; ++k) {
    typename Controller::CartVec xdot = Controller::CartVec::Zero();
    xdot(0) = static_cast<S>(0.001 * k);  // a ramp in free motion: 0.2 m/s (or rad/s) at the end
    si.xdot_C = xdot;
    in.xdot_C = sup.update(si);
    in.F_S = Controller::CartVec::Zero();
    ctl.step(in, out);
    for (int j = 0; j < kJoints; ++j) {
      const auto& jc = c.joints[static_cast<std::size_t>(j)];
      const double t = static_cast<double>(out.theta_C(j));
      ok = ok && std::isfinite(t) && t >= jc.min && t <= jc.max;
    }
    ok = ok && sup.state() == SupervisorState::kEnabled;
    in.theta_A = out.theta_C;  // an ideal joint
    si.theta_A = si.theta_C = out.theta_C;
  }
  return ok;
}

}  // namespace ntrfc::r5
