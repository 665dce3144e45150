// The paper law's linear contact loop (Eq. 6, Eq. 9), and both FMA laws' loops
// (contact_stability.hpp): the closed-form cubics against an independently derived state matrix,
// the sampled loop against the continuous one, the Jury test and the Faddeev-LeVerrier polynomial,
// and the paper law's verdict against Eq. 9. Eigen's eigensolver is the library's (sim::eigenvalues), compiled once there.
#include "ntrfc/sim/stability_1p.hpp"

#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "ntrfc/sim/contact_stability.hpp"
#include "ntrfc/sim/metrics.hpp"

namespace {

using namespace ntrfc::sim;

const Linear1PParams kSoft{1, 0.4, 1000, 1, 500, 75};
const Linear1PParams kStiff{1, 0.4, 10000, 10, 500, 75};
// A heavy device (m = 100): here the quadratic condition of Eq. 9 does bind.
const Linear1PParams kHeavy{100, 0.4, 1000, 1, 500, 75};

double max_real_root(const Linear1PParams& p, double k_F) {
  double re = -INFINITY;
  for (const auto& r : roots(contact_char_poly(p, k_F))) re = std::max(re, r.real());
  return re;
}

bool in_set(const std::vector<Interval>& set, double k) {
  for (const auto& iv : set) if (k > iv.lo && k < iv.hi) return true;
  return false;
}

TEST(Stability1P, Eq6MatchesTheStateSpaceModel) {
  // The paper's Eq. 6 coefficients against the block diagram written as a state-space model:
  // two independent derivations of the same closed loop.
  for (const auto& p : {kSoft, kStiff, kHeavy}) {
    for (double k : {-1.0, -0.1, -0.0225, -0.0041, -1e-4, 0.05}) {
      const auto ev = eigenvalues(linear_contact_matrix(p, k));
      auto r = roots(contact_char_poly(p, k));
      std::vector<double> a, b;
      for (int i = 0; i < 3; ++i) { a.push_back(ev[i].real() + 1e3 * ev[i].imag()); b.push_back(r[i].real() + 1e3 * r[i].imag()); }
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-6 * (1 + std::fabs(a[i]))) << "k_F " << k;
    }
  }
}

TEST(Stability1P, LinearSteadyStateIsRateOverGain) {
  // Final value theorem (Eq. 7): f_Mss = xdot_C / k_F, whatever the environment.
  for (const auto& p : {kSoft, kStiff}) {
    const auto f = linear_contact_step(p, -0.0225, 0.1, 1e-3, 20000);
    EXPECT_NEAR(f.back(), 0.1 / -0.0225, 1e-6);
  }
}

TEST(Stability1P, PaperEnvironmentsAreStableForEveryNegativeGain) {
  for (const auto& p : {kSoft, kStiff}) {
    const auto set = stable_kF_set(p);
    ASSERT_EQ(set.size(), 1u);
    EXPECT_TRUE(std::isinf(set[0].lo));
    EXPECT_EQ(set[0].hi, 0.0);
  }
}

TEST(Stability1P, ClosedFormAgreesWithTheRootsEverywhere) {
  for (const auto& p : {kSoft, kStiff, kHeavy}) {
    const auto set = stable_kF_set(p);
    for (int i = 0; i <= 400; ++i) {
      const double k = -std::pow(10.0, -6 + 8.0 * i / 400);  // -1e-6 .. -100
      const bool roots_stable = max_real_root(p, k) < 0;
      EXPECT_EQ(in_set(set, k), roots_stable) << "k_F " << k;
      EXPECT_EQ(routh_check(p, k) == RouthViolation::kNone, roots_stable) << "k_F " << k;
    }
    for (double k : {1e-4, 0.01, 1.0}) {
      EXPECT_FALSE(in_set(set, k));
      EXPECT_GT(max_real_root(p, k), 0);
      EXPECT_EQ(routh_check(p, k), RouthViolation::kA0);
    }
  }
}

TEST(Stability1P, HeavyDeviceHasAnUnstableBandOfNegativeGains) {
  const auto set = stable_kF_set(kHeavy);
  ASSERT_EQ(set.size(), 2u);
  const double d = set[0].hi, e = set[1].lo;
  EXPECT_LT(d, e);
  EXPECT_LT(e, 0.0);
  // The band edges are where a pair of roots crosses the imaginary axis.
  EXPECT_LT(max_real_root(kHeavy, d * 1.001), 0);
  EXPECT_GT(max_real_root(kHeavy, d * 0.999), 0);
  EXPECT_GT(max_real_root(kHeavy, e * 1.001), 0);
  EXPECT_LT(max_real_root(kHeavy, e * 0.999), 0);
  EXPECT_EQ(routh_check(kHeavy, 0.5 * (d + e)), RouthViolation::kQuadratic);
}

