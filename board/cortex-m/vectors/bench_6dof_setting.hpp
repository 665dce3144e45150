// The 6-dof benchmark setting, shared by the Cortex-M images (the bench and the recorded 6-dof
// self-test), the host's Google Benchmark cases and instruction counter (tools/bench), and the
// fixed-point precision test: the Merlin MR6500 with an L-shaped tool offset ({T} 0.2 m back,
// 0.08 m across and 0.02 m up from the flange, turned 0.2/-0.1/0.4 rad) carrying a 1.2 kg payload
// 0.08 m along the sensor's Z, at a nominal pose or in the wrist singular neighbourhood
// (q5 = 0.005 rad: sigma_min below the damping threshold). Data, not configuration: a board reads
// its own from its config file. It lives with the images (the lowest layer that uses it); no KDL
// here (tools/bench/bench_6dof_setup.hpp adds the KDL chain).
#pragma once

#include "ntrfc/controller.hpp"
#include "ntrfc/robots.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"

namespace bench {

template <class S>
typename ntrfc::SerialChainKinematics<S, 6>::Config merlin_config() {
  typename ntrfc::SerialChainKinematics<S, 6>::Config c;
  c.chain = ntrfc::merlin_mr6500<S>();
  c.T_F_T = ntrfc::from_xyz_rpy<S>(ntrfc::Vec3<S>(S(-0.2), S(0.08), S(0.02)), ntrfc::Vec3<S>(S(0.2), S(-0.1), S(0.4)));
  c.payload_mass_kg = S(1.2);
  c.payload_com_S = ntrfc::Vec3<S>(S(0), S(0), S(0.08));
  return c;
}

template <class S>
ntrfc::Joints<S, 6> pose(bool singular) {
  ntrfc::Joints<S, 6> q;
  q << S(-1.0), S(0.4), S(-0.6), S(0.3), singular ? S(0.005) : S(0.6), S(0.2);
  return q;
}

template <class S>
typename ntrfc::NtrfcController<S, ntrfc::SerialChainKinematics<S, 6>>::Params params(
    const ntrfc::SerialChainKinematics<S, 6>& kin) {
  typename ntrfc::NtrfcController<S, ntrfc::SerialChainKinematics<S, 6>>::Params p;
  p.law.K_F.setConstant(S(-0.01));
  kin.limits(p.theta_min, p.theta_max, p.thetadot_max);
  return p;
}

template <class S>
typename ntrfc::NtrfcController<S, ntrfc::SerialChainKinematics<S, 6>>::Inputs inputs(const ntrfc::Joints<S, 6>& q) {
  typename ntrfc::NtrfcController<S, ntrfc::SerialChainKinematics<S, 6>>::Inputs in;
  in.master_ok = in.ft_ok = in.joints_ok = true;
  in.theta_A = q;
  in.xdot_C << S(0.01), S(-0.02), S(0.01), S(0), S(0), S(0);
  in.F_S << S(1), S(-2), S(3), S(0.1), S(0.2), S(-0.1);
  return in;
}

}  // namespace bench
