#include "ntrfc/ntrfc_law.hpp"

#include <limits>

#include <gtest/gtest.h>

namespace {

template <class T>
class NtrfcLaw : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(NtrfcLaw, Scalars);

TYPED_TEST(NtrfcLaw, FreeMotionPassesTheOperatorRate) {
  using S = TypeParam;
  ntrfc::NtrfcLawParams<S, 6> p;
  p.K_F.setConstant(S(-0.01));
  ntrfc::Cartesian<S, 6> xdot_C;
  xdot_C << S(0.1), S(-0.2), S(0.3), S(0.01), S(0.02), S(-0.03);
  const auto r = ntrfc::ntrfc_law<S, 6>(p, xdot_C, ntrfc::Cartesian<S, 6>::Zero());
  EXPECT_TRUE(r.xdot_F.isZero());
  EXPECT_TRUE(r.xdot_M.isApprox(xdot_C));
}

TYPED_TEST(NtrfcLaw, SummingJunctionPerAxis) {
  // xdot_M = xdot_C - K_F F_M, each axis with its own gain (a copy-paste between axes fails).
  using S = TypeParam;
  ntrfc::NtrfcLawParams<S, 6> p;
  p.K_F << S(-1), S(-2), S(-3), S(-4), S(-5), S(-6);
  ntrfc::Cartesian<S, 6> F_M, xdot_C;
  F_M << S(1), S(10), S(100), S(-1), S(-10), S(-100);
  xdot_C.setConstant(S(1));
  const auto r = ntrfc::ntrfc_law<S, 6>(p, xdot_C, F_M);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(r.xdot_F(i), p.K_F(i) * F_M(i), S(1e-4));
    EXPECT_NEAR(r.xdot_M(i), S(1) - p.K_F(i) * F_M(i), S(1e-4));
  }
}

TYPED_TEST(NtrfcLaw, EquilibriumIsRateOverGain) {
  // At F_M = xdot_C / K_F the resolved-rate input vanishes (paper Eq. 7): the steady state.
  using S = TypeParam;
  ntrfc::NtrfcLawParams<S, 1> p;
  p.K_F(0) = S(-0.0225);
  ntrfc::Cartesian<S, 1> xdot_C, F_M;
  xdot_C(0) = S(0.1);
  F_M(0) = xdot_C(0) / p.K_F(0);
  EXPECT_NEAR(F_M(0), S(-4.4444444), S(1e-5));
  EXPECT_NEAR((ntrfc::ntrfc_law<S, 1>(p, xdot_C, F_M).xdot_M(0)), S(0), S(1e-6));
}

TYPED_TEST(NtrfcLaw, OperatorRateScalingSetsTheForceAmplification) {
  // F_Mss = s xdot_C / K_F: doubling s doubles the steady force, K_F unchanged.
  using S = TypeParam;
  ntrfc::NtrfcLawParams<S, 1> p;
  p.K_F(0) = S(-0.02);
  p.rate_scale(0) = S(2);
  ntrfc::Cartesian<S, 1> xdot_C, F_M;
  xdot_C(0) = S(0.1);
  F_M(0) = S(2) * xdot_C(0) / p.K_F(0);
  EXPECT_NEAR((ntrfc::ntrfc_law<S, 1>(p, xdot_C, F_M).xdot_M(0)), S(0), S(1e-6));
  F_M(0) = S(0);
  EXPECT_NEAR((ntrfc::ntrfc_law<S, 1>(p, xdot_C, F_M).xdot_M(0)), S(0.2), S(1e-6));
}

TYPED_TEST(NtrfcLaw, ParameterValidation) {
  using S = TypeParam;
  ntrfc::NtrfcLawParams<S, 2> p;
  EXPECT_TRUE(p.valid());  // K_F = 0: FMA off, allowed
  p.K_F << S(-0.1), S(0.1);
  EXPECT_FALSE(p.valid());
  p.K_F << S(-0.1), S(-0.1);
  p.rate_scale << S(1), S(-1);
  EXPECT_FALSE(p.valid());
  p.rate_scale << S(1), std::numeric_limits<S>::quiet_NaN();
  EXPECT_FALSE(p.valid());
}

}  // namespace