TEST(Stability1P, FreeMotionStepMatchesTheResidues) {
  // Y(s) = (kD s + kP) / (s (m s^2 + (c_A + kD) s + kP)): partial fractions in closed form.
  const auto& p = kSoft;
  const double a = p.m, b = p.c_A + p.kD, c = p.kP;
  const double disc = std::sqrt(b * b - 4 * a * c);
  const double p1 = (-b + disc) / (2 * a), p2 = (-b - disc) / (2 * a);
  const double r1 = (p.kD * p1 + p.kP) / (p1 * a * (p1 - p2));
  const double r2 = (p.kD * p2 + p.kP) / (p2 * a * (p2 - p1));
  const auto y = free_motion_step_linear(p, 1.0, 1e-3, 2000);
  for (int i = 0; i < 2000; i += 37) {
    const double t = i * 1e-3;
    EXPECT_NEAR(y[static_cast<size_t>(i)], 1 + r1 * std::exp(p1 * t) + r2 * std::exp(p2 * t), 1e-9);
  }
  // The paper's free-motion spec (6% overshoot, 0.25 s settling) is met by kP = 500, kD = 75.
  const auto m = response_metrics(y, 1e-3, 0);
  EXPECT_NEAR(m.overshoot_pct, 5.9, 0.1);
  EXPECT_LT(m.ts_s, 0.25);
}

}  // namespace

// --- both FMA laws (contact_stability.hpp) ---


namespace {

using namespace ntrfc::sim;

Linear1PParams wall(double k_E) { return {1.0, 0.4, k_E, k_E / 1000, 500, 75}; }

std::vector<LinearLaw> laws() {
  return {LinearLaw{LawBranch::kPaper, -0.0225, 1, 0, 0}, LinearLaw{LawBranch::kRate, -0.0225, 2.8, 0.01, 0},
          LinearLaw{LawBranch::kSpeed, -0.0225, 2.8, 0, 10}, LinearLaw{LawBranch::kRate, -0.0041, 1.5, 0.003, 0}};
}

}  // namespace

TEST(ContactStability, TheCubicsRootsAreTheStateMatrixsEigenvalues) {
  for (double k : {1e2, 1e3, 1e4, 1e5}) {
    for (const LinearLaw& law : laws()) {
      const auto r = roots(contact_char_poly(wall(k), law));
      const auto ev = eigenvalues(contact_state_matrix(wall(k), law));
      for (const auto& z : r) {
        double best = INFINITY;
        for (int i = 0; i < 3; ++i) best = std::fmin(best, std::abs(ev[static_cast<size_t>(i)] - z));
        EXPECT_LT(best, 1e-6 * std::fmax(1.0, std::abs(z))) << k << " " << to_string(law.branch) << " " << z;
      }
    }
  }
}

TEST(ContactStability, ThePaperLawsVerdictIsEq9) {
  for (double k : {1e2, 1e3, 1e4, 1e5}) {
    for (double k_F : {-0.2, -0.0225, -0.001, 0.001, 0.05}) {
      const ContactStability s = contact_stability(wall(k), LinearLaw{LawBranch::kPaper, k_F, 1, 0, 0}, 1e-3);
      EXPECT_EQ(s.routh, routh_check(wall(k), k_F) == RouthViolation::kNone) << k << " " << k_F;
      EXPECT_TRUE(s.continuous_agrees() && s.discrete_agrees()) << k << " " << k_F;
    }
  }
}

TEST(ContactStability, TheSlowPoleSampledIsTheContinuousOne) {
  // The slowest continuous pole s0 (a few rad/s) maps to z0 = exp(s0 T) at 1 kHz; the loop's other
  // sampled eigenvalues (the mass on the wall, the force memory) are faster.
  for (double k : {1e2, 1e3, 1e4}) {
    for (const LinearLaw& law : laws()) {
      double s0 = -INFINITY;
      for (const auto& z : roots(contact_char_poly(wall(k), law)))
        if (std::fabs(z.imag()) < 1e-9) s0 = std::fmax(s0, z.real());
      const auto ev = eigenvalues(sampled_contact_matrix(wall(k), law, 1e-3));
      double best = INFINITY;
      for (int i = 0; i < 4; ++i) best = std::fmin(best, std::abs(ev[static_cast<size_t>(i)] - std::exp(s0 * 1e-3)));
      EXPECT_LT(best, 2e-5) << k << " " << to_string(law.branch);
    }
  }
}

TEST(ContactStability, JuryAndTheCharacteristicPolynomial) {
  // (z - 0.5)(z + 0.9)(z - 0.2) = z^3 + 0.2 z^2 - 0.53 z + 0.09: stable; (z - 1.1)(z + 0.3) is not.
  EXPECT_TRUE(jury_stable({1, 0.2, -0.53, 0.09}));
  EXPECT_FALSE(jury_stable({1, -0.8, -0.33}));
  EXPECT_FALSE(jury_stable({1, 0, 1}));  // roots on the circle: not strictly inside
  Eigen::MatrixXd A(3, 3);
  A << 0.5, 1, 0, 0, -0.9, 2, 0, 0, 0.2;  // triangular: eigenvalues on the diagonal
  const std::vector<double> c = char_poly(A);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_NEAR(c[1], 0.2, 1e-12);
  EXPECT_NEAR(c[2], -0.53, 1e-12);
  EXPECT_NEAR(c[3], 0.09, 1e-12);
}
