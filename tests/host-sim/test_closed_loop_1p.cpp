// The firmware's control tick closed around the 1P plant: physics expectations.
#include <cmath>

#include <gtest/gtest.h>

#include "ntrfc/sim/run_1p.hpp"
#include "ntrfc/sim/scenario_1p.hpp"
#include "ntrfc/sim/stability_1p.hpp"

namespace {

using namespace ntrfc::sim;

Scenario1P paper() {
  const auto l = load_scenario_1p(std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/1p_paper.toml", {});
  EXPECT_TRUE(l.ok) << l.error;
  return l.scenario;
}

struct SteadyCase {
  double k_F, rate, k_E, c_E, m;
};

class SteadyForce : public ::testing::TestWithParam<SteadyCase> {};

TEST_P(SteadyForce, IsRateOverGainWithinHalfAPercent) {
  // Eq. 8: f_Mss = xdot_C / k_F, independent of the device and the environment.
  const SteadyCase c = GetParam();
  Scenario1P s = paper();
  s.k_F = c.k_F;
  s.op.rate_mps = c.rate;
  s.plant.k_E = c.k_E;
  s.plant.c_E = c.c_E;
  s.plant.m = c.m;
  s.duration_s = 30;
  ASSERT_EQ(validate_scenario_1p(s), "");
  for (ScalarKind scalar : {ScalarKind::kDouble, ScalarKind::kFloat}) {
    s.scalar = scalar;
    const Summary1P r = run_1p(s);
    ASSERT_TRUE(r.contacted);
    ASSERT_TRUE(r.stable);
    const double expect = c.rate / c.k_F;
    EXPECT_NEAR(r.f_Mss_N, expect, 0.005 * std::fabs(expect)) << (scalar == ScalarKind::kFloat ? "float" : "double");
    EXPECT_NEAR(r.x_ss_m, -expect / c.k_E, 0.005 * std::fabs(expect / c.k_E));
    EXPECT_EQ(r.held_ticks, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Sets, SteadyForce,
                         ::testing::Values(SteadyCase{-0.0225, 0.1, 1000, 1, 1},     // the paper
                                           SteadyCase{-0.0041, 0.1, 10000, 10, 1},   // the stiff paper case
                                           SteadyCase{-0.01, 0.05, 2000, 5, 2.5},
                                           SteadyCase{-0.05, 0.2, 500, 0.5, 0.5},
                                           SteadyCase{-0.002, 0.03, 20000, 20, 4},
                                           SteadyCase{-0.1, 0.15, 1000, 0, 1}),
                         [](const ::testing::TestParamInfo<SteadyCase>& i) {
                           const SteadyCase& c = i.param;
                           std::string n = "kF" + std::to_string(c.k_F) + "_rate" + std::to_string(c.rate) + "_kE" +
                                           std::to_string(static_cast<int>(c.k_E)) + "_m" + std::to_string(c.m);
                           for (char& ch : n) if (ch == '-' || ch == '.') ch = ch == '-' ? 'n' : 'p';
                           return n;
                         });

TEST(ClosedLoop1P, PaperExampleSettlesWhereThePaperSays) {
  const Summary1P r = run_1p(paper());
  EXPECT_NEAR(r.f_Mss_N, -4.44, 0.005);
  EXPECT_NEAR(r.x_ss_m, 0.00444, 0.000005);
  EXPECT_EQ(r.separations, 0);
  EXPECT_EQ(r.max_pull_N, 0.0);
}

TEST(ClosedLoop1P, FirmwareLoopConvergesToTheLinearModelInContact) {
  // Start at rest against the wall (attached, step input). The sampled firmware loop and the
  // continuous Eq. 6 model differ only by sampling (the servo acts on the end-of-period
  // command, a half-period lead), so the difference falls in proportion to the period.
  Scenario1P s = paper();
  s.plant.contact = ContactModel::kAttached;
  s.initial_L_A_m = s.plant.L_0 + 1e-12;
  s.op.ramp_time_s = 0;
  s.duration_s = 3;
  auto worst_difference = [&](double control_rate_hz) {
    Scenario1P r = s;
    r.control_rate_hz = control_rate_hz;
    r.plant_step_s = 0.1 / control_rate_hz;
    std::vector<double> f;
    run_1p_force(r, f);
    const auto lin = linear_contact_step(r.linear(), r.k_F, r.op.rate_mps, r.dt_s(), static_cast<int>(f.size()));
    double worst = 0;
    for (size_t i = 0; i < f.size(); ++i) worst = std::max(worst, std::fabs(f[i] - lin[i]));
    return worst / std::fabs(r.op.rate_mps / r.k_F);  // relative to the steady force
  };
  for (double k_F : {-0.0225, -0.05, -0.005}) {
    s.k_F = k_F;
    const double at_1k = worst_difference(1000), at_10k = worst_difference(10000);
    EXPECT_LT(at_1k, 0.03) << "k_F " << k_F;
    EXPECT_LT(at_10k, 0.15 * at_1k) << "k_F " << k_F;
  }
}

struct StabilityCase {
  Linear1PParams p;
  double k_F;
};

Scenario1P scenario_for(const Linear1PParams& p, double k_F) {
  Scenario1P s = paper();
  s.plant.m = p.m;
  s.plant.c_A = p.c_A;
  s.plant.k_E = p.k_E;
  s.plant.c_E = p.c_E;
  s.kP = p.kP;
  s.kD = p.kD;
  s.k_F = k_F;
  s.plant.contact = ContactModel::kAttached;  // the linear analysis' assumption
  s.duration_s = 60;
  return s;
}

TEST(ClosedLoop1P, GainsInsideTheStableSetDecayAndOutsideDoNot) {
  const Linear1PParams soft{1, 0.4, 1000, 1, 500, 75}, stiff{1, 0.4, 10000, 10, 500, 75};
  const Linear1PParams heavy{100, 0.4, 1000, 1, 500, 75};
  const auto heavy_set = stable_kF_set(heavy);
  ASSERT_EQ(heavy_set.size(), 2u);
  const double band_lo = heavy_set[0].hi, band_hi = heavy_set[1].lo;

  // Inside the computed stable set: every one decays to xdot_C / k_F.
  for (const auto& [p, ks] : std::vector<std::pair<Linear1PParams, std::vector<double>>>{
           {soft, {-0.3, -0.05, -0.0225, -0.005, -0.002}},
           {stiff, {-0.1, -0.0041, -0.001}},
           {heavy, {0.5 * band_hi, 0.2 * band_hi}}}) {
    for (double k : ks) {
      ASSERT_EQ(routh_check(p, k), RouthViolation::kNone);
      const Summary1P r = run_1p(scenario_for(p, k));
      EXPECT_TRUE(r.stable) << "m " << p.m << " k_E " << p.k_E << " k_F " << k;
    }
  }
  // Inside the heavy device's unstable band, and for k_F > 0: no decay.
  for (double k : {0.5 * (band_lo + band_hi), 2.0 * band_hi}) {
    ASSERT_EQ(routh_check(heavy, k), RouthViolation::kQuadratic);
    const Summary1P r = run_1p(scenario_for(heavy, k));
    EXPECT_FALSE(r.stable) << "heavy k_F " << k;
  }
  for (double k : {0.001, 0.02}) {
    const Summary1P r = run_1p(scenario_for(soft, k));
    EXPECT_FALSE(r.stable) << "soft k_F " << k;
    EXPECT_NE(validate_scenario_1p(scenario_for(soft, k)), "");  // and the loader refuses it
  }
}

TEST(ClosedLoop1P, ContactModelsAgreeWithoutSeparationAndDifferWithIt) {
  Scenario1P s = paper();
  s.plant.contact = ContactModel::kAttached;
  const Summary1P attached = run_1p(s);
  s.plant.contact = ContactModel::kUnilateral;
  const Summary1P wall = run_1p(s);
  EXPECT_NEAR(attached.f_Mss_N, wall.f_Mss_N, 1e-9);
  EXPECT_NEAR(attached.metrics.ts_s, wall.metrics.ts_s, 1e-9);

  // A hard, fast approach with a large gain: the wall lets go, the attached model pulls.
  s.k_F = -0.3;
  s.op.rate_mps = 0.5;
  s.op.ramp_time_s = 0.05;
  s.plant.k_E = 10000;
  s.plant.c_E = 10;
  const Summary1P bounce = run_1p(s);
  s.plant.contact = ContactModel::kAttached;
  const Summary1P glued = run_1p(s);
  EXPECT_GT(bounce.separations, 0);
  EXPECT_EQ(bounce.max_pull_N, 0.0);
  EXPECT_EQ(glued.separations, 0);
  EXPECT_GT(glued.max_pull_N, 0.1);
  // Both still end at xdot_C / k_F.
  EXPECT_NEAR(bounce.f_Mss_N, 0.5 / -0.3, 0.005 * 0.5 / 0.3);
  EXPECT_NEAR(glued.f_Mss_N, 0.5 / -0.3, 0.005 * 0.5 / 0.3);
}

TEST(ClosedLoop1P, IntegratorsAgreeOnThePaperRun) {
  Scenario1P s = paper();
  const Summary1P exact = run_1p(s);
  s.plant.integrator = Integrator::kRk4;
  s.plant_step_s = 1e-5;
  const Summary1P rk4 = run_1p(s);
  EXPECT_NEAR(exact.f_Mss_N, rk4.f_Mss_N, 1e-6);
  EXPECT_NEAR(exact.metrics.ts_s, rk4.metrics.ts_s, 1.5e-3);
  EXPECT_NEAR(exact.t_contact_s, rk4.t_contact_s, 1.5e-3);
}

TEST(ClosedLoop1P, DeadbandShiftsTheSteadyForceByItsWidth) {
  Scenario1P s = paper();
  s.deadband_N = 0.5;
  s.duration_s = 10;
  const Summary1P r = run_1p(s);
  EXPECT_NEAR(r.f_Mss_N, 0.1 / -0.0225 - 0.5, 0.005 * 4.94);
  EXPECT_NEAR(r.f_Mss_N, r.f_Mss_theory_N, 0.005 * 4.94);
}

TEST(ClosedLoop1P, FreeMotionFollowsEq3) {
  const Scenario1P s = paper();
  const auto fw = free_motion_step_firmware(s, 0.01, 2.0);
  const auto lin = free_motion_step_linear(s.linear(), 0.01, s.dt_s(), static_cast<int>(fw.size()));
  ASSERT_EQ(fw.size(), lin.size());
  double worst = 0;
  for (size_t i = 0; i < fw.size(); ++i) worst = std::max(worst, std::fabs(fw[i] - lin[i]));
  EXPECT_LT(worst, 0.05 * 0.01);  // within 5% of the step, sampling included
  EXPECT_NEAR(fw.back(), 0.01, 1e-6);
}

}  // namespace
