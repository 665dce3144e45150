#include "ntrfc/controller.hpp"

#include <limits>

#include <gtest/gtest.h>

#include "ntrfc/identity_kinematics.hpp"

namespace {

template <class T>
class Controller : public ::testing::Test {
 protected:
  using C1 = ntrfc::NtrfcController<T, ntrfc::IdentityKinematics<T, 1>>;

  static typename C1::Params params_1p() {
    typename C1::Params p;
    p.dt_s = T(0.001);
    p.law.K_F(0) = T(-0.0225);
    p.servo.kP(0) = T(500);
    p.servo.kD(0) = T(75);
    return p;
  }
  /// A controller configured with `p` and armed at theta_A = theta0.
  static C1 armed(T theta0 = T(0), const typename C1::Params& p = params_1p()) {
    C1 c;
    EXPECT_EQ(c.configure(p), ntrfc::ConfigStatus::kOk);
    EXPECT_TRUE(c.reset(ntrfc::Joints<T, 1>::Constant(theta0)));
    return c;
  }
  static typename C1::Inputs inputs(T xdot_C, T F_S, T theta_A, T thetadot_A = T(0)) {
    typename C1::Inputs in;
    in.xdot_C(0) = xdot_C;
    in.F_S(0) = F_S;
    in.theta_A(0) = theta_A;
    in.thetadot_A(0) = thetadot_A;
    in.master_ok = in.ft_ok = in.joints_ok = true;
    return in;
  }
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Controller, Scalars);

TYPED_TEST(Controller, RefusesToStepUnconfigured) {
  typename TestFixture::C1 c;
  typename TestFixture::C1::Outputs out;
  c.step(TestFixture::inputs(1, 0, 0), out);
  EXPECT_EQ(out.status, ntrfc::StepStatus::kNotConfigured);
  EXPECT_TRUE(out.effort.isZero());
  EXPECT_FALSE(c.reset(ntrfc::Joints<TypeParam, 1>::Zero()));
}

TYPED_TEST(Controller, ConfigureNamesWhatIsWrong) {
  using S = TypeParam;
  typename TestFixture::C1 c;
  auto p = TestFixture::params_1p();
  p.dt_s = S(0);
  EXPECT_EQ(c.configure(p), ntrfc::ConfigStatus::kBadPeriod);
  p = TestFixture::params_1p();
  p.law.K_F(0) = S(0.01);
  EXPECT_EQ(c.configure(p), ntrfc::ConfigStatus::kBadLaw);
  p = TestFixture::params_1p();
  p.servo.kP(0) = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(c.configure(p), ntrfc::ConfigStatus::kBadServoGains);
  p = TestFixture::params_1p();
  p.theta_min(0) = S(1);
  p.theta_max(0) = S(-1);
  EXPECT_EQ(c.configure(p), ntrfc::ConfigStatus::kBadJointLimits);
  EXPECT_EQ(c.configure(TestFixture::params_1p()), ntrfc::ConfigStatus::kOk);
}

TYPED_TEST(Controller, StartsWithoutAJump) {
  using S = TypeParam;
  auto c = TestFixture::armed(S(0.037));
  typename TestFixture::C1::Outputs out;
  c.step(TestFixture::inputs(0, 0, S(0.037)), out);
  EXPECT_EQ(out.status, ntrfc::StepStatus::kRunning);
  EXPECT_EQ(out.theta_C(0), S(0.037));
  EXPECT_EQ(out.effort(0), S(0));
}

TYPED_TEST(Controller, FreeMotionIntegratesTheRate) {
  using S = TypeParam;
  auto c = TestFixture::armed();
  typename TestFixture::C1::Outputs out;
  for (int k = 0; k < 1000; ++k) c.step(TestFixture::inputs(S(0.1), 0, 0), out);
  EXPECT_NEAR(out.theta_C(0), S(0.1), S(1e-5));  // 1 s at 0.1 m/s
  EXPECT_NEAR(out.thetadot_C(0), S(0.1), S(1e-4));
  EXPECT_NEAR(out.xdot_M(0), S(0.1), S(1e-7));
  // The servo pushes towards theta_C: kP (0.1 - 0) + kD (0.1 - 0).
  EXPECT_NEAR(out.effort(0), S(500 * 0.1 + 75 * 0.1), S(1e-2));
}

TYPED_TEST(Controller, ContactForceOpposesTheCommand) {
  // At F_S = xdot_C / K_F the commanded position stops moving: the NTRFC equilibrium.
  using S = TypeParam;
  auto c = TestFixture::armed();
  typename TestFixture::C1::Outputs out;
  const S f_ss = S(0.1) / S(-0.0225);
  c.step(TestFixture::inputs(S(0.1), f_ss, 0), out);
  EXPECT_NEAR(out.thetadot_C(0), S(0), S(1e-5));
  c.step(TestFixture::inputs(S(0.1), S(2) * f_ss, 0), out);
  EXPECT_LT(out.thetadot_C(0), S(-0.09));  // pushed harder than commanded: back off
}

TYPED_TEST(Controller, NonFiniteInputHoldsPosition) {
  using S = TypeParam;
  auto c = TestFixture::armed();
  typename TestFixture::C1::Outputs out;
  for (int k = 0; k < 100; ++k) c.step(TestFixture::inputs(S(0.1), 0, 0), out);
  const S held = out.theta_C(0);
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  for (auto in : {TestFixture::inputs(nan, 0, 0), TestFixture::inputs(S(0.1), inf, 0)}) {
    c.step(in, out);
    EXPECT_EQ(out.status, ntrfc::StepStatus::kHoldInvalidInput);
    EXPECT_EQ(out.theta_C(0), held);
    EXPECT_EQ(out.thetadot_C(0), S(0));
    EXPECT_TRUE(ntrfc::all_finite(out.effort));
    EXPECT_NEAR(out.effort(0), S(500) * held, S(1e-3));  // holding theta_C against theta_A = 0
  }
  // Joint readings that are NaN: no effort computed from them.
  c.step(TestFixture::inputs(S(0.1), 0, nan), out);
  EXPECT_EQ(out.status, ntrfc::StepStatus::kHoldInvalidInput);
  EXPECT_EQ(out.effort(0), S(0));
  EXPECT_EQ(out.theta_C(0), held);
}

TYPED_TEST(Controller, DeviceNotOkHolds) {
  using S = TypeParam;
  auto c = TestFixture::armed();
  typename TestFixture::C1::Outputs out;
  auto in = TestFixture::inputs(S(0.1), 0, 0);
  in.master_ok = false;
  c.step(in, out);
  EXPECT_EQ(out.status, ntrfc::StepStatus::kHoldInvalidInput);
  EXPECT_EQ(out.theta_C(0), S(0));
  in.master_ok = true;
  in.ft_ok = false;
  c.step(in, out);
  EXPECT_EQ(out.status, ntrfc::StepStatus::kHoldInvalidInput);
  EXPECT_EQ(out.theta_C(0), S(0));
}

TYPED_TEST(Controller, JointLimitsStopMotionWithoutAJump) {
  using S = TypeParam;
  auto p = TestFixture::params_1p();
  p.theta_min(0) = S(-0.05);
  p.theta_max(0) = S(0.05);
  auto c = TestFixture::armed(S(0), p);
  typename TestFixture::C1::Outputs out;
  for (int k = 0; k < 1000; ++k) c.step(TestFixture::inputs(S(0.1), 0, 0), out);
  EXPECT_EQ(out.theta_C(0), S(0.05));
  EXPECT_EQ(out.thetadot_C(0), S(0));  // the rate sent on is the one integrated

  // Armed outside the range (e.g. after a manual move): no snap to the limit, only motion back.
  ASSERT_TRUE(c.reset(ntrfc::Joints<S, 1>::Constant(S(0.08))));
  c.step(TestFixture::inputs(S(0.1), 0, S(0.08)), out);
  EXPECT_EQ(out.theta_C(0), S(0.08));
  c.step(TestFixture::inputs(S(-0.1), 0, S(0.08)), out);
  EXPECT_NEAR(out.theta_C(0), S(0.0799), S(1e-6));
}

TYPED_TEST(Controller, SixAxesSameLaw) {
  using S = TypeParam;
  using C6 = ntrfc::NtrfcController<S, ntrfc::IdentityKinematics<S, 6>>;
  C6 c;
  typename C6::Params p;
  p.dt_s = S(0.01);
  p.law.K_F.setConstant(S(-0.5));
  ASSERT_EQ(c.configure(p), ntrfc::ConfigStatus::kOk);
  ASSERT_TRUE(c.reset(ntrfc::Joints<S, 6>::Zero()));
  typename C6::Inputs in;
  in.master_ok = in.ft_ok = in.joints_ok = true;
  in.xdot_C << S(1), S(-1), S(0), S(0), S(0), S(0.5);
  in.F_S << S(0), S(0), S(2), S(0), S(0), S(0);
  typename C6::Outputs out;
  c.step(in, out);
  EXPECT_NEAR(out.thetadot_C(0), S(1), S(1e-4));
  EXPECT_NEAR(out.thetadot_C(1), S(-1), S(1e-4));
  EXPECT_NEAR(out.thetadot_C(2), S(1), S(1e-4));  // -K_F * 2 = +1: accommodates the push
  EXPECT_NEAR(out.thetadot_C(5), S(0.5), S(1e-4));
}

}  // namespace
