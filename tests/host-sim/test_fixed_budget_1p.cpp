// The fixed-point core's error budget against double on the paper's 1P scenarios (issue 6):
// steady force within 0.5%, settling time within 2%, no saturation.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "ntrfc/sim/run_1p.hpp"
#include "ntrfc/sim/scenario_1p.hpp"

namespace {

using ntrfc::sim::ScalarKind;

ntrfc::sim::Summary1P run(const std::string& name, ScalarKind k) {
  auto l = ntrfc::sim::load_scenario_1p(std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/" + name,
                                        {"run.duration=10"});
  EXPECT_TRUE(l.ok) << l.error;
  l.scenario.scalar = k;
  return ntrfc::sim::run_1p(l.scenario, nullptr);
}

void expect_within_budget(const std::string& name, ScalarKind k) {
  const auto ref = run(name, ScalarKind::kDouble);
  const auto q = run(name, k);
  ASSERT_TRUE(ref.metrics.settled && q.metrics.settled) << name;
  EXPECT_NEAR(q.f_Mss_N, ref.f_Mss_N, 0.005 * std::fabs(ref.f_Mss_N)) << name << " " << to_string(k);
  EXPECT_NEAR(q.metrics.ts_s, ref.metrics.ts_s, 0.02 * ref.metrics.ts_s) << name << " " << to_string(k);
  EXPECT_EQ(q.fixed_overflows, 0u) << name << " " << to_string(k);
  EXPECT_EQ(q.held_ticks, 0) << name << " " << to_string(k);
}

TEST(FixedBudget1P, Q20OnBothPaperEnvironments) {
  expect_within_budget("1p_paper.toml", ScalarKind::kQ20);
  expect_within_budget("1p_stiff.toml", ScalarKind::kQ20);
}

TEST(FixedBudget1P, Q16OnBothPaperEnvironments) {
  expect_within_budget("1p_paper.toml", ScalarKind::kQ16);
  expect_within_budget("1p_stiff.toml", ScalarKind::kQ16);
}

TEST(FixedBudget1P, TheCarriedRemainderIsWhatMeetsTheBudget) {
  // Without it (rounding each rate x dt product) Q11.20 settled 6.5% fast at 0.47% low force;
  // with it the settling time is within 0.2% of double's. Checked here so that a regression in
  // integrate_rate shows as the budget it breaks.
  const auto ref = run("1p_paper.toml", ScalarKind::kDouble);
  const auto q = run("1p_paper.toml", ScalarKind::kQ20);
  EXPECT_NEAR(q.metrics.ts_s, ref.metrics.ts_s, 0.002 * ref.metrics.ts_s + 1e-3);
  EXPECT_NEAR(q.f_Mss_N, ref.f_Mss_N, 1e-5 * std::fabs(ref.f_Mss_N));
}

}  // namespace
