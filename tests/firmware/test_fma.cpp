#include "ntrfc/fma.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace {

template <class T>
class Fma : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Fma, Scalars);

template <class S>
ntrfc::WrenchConditioner<S, 6> conditioner(const ntrfc::FmaParams<S, 6>& p = {}) {
  ntrfc::WrenchConditioner<S, 6> c;
  EXPECT_TRUE(c.configure(p, S(0.001)));
  return c;
}

TYPED_TEST(Fma, EachAxisOnItsOwn) {
  // A wrench on one axis comes out on that axis only, with that axis' own deadband: a
  // cross-wired axis (torque-z reading torque-x) fails here.
  using S = TypeParam;
  ntrfc::FmaParams<S, 6> p;
  p.deadband_S << S(1), S(2), S(3), S(0.1), S(0.2), S(0.3);
  for (int axis = 0; axis < 6; ++axis) {
    auto c = conditioner<S>(p);
    ntrfc::Cartesian<S, 6> F = ntrfc::Cartesian<S, 6>::Zero();
    F(axis) = S(10);
    const auto out = c.step(F);
    for (int i = 0; i < 6; ++i) {
      if (i == axis) EXPECT_NEAR(out(i), S(10) - p.deadband_S(i), S(1e-5)) << axis;
      else EXPECT_EQ(out(i), S(0)) << "axis " << axis << " leaked into " << i;
    }
  }
}

TYPED_TEST(Fma, TareRemovesTheBiasAtThePose) {
  using S = TypeParam;
  auto c = conditioner<S>();
  ntrfc::Cartesian<S, 6> offset;
  offset << S(1.5), S(-2), S(0.5), S(0.01), S(-0.02), S(0.03);
  c.request_tare(10);
  for (int k = 0; k < 10; ++k) {
    EXPECT_TRUE(c.taring());
    c.step(offset + ntrfc::Cartesian<S, 6>::Constant(k % 2 ? S(0.1) : S(-0.1)));  // noise averages out
  }
  EXPECT_FALSE(c.taring());
  EXPECT_LT((c.bias() - offset).norm(), S(1e-5));
  ntrfc::Cartesian<S, 6> contact = ntrfc::Cartesian<S, 6>::Zero();
  contact(2) = S(-7);
  EXPECT_LT((c.step(offset + contact) - contact).norm(), S(1e-4));
}

TYPED_TEST(Fma, LowPassHasItsTimeConstant) {
  // First order at 10 Hz: after one time constant tau = 1/(2 pi 10) the step has reached 1 - 1/e.
  using S = TypeParam;
  ntrfc::FmaParams<S, 6> p;
  p.lpf_cutoff_hz = S(10);
  auto c = conditioner<S>(p);
  c.step(ntrfc::Cartesian<S, 6>::Zero());  // primes the filter at 0
  ntrfc::Cartesian<S, 6> step = ntrfc::Cartesian<S, 6>::Zero();
  step(4) = S(1);
  const int n = static_cast<int>(std::lround(1.0 / (2 * M_PI * 10) / 0.001));
  ntrfc::Cartesian<S, 6> out;
  for (int k = 0; k < n; ++k) out = c.step(step);
  EXPECT_NEAR(out(4), S(1 - std::exp(-1.0)), S(0.02));
  EXPECT_EQ(out(0), S(0));
}

TYPED_TEST(Fma, OffByDefault) {
  using S = TypeParam;
  auto c = conditioner<S>();
  ntrfc::Cartesian<S, 6> F;
  F << S(1), S(2), S(3), S(4), S(5), S(6);
  EXPECT_EQ(c.step(F), F);
}

TYPED_TEST(Fma, RefusesBadParameters) {
  using S = TypeParam;
  ntrfc::WrenchConditioner<S, 6> c;
  ntrfc::FmaParams<S, 6> p;
  p.deadband_S(3) = S(-1);
  EXPECT_FALSE(c.configure(p, S(0.001)));
  p = {};
  p.lpf_cutoff_hz = std::numeric_limits<S>::quiet_NaN();
  EXPECT_FALSE(c.configure(p, S(0.001)));
  EXPECT_FALSE(c.configure(ntrfc::FmaParams<S, 6>{}, S(0)));
}

}  // namespace
