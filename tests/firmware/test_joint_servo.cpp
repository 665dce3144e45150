#include "ntrfc/joint_servo.hpp"

#include <gtest/gtest.h>

namespace {

template <class T>
class JointServo : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(JointServo, Scalars);

TYPED_TEST(JointServo, ProportionalAndDerivativeOnTheError) {
  using S = TypeParam;
  ntrfc::JointPdGains<S, 2> g;
  g.kP << S(500), S(10);
  g.kD << S(75), S(1);
  ntrfc::Joints<S, 2> thC(S(0.1), S(1)), tdC(S(0.2), S(0)), thA(S(0.09), S(1.5)), tdA(S(0.1), S(-1));
  const auto e = ntrfc::joint_pd_effort<S, 2>(g, thC, tdC, thA, tdA);
  EXPECT_NEAR(e(0), S(500 * 0.01 + 75 * 0.1), S(1e-3));
  EXPECT_NEAR(e(1), S(10 * -0.5 + 1 * 1), S(1e-4));
}

TYPED_TEST(JointServo, NoEffortWhenTracking) {
  using S = TypeParam;
  ntrfc::JointPdGains<S, 1> g;
  g.kP(0) = S(500);
  g.kD(0) = S(75);
  ntrfc::Joints<S, 1> th(S(0.3)), td(S(0.1));
  EXPECT_EQ((ntrfc::joint_pd_effort<S, 1>(g, th, td, th, td)(0)), S(0));
}

TYPED_TEST(JointServo, GainsMustBeNonNegative) {
  using S = TypeParam;
  ntrfc::JointPdGains<S, 1> g;
  g.kP(0) = S(1);
  EXPECT_TRUE(g.valid());
  g.kD(0) = S(-1);
  EXPECT_FALSE(g.valid());
}

}  // namespace
