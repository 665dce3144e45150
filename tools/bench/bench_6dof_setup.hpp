// The 6-dof benchmark setting (bench_6dof_setting.hpp) and the same chain and tool for KDL.
#pragma once

#include <kdl/chain.hpp>

#include "bench_6dof_setting.hpp"

namespace bench {

inline KDL::Frame kdl(const ntrfc::Transform<double>& T) {
  return KDL::Frame(KDL::Rotation(T.R(0, 0), T.R(0, 1), T.R(0, 2), T.R(1, 0), T.R(1, 1), T.R(1, 2), T.R(2, 0),
                                  T.R(2, 1), T.R(2, 2)),
                    KDL::Vector(T.p(0), T.p(1), T.p(2)));
}

/// The same chain and tool for KDL, from a setting's config (merlin_config, panda_config).
template <class Config>
KDL::Chain kdl_chain_of(const Config& c, int joints) {
  KDL::Chain chain;
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), kdl(c.chain.joints[0].origin)));
  for (int i = 0; i < joints; ++i) {
    const auto& j = c.chain.joints[static_cast<size_t>(i)];
    const auto tip = i + 1 < joints ? c.chain.joints[static_cast<size_t>(i + 1)].origin : c.chain.T_last_F * c.T_F_T;
    chain.addSegment(KDL::Segment(
        KDL::Joint("j", KDL::Vector::Zero(), KDL::Vector(j.axis(0), j.axis(1), j.axis(2)), KDL::Joint::RotAxis),
        kdl(tip)));
  }
  return chain;
}

inline KDL::Chain kdl_chain() { return kdl_chain_of(merlin_config<double>(), 6); }
/// The 7-dof setting's (the Panda).
inline KDL::Chain kdl_chain7() { return kdl_chain_of(panda_config<double>(), 7); }

}  // namespace bench
