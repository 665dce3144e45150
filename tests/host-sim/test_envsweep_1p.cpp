// The 1P against walls from soft to rigid (issue 15, "measure first"): the paper law's figures
// across the sweep, as the README's table gives them, and what the sweep computes beside them.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "ntrfc/sim/envsweep_1p.hpp"
#include "ntrfc/sim/scenario_1p.hpp"

using namespace ntrfc::sim;

namespace {
Scenario1P paper_scenario() {
  const ScenarioLoad l = load_scenario_1p(std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/1p_paper.toml", {"run.duration=8"});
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
    EXPECT_TRUE(p.stable_eq9) << k;  // the linear contact loop is stable at every point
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
