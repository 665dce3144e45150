// The controller's command limiters and its refusals: the Cartesian speed of the summed command
// (xdot_M_max: the vector scaled, direction kept), its rate of change per axis (xddot_M_max: a
// step becomes a ramp), the joint acceleration (thetaddot_max: the change of the rate vector
// scaled), and configure() refusing FMA and limit parameters it cannot run with (keeping the
// previous ones). A three-axis identity device, so that each figure is the joint's own.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "ntrfc/controller.hpp"
#include "ntrfc/identity_kinematics.hpp"

namespace {

using namespace ntrfc;
using C3 = NtrfcController<double, IdentityKinematics<double, 3>>;
using V3 = Cartesian<double, 3>;

C3::Params base() {
  C3::Params p;
  p.dt_s = 0.001;
  p.law.K_F.setConstant(-0.02);
  p.servo.kP.setConstant(500);
  p.servo.kD.setConstant(75);
  return p;
}

C3::Inputs free_motion(const V3& xdot_C) {
  C3::Inputs in;
  in.xdot_C = xdot_C;
  in.master_ok = in.ft_ok = in.joints_ok = true;
  return in;
}

TEST(Limits, CartesianSpeedScalesTheSummedCommandKeepingItsDirection) {
  C3 c;
  C3::Params p = base();
  p.xdot_M_max = V3(0.1, 0.1, 0.1);
  ASSERT_EQ(c.configure(p), ConfigStatus::kOk);
  ASSERT_TRUE(c.reset(V3::Zero()));
  C3::Outputs out;
  c.step(free_motion(V3(0.3, 0.4, 0.0)), out);  // y is 4x over its limit: the vector is scaled by 1/4
  EXPECT_NEAR(out.xdot_M(0), 0.075, 1e-12);
  EXPECT_NEAR(out.xdot_M(1), 0.1, 1e-12);
  EXPECT_EQ(out.xdot_M(2), 0.0);
  EXPECT_NEAR(out.thetadot_C(0) / out.thetadot_C(1), 0.75, 1e-12) << "the direction changed";
  c.step(free_motion(V3(0.05, -0.02, 0.01)), out);  // within the limits: untouched
  EXPECT_NEAR(out.xdot_M(0), 0.05, 1e-12);
  EXPECT_NEAR(out.xdot_M(1), -0.02, 1e-12);
}

TEST(Limits, RateOfChangeMakesAStepARampOnEachAxis) {
  C3 c;
  C3::Params p = base();
  p.xddot_M_max = V3(1.0, 2.0, 1.0);  // m/s^2: 1 and 2 mm/s per tick
  ASSERT_EQ(c.configure(p), ConfigStatus::kOk);
  ASSERT_TRUE(c.reset(V3::Zero()));
  C3::Outputs out;
  double prev0 = 0, prev1 = 0;
  for (int k = 1; k <= 200; ++k) {
    c.step(free_motion(V3(0.1, -0.1, 0.0)), out);
    EXPECT_LE(std::fabs(out.xdot_M(0) - prev0), 0.001 + 1e-12) << k;
    EXPECT_LE(std::fabs(out.xdot_M(1) - prev1), 0.002 + 1e-12) << k;
    prev0 = out.xdot_M(0);
    prev1 = out.xdot_M(1);
    if (k == 10) {
      EXPECT_NEAR(out.xdot_M(0), 0.010, 1e-12);
      EXPECT_NEAR(out.xdot_M(1), -0.020, 1e-12);
    }
  }
  EXPECT_NEAR(out.xdot_M(0), 0.1, 1e-12);  // the ramps arrive: 100 and 50 ticks
  EXPECT_NEAR(out.xdot_M(1), -0.1, 1e-12);
  // A hold (an invalid input) restarts the ramp from rest: no jump when the step resumes.
  C3::Inputs bad = free_motion(V3(0.1, -0.1, 0.0));
  bad.ft_ok = false;
  c.step(bad, out);
  EXPECT_EQ(out.status, StepStatus::kHoldInvalidInput);
  c.step(free_motion(V3(0.1, -0.1, 0.0)), out);
  EXPECT_NEAR(out.xdot_M(0), 0.001, 1e-12);
}

TEST(Limits, JointAccelerationScalesTheChangeOfTheRateVector) {
  C3 c;
  C3::Params p = base();
  p.thetaddot_max = V3(2.0, 2.0, 2.0);  // 2 mm/s per tick on each joint
  ASSERT_EQ(c.configure(p), ConfigStatus::kOk);
  ASSERT_TRUE(c.reset(V3::Zero()));
  C3::Outputs out;
  c.step(free_motion(V3(0.1, 0.05, 0.0)), out);  // the change (0.1, 0.05) scaled to (0.002, 0.001)
  EXPECT_NEAR(out.thetadot_C(0), 0.002, 1e-12);
  EXPECT_NEAR(out.thetadot_C(1), 0.001, 1e-12);
  for (int k = 0; k < 100; ++k) {
    const V3 before = out.thetadot_C;
    c.step(free_motion(V3(0.1, 0.05, 0.0)), out);
    EXPECT_LE((out.thetadot_C - before).cwiseAbs().maxCoeff(), 0.002 + 1e-12) << k;
  }
  EXPECT_NEAR(out.thetadot_C(0), 0.1, 1e-12);
  EXPECT_NEAR(out.thetadot_C(1), 0.05, 1e-12);
}

TEST(Limits, ConfigureRefusesWhatItCannotRunAndKeepsThePreviousParameters) {
  C3 c;
  ASSERT_EQ(c.configure(base()), ConfigStatus::kOk);
  struct Case {
    const char* what;
    void (*spoil)(C3::Params&);
    ConfigStatus expect;
  };
  const Case cases[] = {
      {"negative deadband", [](C3::Params& p) { p.fma.deadband_S(1) = -0.1; }, ConfigStatus::kBadFma},
      {"NaN deadband", [](C3::Params& p) { p.fma.deadband_S(0) = std::numeric_limits<double>::quiet_NaN(); }, ConfigStatus::kBadFma},
      {"negative low-pass corner", [](C3::Params& p) { p.fma.lpf_cutoff_hz = -5; }, ConfigStatus::kBadFma},
      {"positive K_F", [](C3::Params& p) { p.law.K_F(2) = 0.01; }, ConfigStatus::kBadLaw},
      {"zero speed limit", [](C3::Params& p) { p.xdot_M_max(0) = 0; }, ConfigStatus::kBadLaw},
      {"negative rate-of-change limit", [](C3::Params& p) { p.xddot_M_max(1) = -1; }, ConfigStatus::kBadLaw},
      {"zero joint acceleration", [](C3::Params& p) { p.thetaddot_max(2) = 0; }, ConfigStatus::kBadJointLimits},
      {"crossed joint limits", [](C3::Params& p) { p.theta_min(0) = 1; p.theta_max(0) = -1; }, ConfigStatus::kBadJointLimits},
      {"zero period", [](C3::Params& p) { p.dt_s = 0; }, ConfigStatus::kBadPeriod},
      {"negative gain", [](C3::Params& p) { p.servo.kD(0) = -1; }, ConfigStatus::kBadServoGains},
  };
  for (const Case& k : cases) {
    C3::Params p = base();
    k.spoil(p);
    EXPECT_EQ(c.configure(p), k.expect) << k.what;
    EXPECT_EQ(c.params().fma.lpf_cutoff_hz, 0.0) << k.what << ": the refused parameters were taken";
    EXPECT_EQ(c.params().law.K_F(2), -0.02) << k.what;
  }
  // The FMA's own conditioner refuses a zero period, and keeps running on its last parameters.
  WrenchConditioner<double, 3> w;
  FmaParams<double, 3> fp;
  EXPECT_FALSE(w.configure(fp, 0.0));
  EXPECT_TRUE(w.configure(fp, 0.001));
}

}  // namespace
