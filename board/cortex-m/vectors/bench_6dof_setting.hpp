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
// The Merlin's chain as urdf2hpp writes it from board/robots/merlin_mr6500.urdf (no XML parser on
// bare metal; bit for bit the built-in merlin_mr6500(), UrdfArm.GeneratedHeaderIsCurrent...).
#include "../../robots/urdf_chains/merlin_mr6500_chain.hpp"

namespace bench {

template <class S>
typename ntrfc::SerialChainKinematics<S, 6>::Config merlin_config() {
  typename ntrfc::SerialChainKinematics<S, 6>::Config c;
  c.chain = ntrfc::urdf::merlin_mr6500_chain<S>();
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

// The controller's parameters and inputs for either arm (N = 6: the Merlin, 7: the Panda).
template <class S, int N>
typename ntrfc::NtrfcController<S, ntrfc::SerialChainKinematics<S, N>>::Params params(
    const ntrfc::SerialChainKinematics<S, N>& kin) {
  typename ntrfc::NtrfcController<S, ntrfc::SerialChainKinematics<S, N>>::Params p;
  p.law.K_F.setConstant(S(-0.01));
  kin.limits(p.theta_min, p.theta_max, p.thetadot_max);
  return p;
}

template <class S, int N>
typename ntrfc::NtrfcController<S, ntrfc::SerialChainKinematics<S, N>>::Inputs inputs(const ntrfc::Joints<S, N>& q) {
  typename ntrfc::NtrfcController<S, ntrfc::SerialChainKinematics<S, N>>::Inputs in;
  in.master_ok = in.ft_ok = in.joints_ok = true;
  in.theta_A = q;
  in.xdot_C << S(0.01), S(-0.02), S(0.01), S(0), S(0), S(0);
  in.F_S << S(1), S(-2), S(3), S(0.1), S(0.2), S(-0.1);
  return in;
}

// The 7-dof setting (issue 14): the Franka Panda (robots.hpp panda()) with a tool 0.1 m out on the
// flange, the same payload, and the null space's joint-limit avoidance on; nominal at the ready
// pose with joint 1 0.3 rad from its stop (inside the push's zone: the projection is computed), or
// next to a shoulder-and-wrist singularity (sigma_min below the damping threshold).
template <class S>
typename ntrfc::SerialChainKinematics<S, 7>::Config panda_config() {
  typename ntrfc::SerialChainKinematics<S, 7>::Config c;
  c.chain = ntrfc::panda<S>();
  c.T_F_T = ntrfc::from_xyz_rpy<S>(ntrfc::Vec3<S>(S(0), S(0), S(0.1)), ntrfc::Vec3<S>(S(0), S(0), S(0)));
  c.payload_mass_kg = S(1.2);
  c.payload_com_S = ntrfc::Vec3<S>(S(0), S(0), S(0.08));
  c.null_space.gain = S(1);
  c.null_space.zone_rad = S(0.5);
  c.null_space.margin_rad = S(0.1);
  return c;
}

template <class S>
ntrfc::Joints<S, 7> pose7(bool singular) {
  ntrfc::Joints<S, 7> q;
  if (singular)
    q << S(0.3), S(0.005), S(1.46), S(-2.76), S(-0.18), S(0.005), S(-1.0);
  else
    q << S(2.6), S(-0.785398), S(0), S(-2.356194), S(0), S(1.570796), S(0.785398);
  return q;
}

}  // namespace bench
