// The linear contact loops of both FMA laws (host-sim/include/ntrfc/sim/contact_stability.hpp):
// the closed-form cubics against an independently derived state matrix, the sampled loop against
// the continuous one where the period is short against the poles, the Jury test and the
// Faddeev-LeVerrier polynomial against known roots, and the paper law's verdict against Eq. 9.
#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "ntrfc/sim/contact_stability.hpp"

using namespace ntrfc::sim;

namespace {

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
      const Eigen::EigenSolver<Eigen::Matrix3d> es(contact_state_matrix(wall(k), law), false);
      for (const auto& z : r) {
        double best = INFINITY;
        for (int i = 0; i < 3; ++i) best = std::fmin(best, std::abs(es.eigenvalues()(i) - z));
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
      const Eigen::EigenSolver<Eigen::Matrix4d> es(sampled_contact_matrix(wall(k), law, 1e-3), false);
      double best = INFINITY;
      for (int i = 0; i < 4; ++i) best = std::fmin(best, std::abs(es.eigenvalues()(i) - std::exp(s0 * 1e-3)));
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
