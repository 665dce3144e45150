// The 6-dof step on the fixed-point core against double (issue 6's budget: joint rates within
// 1e-3 relative in the regular workspace, no saturation): the mixed design (Q11.20 controller,
// float geometry and solve) meets it; Q11.20 throughout saturates in the solve (the sigma_min
// estimate that steers the damping), which is why the mixed design is the one shipped. Merlin MR6500 with an L-shaped tool and a payload, 300 random poses,
// those with sigma_min >= 0.05 counted as regular.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ntrfc/controller.hpp"
#include "ntrfc/fixed.hpp"
#include "bench_6dof_setting.hpp"
#include "ntrfc/mixed_kinematics.hpp"
#include "ntrfc/robots.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"

namespace {

using namespace ntrfc;

template <class S>
typename SerialChainKinematics<S, 6>::Config merlin() {
  return bench::merlin_config<S>();
}

struct Sample {
  double q[6], xdot[6], F[6];
};

/// Two steps from rest (the second one with the inertial term primed), the joint rates.
template <class S, class Kin>
Joints<double, 6> rates(Kin kin, const Sample& s, double& sigma_min) {
  using C = NtrfcController<S, Kin>;
  typename C::Params p;
  p.law.K_F.setConstant(S(-0.01));
  C c(kin);
  EXPECT_EQ(c.configure(p), ConfigStatus::kOk);
  typename C::Inputs in;
  in.master_ok = in.ft_ok = in.joints_ok = true;
  for (int i = 0; i < 6; ++i) {
    in.theta_A(i) = S(s.q[i]);
    in.xdot_C(i) = S(s.xdot[i]);
    in.F_S(i) = S(s.F[i]);
  }
  EXPECT_TRUE(c.reset(in.theta_A));
  typename C::Outputs out;
  c.step(in, out);
  c.step(in, out);
  Joints<double, 6> r;
  for (int i = 0; i < 6; ++i) r(i) = static_cast<double>(out.thetadot_C(i));
  sigma_min = static_cast<double>(out.sigma_min);
  return r;
}

std::vector<Sample> samples() {
  std::mt19937 g(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Sample> v;
  for (int t = 0; t < 300; ++t) {
    Sample s{{2 * u(g), 0.3 + 0.5 * u(g), -0.6 + 0.5 * u(g), 2 * u(g), 0.6 + 0.4 * u(g), 2 * u(g)},
             {0.02 * u(g), 0.02 * u(g), 0.02 * u(g), 0.05 * u(g), 0.05 * u(g), 0.05 * u(g)},
             {5 * u(g), 5 * u(g), 5 * u(g), 0.5 * u(g), 0.5 * u(g), 0.5 * u(g)}};
    v.push_back(s);
  }
  return v;
}

struct Budget {
  int regular = 0;
  double worst = 0;
  std::uint32_t overflows = 0;
};

template <class S, class Kin>
Budget measure(const Kin& kin) {
  Budget b;
  const SerialChainKinematics<double, 6> ref_kin(merlin<double>());
  reset_fixed_overflows();
  for (const Sample& s : samples()) {
    double sd = 0, sq = 0;
    const auto ref = rates<double>(ref_kin, s, sd);
    const auto got = rates<S>(kin, s, sq);
    if (sd < 0.05) continue;
    ++b.regular;
    b.worst = std::fmax(b.worst, (got - ref).norm() / ref.norm());
  }
  b.overflows = fixed_overflows();
  return b;
}

TEST(Fixed6Dof, MixedDesignMeetsTheBudgetInTheRegularWorkspace) {
  using Mixed = MixedPrecisionKinematics<Q20, float, SerialChainKinematics<float, 6>>;
  const Budget b = measure<Q20>(Mixed(SerialChainKinematics<float, 6>(merlin<float>())));
  EXPECT_GT(b.regular, 200);
  EXPECT_LE(b.worst, 1e-3) << "worst relative joint-rate error " << b.worst;
  EXPECT_EQ(b.overflows, 0u);
  RecordProperty("mixed_worst_rel_error", std::to_string(b.worst));
}

TEST(Fixed6Dof, Q20ThroughoutLacksTheDynamicRangeOfTheSolve) {
  // A measurement that backs the design choice: if it ever stops failing the budget, the
  // mixed design is no longer needed and docs/fixed-point.md should say so.
  const Budget b = measure<Q20>(SerialChainKinematics<Q20, 6>(merlin<Q20>()));
  EXPECT_TRUE(b.worst > 1e-3 || b.overflows > 0) << b.worst << " " << b.overflows;
  RecordProperty("q20_worst_rel_error", std::to_string(b.worst));
  RecordProperty("q20_overflows", std::to_string(b.overflows));
}

}  // namespace
