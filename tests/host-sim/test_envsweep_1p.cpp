// The 1P against walls from soft to rigid (issue 15): the paper law's figures across the sweep
// and the shaped law against the goals, as the README's table gives them; the stability
// verdicts against the roots at every point.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "ntrfc/sim/envsweep_1p.hpp"
#include "ntrfc/sim/scenario_1p.hpp"

using namespace ntrfc::sim;

namespace {
Scenario1P paper_scenario(const char* law = "paper") {
  const ScenarioLoad l = load_scenario_1p(std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/1p_paper.toml",
                                          {"run.duration=8", std::string("fma.law=") + law});
  EXPECT_TRUE(l.ok) << l.error;
  return l.scenario;
}
}  // namespace

TEST(EnvSweep1P, ThePaperLawAcrossTheSweep) {
  const Scenario1P s = paper_scenario();
  ASSERT_EQ(envsweep_stiffnesses().size(), 7u);
  for (double k : envsweep_stiffnesses()) {
    const EnvSweepPoint p = envsweep_point(s, k);
    EXPECT_DOUBLE_EQ(p.c_E_Ns_per_m, k / 1000);
    EXPECT_TRUE(p.run.contacted) << k;
    EXPECT_TRUE(p.stability.stable()) << k;  // the linear contact loop, continuous and at 1 kHz
    EXPECT_EQ(p.stability.law.branch, LawBranch::kPaper);
    EXPECT_LT(std::fabs(p.steady_error_pct), 0.5) << k;  // F_M = xdot_C/k_F in steady contact
    // The one-sample reference: the wall's push in one period at the approach speed, and f_ss.
    EXPECT_NEAR(p.impact_reference_N, k * 0.1 * 1e-3 + 0.1 / 0.0225, 1e-9) << k;
    EXPECT_GE(p.peak_force_N, std::fabs(p.run.f_Mss_N) - 1e-6) << k;
  }
  // The paper's environment: T_S 0.83 s, no overshoot (the paper's optimum, Sec. 3.2).
  const EnvSweepPoint paper = envsweep_point(s, 1e3);
  EXPECT_NEAR(paper.run.metrics.ts_s, 0.83, 0.01);
  EXPECT_LT(paper.run.metrics.overshoot_pct, 0.1);
  // Soft: slow (T_S above 2 s); rigid: the first impact overshoots by more than 3x and the device
  // bounces off the wall once, the weakness the adaptive law is for.
  EXPECT_GT(envsweep_point(s, 1e2).run.metrics.ts_s, 2.0);
  const EnvSweepPoint rigid = envsweep_point(s, 1e5);
  EXPECT_GT(rigid.run.metrics.overshoot_pct, 300);
  EXPECT_GE(rigid.run.separations, 1);
  EXPECT_GT(rigid.peak_force_N, rigid.impact_reference_N);
}

TEST(EnvSweep1P, TheShapedLawMeetsTheGoals) {
  const Scenario1P s = paper_scenario("shaped");
  ASSERT_EQ(s.law, ntrfc::FmaLaw::kShaped);
  for (double k : envsweep_stiffnesses()) {
    const EnvSweepPoint p = envsweep_point(s, k);
    const auto& m = p.run.metrics;
    EXPECT_TRUE(p.stability.stable()) << k;
    EXPECT_LE(std::fabs(p.steady_error_pct), 0.5) << k;  // F_M = xdot_C/k_F, the DC gain is K_F
    EXPECT_EQ(p.run.separations, 0) << k;
    EXPECT_LE(m.ts_s, 1.0) << k;
    if (k <= 3e3) {
      EXPECT_LE(m.overshoot_pct, 10) << k;
      EXPECT_LE(m.wiggle_pct, 10) << k;
    } else {
      EXPECT_LE(p.peak_force_N, 1.5 * p.impact_reference_N) << k;
      // The first sample's bound (no accommodating law can wiggle less) holds.
      EXPECT_GE(m.wiggle_pct, p.wiggle_bound_pct - 1e-9) << k;
    }
    if (k >= 1e4 && k <= 3e4) {
      EXPECT_LE(m.wiggle_pct, 25) << k;
    }
    EXPECT_TRUE(p.goals.met() || k == 1e5) << k << ": " << p.goals.missed();
  }
  // Rigid: the goal PW <= 25 % is out of reach, the first contact sample alone is 3.5 f_ss; the law
  // stays within 30 points of that bound, without bouncing off the wall.
  const EnvSweepPoint rigid = envsweep_point(s, 1e5);
  EXPECT_GT(rigid.wiggle_bound_pct, 200);
  EXPECT_LT(rigid.run.metrics.wiggle_pct - rigid.wiggle_bound_pct, 30);
  // Faster than the paper law where it was slow: soft walls settle within 1 s.
  EXPECT_LT(envsweep_point(s, 1e2).run.metrics.ts_s, 0.5 * envsweep_point(paper_scenario(), 1e2).run.metrics.ts_s);
}

TEST(EnvSweep1P, TheShapedLawsBranchesAndTheCap) {
  // The rate branch alone (no cap) would be unstable on the two stiffest walls at 1 kHz; those are
  // the points where kappa > 1, i.e. where the cap binds and the speed branch holds.
  const Scenario1P s = paper_scenario("shaped");
  const ShapedLawParams sp{s.boost, s.boost_rate_mps, s.tau_d_s, s.damping_cap};
  for (double k : envsweep_stiffnesses()) {
    Scenario1P sk = s;
    sk.plant.k_E = k;
    sk.plant.c_E = k / 1000;
    const double mu = steady_mu(sp, s.op.rate_mps);
    LinearLaw rate{LawBranch::kRate, s.k_F, mu, s.tau_d_s, 0};
    LinearLaw speed{LawBranch::kSpeed, s.k_F, mu, 0, s.damping_cap};
    const ContactStability r = contact_stability(sk.linear(), rate, s.dt_s());
    const ContactStability v = contact_stability(sk.linear(), speed, s.dt_s());
    EXPECT_TRUE(r.continuous_agrees() && r.discrete_agrees() && v.continuous_agrees() && v.discrete_agrees()) << k;
    EXPECT_TRUE(r.routh) << k;  // continuous: the force-rate damping is benign
    EXPECT_TRUE(v.stable()) << k;
    const bool binds = damping_ratio_kappa(sp, s.k_F, mu, k) > 1;
    EXPECT_EQ(binds, k >= 3e4) << k;
    EXPECT_EQ(r.jury, !binds) << k;  // sampled: unstable exactly where the cap takes over
  }
}
