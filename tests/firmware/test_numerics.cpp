#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "ntrfc/lu.hpp"
#include "ntrfc/sincos.hpp"

namespace {

TEST(Sincos, DoubleMatchesLibmToTheLastBits) {
  double worst = 0;
  for (int i = -400000; i <= 400000; ++i) {
    const double x = i * 2.5e-4;  // -100 .. 100 rad
    double s, c;
    ntrfc::sincos(x, s, c);
    worst = std::max(worst, std::max(std::fabs(s - std::sin(x)), std::fabs(c - std::cos(x))));
  }
  EXPECT_LT(worst, 4e-16);
}

TEST(Sincos, FloatMatchesLibm) {
  double worst = 0;
  for (int i = -400000; i <= 400000; ++i) {
    const float x = static_cast<float>(i) * 2.5e-4f;
    float s, c;
    ntrfc::sincos(x, s, c);
    worst = std::max(worst, std::max(std::fabs(s - std::sin(double(x))), std::fabs(c - std::cos(double(x)))));
  }
  EXPECT_LT(worst, 2e-7);
}

TEST(Sincos, QuadrantsAndSymmetry) {
  for (double x : {0.0, M_PI / 2, M_PI, -M_PI / 2, 3 * M_PI / 2, 1e-300}) {
    double s, c;
    ntrfc::sincos(x, s, c);
    EXPECT_NEAR(s, std::sin(x), 1e-16);
    EXPECT_NEAR(c, std::cos(x), 1e-16);
  }
}

TEST(FixedLu, SolvesAndSolvesTransposedAsEigen) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int n = 0; n < 200; ++n) {
    Eigen::Matrix<double, 6, 6> A;
    Eigen::Matrix<double, 6, 1> b;
    for (int i = 0; i < 36; ++i) A(i) = u(rng);
    for (int i = 0; i < 6; ++i) b(i) = u(rng);
    ntrfc::FixedLu<double, 6> lu;
    ASSERT_TRUE(lu.factor(A));
    const Eigen::Matrix<double, 6, 1> ref = Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>>(A).solve(b);
    EXPECT_LT((lu.solve(b) - ref).norm(), 1e-9 * (1 + ref.norm()));
    EXPECT_LT((A * lu.solve(b) - b).norm(), 1e-12 * (1 + A.norm() * lu.solve(b).norm()));
    EXPECT_LT((A.transpose() * lu.solve_transpose(b) - b).norm(), 1e-12 * (1 + A.norm() * lu.solve_transpose(b).norm()));
  }
}

TEST(FixedLu, PivotsRatherThanDividingByZero) {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Identity();
  A.row(0).swap(A.row(5));  // a zero on the diagonal: needs a row exchange
  ntrfc::FixedLu<double, 6> lu;
  ASSERT_TRUE(lu.factor(A));
  Eigen::Matrix<double, 6, 1> b;
  b << 1, 2, 3, 4, 5, 6;
  EXPECT_LT((A * lu.solve(b) - b).norm(), 1e-15);
  A.col(2).setZero();  // singular
  EXPECT_FALSE(lu.factor(A));
  EXPECT_FALSE(lu.ok());
}

}  // namespace

// The fixed Cholesky (lu.hpp) of the redundant arms' J J^T against Eigen's LLT on random
// symmetric positive definite matrices, and its refusal of one that is not.
TEST(Numerics, FixedCholeskyMatchesEigensLlt) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst = 0;
  for (int n = 0; n < 200; ++n) {
    Eigen::Matrix<double, 6, 7> J;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 7; ++j) J(i, j) = u(rng);
    const Eigen::Matrix<double, 6, 6> A = J * J.transpose() + 1e-6 * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::Matrix<double, 6, 1> b;
    for (int i = 0; i < 6; ++i) b(i) = u(rng);
    ntrfc::FixedCholesky<double, 6> c;
    ASSERT_TRUE(c.factor(A));
    const Eigen::Matrix<double, 6, 1> x = c.solve(b), ref = Eigen::LLT<Eigen::MatrixXd>(Eigen::MatrixXd(A)).solve(Eigen::VectorXd(b));
    worst = std::max(worst, (x - ref).norm() / ref.norm());
    EXPECT_LT((A * x - b).norm(), 1e-9 * b.norm() * A.norm() * 1e3);
  }
  EXPECT_LT(worst, 1e-9);
  Eigen::Matrix<double, 6, 6> indefinite = Eigen::Matrix<double, 6, 6>::Identity();
  indefinite(3, 3) = -1;
  ntrfc::FixedCholesky<double, 6> c;
  EXPECT_FALSE(c.factor(indefinite));
}
