// The arm the 6-dof controller tests share: the Merlin MR6500 with a sensor on the flange and the
// L-shaped peg tip, the controller's parameters and inputs.
#pragma once

#include "ntrfc/controller.hpp"
#include "ntrfc/robots.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"

namespace ntrfc::test {

using Kin = SerialChainKinematics<double, 6>;
using Controller = NtrfcController<double, Kin>;
using Q = Joints<double, 6>;
using W = Wrench<double>;

inline const Q kMerlinNominal = (Q() << -1.0, 0.4, -0.6, 0.3, 0.6, 0.2).finished();

inline Kin::Config merlin_config(MrfAttachment mrf = MrfAttachment::kTool) {
  Kin::Config c;
  c.chain = merlin_mr6500<double>();
  c.T_F_S = from_xyz_rpy<double>(Vec3<double>(-0.03, 0, 0), Vec3<double>(0, M_PI / 2, 0));  // sensor on the flange
  c.T_F_T = from_xyz_rpy<double>(Vec3<double>(-0.20, 0.08, 0.02), Vec3<double>(0.2, -0.1, 0.4));  // L-shaped peg tip
  c.mrf = mrf;
  c.R_B_M_fixed = rpy<double>(0.0, 0.0, 0.5);
  return c;
}

inline Controller::Params params(const Kin& kin) {
  Controller::Params p;
  p.dt_s = 0.001;
  p.law.K_F << -0.01, -0.02, -0.03, -0.4, -0.5, -0.6;
  kin.limits(p.theta_min, p.theta_max, p.thetadot_max);
  return p;
}

inline Controller::Inputs inputs(const Q& theta_A, const W& F_S, const Twist<double>& xdot_C = Twist<double>::Zero()) {
  Controller::Inputs in;
  in.theta_A = theta_A;
  in.F_S = F_S;
  in.xdot_C = xdot_C;
  in.master_ok = in.ft_ok = in.joints_ok = true;
  return in;
}

}  // namespace ntrfc::test
