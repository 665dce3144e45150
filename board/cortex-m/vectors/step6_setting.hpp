// The setting of the recorded 6-dof self-test (board/cortex-m): the benchmark arm (the Merlin
// MR6500 with its tool and payload, board/cortex-m/vectors/bench_6dof_setting.hpp) with joint servo gains,
// and the length of the record. The generator (gen_step6_vectors.cpp) and the image both use it.
#pragma once

#include "bench_6dof_setting.hpp"

namespace step6 {

constexpr int kTickCount = 80;   ///< ticks in the record: half in the regular workspace, half through the wrist singularity
constexpr int kGroups = 5;       ///< thetadot_C, theta_C, effort, F_M, sigma_min

template <class S>
using Kin = ntrfc::SerialChainKinematics<S, 6>;
template <class S>
using Controller = ntrfc::NtrfcController<S, Kin<S>>;

template <class S>
typename Controller<S>::Params params(const Kin<S>& kin) {
  typename Controller<S>::Params p = bench::params<S>(kin);
  p.servo.kP.setConstant(S(200));
  p.servo.kD.setConstant(S(5));
  return p;
}

}  // namespace step6
