// The 6-dof benchmark setting, shared by the Google Benchmark cases and the instruction counter:
// the Merlin MR6500 with an L-shaped tool offset and a payload, at a nominal pose or in the wrist
// singular neighbourhood (q5 = 0.005 rad: sigma_min below the damping threshold).
#pragma once

#include <kdl/chain.hpp>

#include "ntrfc/controller.hpp"
#include "ntrfc/merlin_lab.hpp"
#include "ntrfc/robots.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"

namespace bench {

template <class S>
typename ntrfc::SerialChainKinematics<S, 6>::Config merlin_config() {
  return ntrfc::merlin_lab_config<S>();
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

inline KDL::Frame kdl(const ntrfc::Transform<double>& T) {
  return KDL::Frame(KDL::Rotation(T.R(0, 0), T.R(0, 1), T.R(0, 2), T.R(1, 0), T.R(1, 1), T.R(1, 2), T.R(2, 0),
                                  T.R(2, 1), T.R(2, 2)),
                    KDL::Vector(T.p(0), T.p(1), T.p(2)));
}

/// The same chain and tool for KDL.
inline KDL::Chain kdl_chain() {
  const auto c = merlin_config<double>();
  KDL::Chain chain;
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), kdl(c.chain.joints[0].origin)));
  for (int i = 0; i < 6; ++i) {
    const auto& j = c.chain.joints[static_cast<size_t>(i)];
    const auto tip = i + 1 < 6 ? c.chain.joints[static_cast<size_t>(i + 1)].origin : c.chain.T_last_F * c.T_F_T;
    chain.addSegment(KDL::Segment(
        KDL::Joint("j", KDL::Vector::Zero(), KDL::Vector(j.axis(0), j.axis(1), j.axis(2)), KDL::Joint::RotAxis),
        kdl(tip)));
  }
  return chain;
}

}  // namespace bench
