// The full 6-dof NTRFC step (FK + Jacobian + singular-value estimate + solve + FMA + wrench
// transform + integration + servo) against KDL's JntToJac + ChainIkSolverVel_pinv::CartToJnt on
// the same chain (the Merlin MR6500 with a tool offset). Wall-clock on a shared VM is noisy:
// tools/bench/icount gives the deterministic instruction counts of the same paths.
#include <benchmark/benchmark.h>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "bench_6dof_setup.hpp"

namespace {

using namespace ntrfc;

// state.range(0): 0 nominal, 1 singular neighbourhood (sigma_min below the damping threshold).
template <class S>
void BM_Step6(benchmark::State& state) {
  using Kin = SerialChainKinematics<S, 6>;
  Kin kin(bench::merlin_config<S>());
  NtrfcController<S, Kin> ctl(kin);
  ctl.configure(bench::params<S>(kin));
  const Joints<S, 6> q = bench::pose<S>(state.range(0) != 0);
  ctl.reset(q);
  const auto in = bench::inputs<S>(q);
  typename NtrfcController<S, Kin>::Outputs out;
  for (auto _ : state) {
    ctl.step(in, out);
    benchmark::DoNotOptimize(out.thetadot_C.data());
  }
  state.counters["sigma_min"] = static_cast<double>(out.sigma_min);
  state.counters["damping"] = static_cast<double>(ctl.kinematics().rate_telemetry().lambda);
  state.SetLabel(state.range(0) ? "singular neighbourhood" : "nominal");
}
BENCHMARK_TEMPLATE(BM_Step6, double)->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_Step6, float)->Arg(0)->Arg(1);

// KDL's resolved-rate path on the same chain: JntToJac + ChainIkSolverVel_pinv::CartToJnt (SVD).
void BM_KdlJacobianAndPinv(benchmark::State& state) {
  const KDL::Chain chain = bench::kdl_chain();
  KDL::ChainJntToJacSolver jac(chain);
  KDL::ChainIkSolverVel_pinv ik(chain);
  KDL::JntArray q(6), qd(6);
  const auto qq = bench::pose<double>(state.range(0) != 0);
  for (int i = 0; i < 6; ++i) q(i) = qq(i);
  KDL::Jacobian J(6);
  const KDL::Twist t(KDL::Vector(0.01, -0.02, 0.01), KDL::Vector::Zero());
  for (auto _ : state) {
    jac.JntToJac(q, J);
    ik.CartToJnt(q, t, qd);
    benchmark::DoNotOptimize(qd.data.data());
    benchmark::DoNotOptimize(J.data.data());
  }
  state.SetLabel(state.range(0) ? "singular neighbourhood" : "nominal");
}
BENCHMARK(BM_KdlJacobianAndPinv)->Arg(0)->Arg(1);

}  // namespace
