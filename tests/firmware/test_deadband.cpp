#include "ntrfc/deadband.hpp"

#include <gtest/gtest.h>

namespace {

template <class T>
class Deadband : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Deadband, Scalars);

TYPED_TEST(Deadband, ZeroInsideTheBand) {
  using S = TypeParam;
  EXPECT_EQ(ntrfc::shrink_deadband<S>(S(0.5), S(1)), S(0));
  EXPECT_EQ(ntrfc::shrink_deadband<S>(S(-1), S(1)), S(0));
  EXPECT_EQ(ntrfc::shrink_deadband<S>(S(1), S(1)), S(0));
}

TYPED_TEST(Deadband, ShrinksOutsideTheBandWithUnitSlope) {
  using S = TypeParam;
  EXPECT_NEAR(ntrfc::shrink_deadband<S>(S(3), S(1)), S(2), S(1e-6));
  EXPECT_NEAR(ntrfc::shrink_deadband<S>(S(-3), S(1)), S(-2), S(1e-6));
}

TYPED_TEST(Deadband, ContinuousAtTheThreshold) {
  // A hard deadband jumps from 0 to +-width at the threshold; the shrinking one does not.
  using S = TypeParam;
  const S width = S(2.5);
  const S eps = S(1e-4);
  for (S sign : {S(1), S(-1)}) {
    const S below = ntrfc::shrink_deadband<S>(sign * (width - eps), width);
    const S above = ntrfc::shrink_deadband<S>(sign * (width + eps), width);
    EXPECT_LE(std::abs(above - below), S(2) * eps);
  }
}

TYPED_TEST(Deadband, ZeroWidthPassesThrough) {
  using S = TypeParam;
  for (S w : {S(-7.25), S(0), S(1e-3), S(42)}) EXPECT_EQ(ntrfc::shrink_deadband<S>(w, S(0)), w);
}

TYPED_TEST(Deadband, PerAxisWidths) {
  using S = TypeParam;
  ntrfc::Vec<S, 3> w(S(5), S(-5), S(0.5)), width(S(1), S(2), S(1));
  const auto out = ntrfc::shrink_deadband<S, 3>(w, width);
  EXPECT_NEAR(out(0), S(4), S(1e-6));
  EXPECT_NEAR(out(1), S(-3), S(1e-6));
  EXPECT_EQ(out(2), S(0));
}

}  // namespace
