// The NTRFC controller on a 6-joint arm: the same NtrfcController as the 1P, with the
// serial-chain kinematics policy. Pure firmware (the checks against Orocos KDL are in
// test_kinematics_kdl.cpp).
#include <random>

#include <gtest/gtest.h>

#include "arm_fixture.hpp"

namespace {

using namespace ntrfc;
using namespace ntrfc::test;
TEST(Kinematics6, MrfAttachmentsDifferOnlyInOrientation) {
  Kin tool(merlin_config(MrfAttachment::kTool)), base(merlin_config(MrfAttachment::kBase));
  tool.update(kMerlinNominal);
  base.update(kMerlinNominal);
  EXPECT_LT((tool.T_B_M().p - base.T_B_M().p).norm(), 1e-15);  // same reference point: the tool tip
  EXPECT_LT((base.T_B_M().R - rpy<double>(0, 0, 0.5)).norm(), 1e-15);
  // The same joint rates produce the same physical twist, expressed in each frame.
  const Q qd = (Q() << 0.1, -0.2, 0.3, 0.1, 0.2, -0.1).finished();
  const Twist<double> t_tool = tool.J_M() * qd, t_base = base.J_M() * qd;
  const Mat3<double> R_base_tool = base.T_B_M().R.transpose() * tool.T_B_M().R;
  EXPECT_LT((R_base_tool * t_tool.head<3>() - t_base.head<3>()).norm(), 1e-12);
  EXPECT_LT((R_base_tool * t_tool.tail<3>() - t_base.tail<3>()).norm(), 1e-12);
}

TEST(Kinematics6, InertialCompensationRemovesTheReactionOfAcceleration) {
  Kin::Config c = merlin_config();
  c.payload_mass_kg = 2.0;
  c.payload_com_S = Vec3<double>(0, 0, 0.05);
  c.gravity_B.setZero();  // isolate the inertial part
  c.inertial_compensation = true;
  Kin kin(c);
  kin.update(kMerlinNominal);
  W accel_M = W::Zero();
  accel_M(0) = 0.5;  // 0.5 m/s^2 along x of {M}, no angular acceleration
  // The payload pushes back on the sensor with -m a, expressed in {S}.
  const Vec3<double> f_S = kin.T_M_S().R.transpose() * Vec3<double>(-2.0 * 0.5, 0, 0);
  W reading;
  reading << f_S, c.payload_com_S.cross(f_S);
  EXPECT_LT(kin.compensate_payload(reading, accel_M).norm(), 1e-12);
  c.inertial_compensation = false;
  EXPECT_GT(Kin(c).compensate_payload(reading, accel_M).norm(), 0.9);
}

TEST(Controller6, EachAxisAccommodatesOnItsOwn) {
  // A wrench on one axis of {M}, applied as the sensor would read it, moves that axis only,
  // at K_F of that axis: a cross-wired axis fails.
  Kin kin(merlin_config());
  Controller ctl(kin);
  ASSERT_EQ(ctl.configure(params(kin)), ConfigStatus::kOk);
  for (int axis = 0; axis < 6; ++axis) {
    ASSERT_TRUE(ctl.reset(kMerlinNominal));
    kin.update(kMerlinNominal);
    W F_M = W::Zero();
    F_M(axis) = axis < 3 ? 5.0 : 0.5;
    const W F_S = transform_wrench(kin.T_M_S().inverse(), F_M);
    Controller::Outputs out;
    ctl.step(inputs(kMerlinNominal, F_S), out);
    ASSERT_EQ(out.status, StepStatus::kRunning);
    for (int i = 0; i < 6; ++i) {
      const double expect = i == axis ? ctl.params().law.K_F(i) * F_M(i) : 0.0;
      EXPECT_NEAR(out.xdot_F(i), expect, 1e-12) << "axis " << axis << " component " << i;
      EXPECT_NEAR(out.F_M(i), F_M(i), 1e-12);
    }
    // And the joints move so that the tool twists exactly by -xdot_F (J_M thetadot = xdot_M).
    EXPECT_LT((ctl.kinematics().J_M() * out.thetadot_C - out.xdot_M).norm(), 1e-10);
  }
}

TEST(Controller6, FreeMotionFollowsTheCommandedTwist) {
  // Perfect servos (theta_A = theta_C): 1 s of a constant twist in a base-fixed {M} moves the
  // tool point by v t along {M}'s axes and turns it by omega t.
  Kin kin(merlin_config(MrfAttachment::kBase));
  Controller ctl(kin);
  ASSERT_EQ(ctl.configure(params(kin)), ConfigStatus::kOk);
  ASSERT_TRUE(ctl.reset(kMerlinNominal));
  Twist<double> xdot;
  xdot << 0.02, -0.03, 0.01, 0.0, 0.0, 0.05;
  Kin probe(merlin_config(MrfAttachment::kBase));
  probe.update(kMerlinNominal);
  const Transform<double> start = probe.T_B_M();
  Controller::Outputs out;
  Q q = kMerlinNominal;
  for (int k = 0; k < 1000; ++k) {
    ctl.step(inputs(q, W::Zero(), xdot), out);
    ASSERT_EQ(out.status, StepStatus::kRunning);
    q = out.theta_C;
  }
  probe.update(q);
  const Vec3<double> moved_M = start.R.transpose() * (probe.T_B_M().p - start.p);
  EXPECT_LT((moved_M - xdot.head<3>()).norm(), 2e-4);  // forward Euler at 1 kHz
  // Tool orientation: turned about z of {M} by 0.05 rad (kBase: the frame itself stays put).
  Kin tool0(merlin_config()), tool1(merlin_config());
  tool0.update(kMerlinNominal);
  tool1.update(q);
  const Mat3<double> dR = tool1.T_B_M().R * tool0.T_B_M().R.transpose();  // in base axes
  const Eigen::AngleAxisd aa(dR);
  const Vec3<double> rot_M = start.R.transpose() * (aa.axis() * aa.angle());
  EXPECT_LT((rot_M - xdot.tail<3>()).norm(), 2e-4);
}

TEST(Controller6, SettlesAtRateOverGainOnEveryAxisAgainstASpringEnvironment) {
  // A stiff 6-axis spring at the tool point (kinematic, perfect servos): in steady state the
  // contact wrench is s xdot_C / K_F on each axis, whatever the stiffness.
  Kin kin(merlin_config(MrfAttachment::kBase));
  Controller ctl(kin);
  Controller::Params p = params(kin);
  p.law.rate_scale << 1, 1, 1, 1, 1, 2;
  ASSERT_EQ(ctl.configure(p), ConfigStatus::kOk);
  ASSERT_TRUE(ctl.reset(kMerlinNominal));
  Kin probe(merlin_config(MrfAttachment::kBase)), tool(merlin_config(MrfAttachment::kTool));
  probe.update(kMerlinNominal);
  tool.update(kMerlinNominal);
  const Transform<double> x0 = probe.T_B_M();
  const Mat3<double> R0_tool = tool.T_B_M().R;
  const Vec3<double> k_lin(4000, 8000, 2000);
  const Vec3<double> k_rot(40, 30, 20);
  Twist<double> xdot_C;
  xdot_C << 0.01, -0.02, 0.015, 0.02, -0.01, 0.005;
  Q q = kMerlinNominal;
  Controller::Outputs out;
  for (int k = 0; k < 8000; ++k) {
    probe.update(q);
    tool.update(q);
    // Environment wrench on the tool, in {M} at the tool point: -K (displacement from x0), the
    // rotation being the tool's, expressed in the axes of {M}.
    const Vec3<double> dp = x0.R.transpose() * (probe.T_B_M().p - x0.p);
    const Eigen::AngleAxisd aa(tool.T_B_M().R * R0_tool.transpose());
    const Vec3<double> dth = x0.R.transpose() * (aa.axis() * aa.angle());
    W F_M;
    F_M << -k_lin.cwiseProduct(dp), -k_rot.cwiseProduct(dth);
    const W F_S = transform_wrench(probe.T_M_S().inverse(), F_M);
    ctl.step(inputs(q, F_S, xdot_C), out);
    ASSERT_EQ(out.status, StepStatus::kRunning);
    q = out.theta_C;
  }
  for (int i = 0; i < 6; ++i) {
    const double expect = p.law.rate_scale(i) * xdot_C(i) / p.law.K_F(i);
    EXPECT_NEAR(out.F_M(i), expect, 0.01 * std::fabs(expect)) << "axis " << i;
  }
}

TEST(Controller6, JointLimitsHoldWhileTheOtherJointsMove) {
  // Drive the wrist (J5, limits +-pi/2) into its limit with a twist: J5 stops exactly there,
  // nothing jumps, and the command stays finite.
  Kin kin(merlin_config());
  Controller ctl(kin);
  ASSERT_EQ(ctl.configure(params(kin)), ConfigStatus::kOk);
  Q q = kMerlinNominal;
  q(4) = 1.5;
  ASSERT_TRUE(ctl.reset(q));
  Controller::Outputs out;
  Q prev = q;
  double worst_jump = 0;
  for (int k = 0; k < 3000; ++k) {
    kin.update(q);
    // The twist that turns J5 positive, whatever the pose: J_M times a unit J5 rate.
    const Twist<double> xdot = 0.2 * kin.J_M().col(4);
    ctl.step(inputs(q, W::Zero(), xdot), out);
    ASSERT_TRUE(out.theta_C.allFinite());
    worst_jump = std::max(worst_jump, (out.theta_C - prev).cwiseAbs().maxCoeff());
    prev = out.theta_C;
    q = out.theta_C;
  }
  EXPECT_DOUBLE_EQ(q(4), kin.config().chain.joints[4].upper);
  EXPECT_LT(worst_jump, 0.2 * 0.001 * 1.5);  // never more than the commanded rate times dt
  for (int i = 0; i < 6; ++i) {
    EXPECT_GE(q(i), kin.config().chain.joints[static_cast<size_t>(i)].lower);
    EXPECT_LE(q(i), kin.config().chain.joints[static_cast<size_t>(i)].upper);
  }
}

TEST(Controller6, InertialCompensationHasNoSpikeAtEnable) {
  // Enabled while the operator already commands a rate: the first tick sees no acceleration, so
  // a payload of 2 kg does not read as a 200 N jolt (0.1 m/s over 1 ms).
  Kin::Config c = merlin_config();
  c.payload_mass_kg = 2.0;
  c.inertial_compensation = true;
  c.gravity_B.setZero();
  Kin kin(c);
  Controller ctl(kin);
  ASSERT_EQ(ctl.configure(params(kin)), ConfigStatus::kOk);
  ASSERT_TRUE(ctl.reset(kMerlinNominal));
  Twist<double> xdot = Twist<double>::Zero();
  xdot(0) = 0.1;
  Controller::Outputs out;
  for (int k = 0; k < 3; ++k) {
    ctl.step(inputs(kMerlinNominal, W::Zero(), xdot), out);
    EXPECT_LT(out.F_M.norm(), 1e-9) << "tick " << k;
  }
}

TEST(Controller6, ReportsSingularityTelemetry) {
  Kin kin(merlin_config());
  Controller ctl(kin);
  ASSERT_EQ(ctl.configure(params(kin)), ConfigStatus::kOk);
  Q q = kMerlinNominal;
  q(4) = 0.0;  // wrist singular
  ASSERT_TRUE(ctl.reset(q));
  Controller::Outputs out;
  ctl.step(inputs(q, W::Zero(), Twist<double>::Constant(0.01)), out);
  EXPECT_EQ(out.status, StepStatus::kRunning);
  EXPECT_LT(out.sigma_min, 1e-3);
  EXPECT_GT(out.condition, 1e3);
  EXPECT_TRUE(out.thetadot_C.allFinite());
}

}  // namespace
