// The 7-joint resolved rate's null space (issue 14): joint-limit avoidance projected into the null
// space of J_M (resolved_rate.hpp, joint_limit_rate) on the Franka Panda (robots.hpp panda()):
// the projection leaves the twist alone, the push is bounded and continuous, nothing moves at rest
// away from the limits, and a 60 s free-motion run whose path drives joint 1 into its limit keeps
// every joint outside the margin while the twist is still tracked (the same run without the
// null-space term hits the stop and loses the twist).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "ntrfc/controller.hpp"
#include "ntrfc/robots.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"

namespace {

using namespace ntrfc;
using Kin = SerialChainKinematics<double, 7>;
using Ctl = NtrfcController<double, Kin>;
using Q7 = Joints<double, 7>;

Kin::Config panda_config(double gain) {
  Kin::Config c;
  c.chain = panda<double>();
  c.T_F_T = from_xyz_rpy<double>(Vec3<double>(0, 0, 0.1), Vec3<double>(0, 0, 0));
  c.mrf = MrfAttachment::kBase;  // {M} fixed in the base: the commanded twist is the base's
  c.null_space.gain = gain;
  c.null_space.zone_rad = 0.5;
  c.null_space.margin_rad = 0.1;
  return c;
}

const Q7 kReady = (Q7() << 2.2, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398).finished();  // joint 1 0.7 rad from its stop

// The projection: J (thetadot with z - thetadot without) = 0 wherever lambda = 0, at random poses
// and random z; and with z = 0 the result is the plain minimum-norm one, bit for bit.
TEST(NullSpace, TheProjectionLeavesTheTwistAlone) {
  const ChainModel<double, 7> m = panda<double>();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst = 0;
  int regular = 0, moved = 0;
  for (int n = 0; n < 500; ++n) {
    Q7 q, z;
    for (int i = 0; i < 7; ++i) {
      const JointModel<double>& j = m.joints[static_cast<std::size_t>(i)];
      q(i) = j.lower + 0.5 * (u(rng) + 1) * (j.upper - j.lower);
      z(i) = u(rng);
    }
    Jacobian<double, 7> J;
    jacobian_base<double, 7>(m, q, Transform<double>{}, J);
    Twist<double> xdot;
    for (int i = 0; i < 6; ++i) xdot(i) = 0.1 * u(rng);
    ResolvedRate<double, 7> a, b, c;
    Q7 with, without, zero_z;
    const Q7 big = Q7::Constant(1e9), none = Q7::Zero();
    ASSERT_TRUE(a.solve(J, xdot, big, with, &z));
    ASSERT_TRUE(b.solve(J, xdot, big, without));
    ASSERT_TRUE(c.solve(J, xdot, big, zero_z, &none));
    EXPECT_EQ(zero_z, without);
    if (a.telemetry().lambda > 0) continue;  // damped: the projection is damped with the task
    ++regular;
    worst = std::max(worst, (J * (with - without)).norm() / std::max(1.0, z.norm()));
    if ((with - without).norm() > 1e-3) ++moved;  // the null space did move the joints
  }
  EXPECT_GT(regular, 300);
  EXPECT_GT(moved, 0.9 * regular);
  EXPECT_LT(worst, 1e-12);
}

// The push: 0 farther than the zone from both limits, full (gain x rate) at the margin and
// beyond, bounded, and continuous (no step larger than the ramp's slope allows).
TEST(NullSpace, TheJointLimitRateIsBoundedContinuousAndZeroInTheMiddle) {
  NullSpaceParams<double> p;
  p.gain = 0.5;
  p.zone_rad = 0.5;
  p.margin_rad = 0.1;
  Joints<double, 1> lo, hi, rate;
  lo << -1;
  hi << 1;
  rate << 2;
  auto z = [&](double q) {
    Joints<double, 1> v;
    v << q;
    return joint_limit_rate<double, 1>(v, lo, hi, rate, p)(0);
  };
  EXPECT_EQ(z(0.0), 0.0);
  EXPECT_EQ(z(0.5), 0.0);   // exactly at the zone's edge
  EXPECT_EQ(z(-0.5), 0.0);
  EXPECT_EQ(z(0.9), -1.0);  // at the margin: gain x rate, away from the upper limit
  EXPECT_EQ(z(1.5), -1.0);  // beyond the limit too
  EXPECT_EQ(z(-0.95), 1.0);
  double prev = z(-1.2), worst_step = 0;
  for (double q = -1.2; q <= 1.2; q += 1e-4) {
    const double v = z(q);
    EXPECT_LE(std::fabs(v), 1.0);
    worst_step = std::max(worst_step, std::fabs(v - prev));
    prev = v;
  }
  // The ramp's steepest slope is 2 gain rate / (zone - margin) = 5 per rad: 5e-4 per 1e-4 step.
  EXPECT_LT(worst_step, 5.001e-4);
}

struct RunFigures {
  double min_distance_rad = 1e9;  // to any joint's nearest limit
  int closest_joint = -1;
  double worst_linear_m_s = 0, worst_angular_rad_s = 0;  // |J_M thetadot_C - xdot_C|, by part
  double rms_linear_m_s = 0;
  double max_rate_step = 0;  // largest tick-to-tick change of any joint rate
};

// 60 s at 1 kHz with perfect servos (theta_A = theta_C): the tool turned about the base's z axis
// from rest to 2 rad and back, three times (20 s periods, the rate a sine), which drives joint 1
// (0.7 rad from its stop at the start) into its limit unless the other joints take the motion.
RunFigures free_motion_run(double gain, double seconds = 60) {
  Kin kin(panda_config(gain));
  Ctl ctl(kin);
  Ctl::Params p;
  p.dt_s = 0.001;
  p.law.K_F.setConstant(-0.01);
  kin.limits(p.theta_min, p.theta_max, p.thetadot_max);
  EXPECT_EQ(ctl.configure(p), ConfigStatus::kOk);
  Q7 q = kReady, rate_prev = Q7::Zero();
  EXPECT_TRUE(ctl.reset(q));
  RunFigures f;
  double sum_lin2 = 0;
  const int ticks = static_cast<int>(seconds * 1000);
  const double amplitude_rad = 1.0, period_s = 20;  // the angle 1 - cos: 0 to 2 rad and back
  for (int k = 0; k < ticks; ++k) {
    const double t = k * 1e-3;
    const double w = amplitude_rad * 2 * M_PI / period_s * std::sin(2 * M_PI * t / period_s);
    Ctl::Inputs in;
    in.theta_A = q;
    in.master_ok = in.ft_ok = in.joints_ok = true;
    // A rigid rotation about the base's z axis: omega z, and the tool point's v = omega z x p.
    const Vec3<double> p_tool = forward_kinematics<double, 7>(kin.config().chain, q) * kin.config().T_F_T.p;
    in.xdot_C << -w * p_tool.y(), w * p_tool.x(), 0, 0, 0, w;
    Ctl::Outputs out;
    ctl.step(in, out);
    EXPECT_EQ(out.status, StepStatus::kRunning);
    const Twist<double> tw = ctl.kinematics().twist_in_control_frame(out.thetadot_C);
    const double lin = (tw - in.xdot_C).head<3>().norm(), ang = (tw - in.xdot_C).tail<3>().norm();
    f.worst_linear_m_s = std::max(f.worst_linear_m_s, lin);
    f.worst_angular_rad_s = std::max(f.worst_angular_rad_s, ang);
    sum_lin2 += lin * lin;
    f.max_rate_step = std::max(f.max_rate_step, (out.thetadot_C - rate_prev).cwiseAbs().maxCoeff());
    rate_prev = out.thetadot_C;
    q = out.theta_C;
    for (int i = 0; i < 7; ++i) {
      const double d = std::min(q(i) - p.theta_min(i), p.theta_max(i) - q(i));
      if (d < f.min_distance_rad) {
        f.min_distance_rad = d;
        f.closest_joint = i + 1;
      }
    }
  }
  f.rms_linear_m_s = std::sqrt(sum_lin2 / ticks);
  return f;
}

TEST(NullSpace, SixtySecondsDrivingAJointIntoItsLimit) {
#ifdef NTRFC_SANITIZE
  GTEST_SKIP() << "figures, not memory: the plain build runs it (37 s under the sanitizers; the other NullSpace runs "
                  "take the same code through them)";
#endif
  const RunFigures with = free_motion_run(1.0), without = free_motion_run(0.0);
  std::printf("60 s, joint 1 driven to its stop: null space on: closest %.3f rad (joint %d; margin 0.1), twist error "
              "worst %.2g m/s %.2g rad/s; off: closest %.3f rad (joint %d), twist error worst %.3f m/s %.3f rad/s, "
              "rms %.4f m/s; largest rate step on / off %.4f / %.4f rad/s\n",
              with.min_distance_rad, with.closest_joint, with.worst_linear_m_s, with.worst_angular_rad_s,
              without.min_distance_rad, without.closest_joint, without.worst_linear_m_s, without.worst_angular_rad_s,
              without.rms_linear_m_s, with.max_rate_step, without.max_rate_step);
  EXPECT_GE(with.min_distance_rad, 0.1);      // never inside the configured margin
  EXPECT_LT(with.worst_linear_m_s, 1e-9);     // the twist tracked throughout
  EXPECT_LT(with.worst_angular_rad_s, 1e-9);
  EXPECT_LT(with.max_rate_step, 0.01);        // no jumps from the push
  EXPECT_EQ(without.closest_joint, 1);        // contrast: joint 1 on its stop ...
  EXPECT_LT(without.min_distance_rad, 1e-9);
  EXPECT_GT(without.worst_angular_rad_s, 0.05);  // ... and the twist lost while it is
}

// The operator commands nothing: nothing moves, not even inside a zone (the push is gated by the
// task's speed: no self-motion, so the tool cannot drift); commanded slowly, an arm inside joint 1's
// zone leaves it through the null space while the tool follows the command exactly.
TEST(NullSpace, NoMotionAtRestAndTheZoneLeftWhileMoving) {
  const Q7 inside = (Q7() << 2.6, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398).finished();  // 0.3 rad from joint 1's stop
  for (const Q7& start : {Q7((Q7() << 0, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398).finished()), kReady, inside}) {
    for (const double speed : {0.0, 0.02}) {
      Kin kin(panda_config(1.0));
      Ctl ctl(kin);
      Ctl::Params p;
      p.law.K_F.setConstant(-0.01);
      kin.limits(p.theta_min, p.theta_max, p.thetadot_max);
      ASSERT_EQ(ctl.configure(p), ConfigStatus::kOk);
      ASSERT_TRUE(ctl.reset(start));
      Q7 q = start;
      Ctl::Outputs out;
      double worst_twist = 0;
      for (int k = 0; k < 5000; ++k) {
        Ctl::Inputs in;
        in.theta_A = q;
        in.master_ok = in.ft_ok = in.joints_ok = true;
        in.xdot_C(2) = speed;  // up, m/s
        ctl.step(in, out);
        worst_twist = std::max(worst_twist, (ctl.kinematics().twist_in_control_frame(out.thetadot_C) - in.xdot_C).norm());
        q = out.theta_C;
      }
      const double dist1 = p.theta_max(0) - q(0);
      std::printf("start q1 %.1f, %.2f m/s up: joints moved %.4f rad, q1 %.3f rad from its stop, twist error %.1e\n", start(0),
                  speed, (q - start).norm(), dist1, worst_twist);
      if (speed == 0) {
        EXPECT_EQ(q, start);  // not a bit of motion
        EXPECT_EQ(out.thetadot_C.norm(), 0.0);
      } else {
        EXPECT_LT(worst_twist, 1e-12);
        if (start(0) == inside(0)) {
          EXPECT_GT(dist1, 0.45);  // out of the zone's full part, most of the way
        }
      }
    }
  }
}


// The paper's corner (section 4's rates and K_F) on the Panda, the null space on, with perfect
// servos and a corner of springs at the tool point (a kinematic plant, not the MuJoCo laboratory:
// the 7-joint laboratory is not built yet): three planes 8, 10 and 8 mm beyond the start along the
// commanded directions, 20 kN/m each; the sensor reads the springs' force on the arm at the tool
// point, expressed in {S}. Each contacted axis settles on s xdot_C / K_F.
TEST(NullSpace, PaperCornerOnThePandaAgainstSprings) {
  constexpr double kInPerLbfS = 0.0254 / 4.4482216152605;  // in/(lbf s) -> m/(N s)
  Kin::Config c = panda_config(1.0);
  c.T_F_S = from_xyz_rpy<double>(Vec3<double>(0, 0, 0.02), Vec3<double>(0, 0, 0.3));  // sensor off the tool point
  Kin kin(c);
  Ctl ctl(kin);
  Ctl::Params p;
  p.law.K_F.setConstant(-0.0083 * kInPerLbfS);
  p.law.K_F.tail<3>().setConstant(-0.05);
  kin.limits(p.theta_min, p.theta_max, p.thetadot_max);
  ASSERT_EQ(ctl.configure(p), ConfigStatus::kOk);
  // Joint 1 starts inside its push's zone (0.3 rad from its stop): the null space works during the
  // approach and the contact.
  Q7 q = (Q7() << 2.6, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398).finished();
  ASSERT_TRUE(ctl.reset(q));
  const Vec3<double> v_C(0.1 * 0.0254, -0.2 * 0.0254, -0.15 * 0.0254);  // m/s
  const double start_s[3] = {0.5, 1.0, 1.5}, gap_m[3] = {0.008, 0.010, 0.008}, k_N_per_m = 2e4;
  const Vec3<double> p0 = (forward_kinematics<double, 7>(c.chain, q) * c.T_F_T).p;
  Vec3<double> wall;
  for (int a = 0; a < 3; ++a) wall(a) = p0(a) + (v_C(a) > 0 ? gap_m[a] : -gap_m[a]);
  Vec3<double> f_sum = Vec3<double>::Zero(), f_min = Vec3<double>::Constant(1e9), f_max = Vec3<double>::Constant(-1e9);
  double min_distance = 1e9;
  int n = 0;
  Ctl::Outputs out;
  for (int k = 0; k < 16000; ++k) {
    const double t = k * 1e-3;
    Ctl::Inputs in;
    in.theta_A = q;
    in.master_ok = in.ft_ok = in.joints_ok = true;
    for (int a = 0; a < 3; ++a) in.xdot_C(a) = t >= start_s[a] ? v_C(a) * std::min(1.0, (t - start_s[a]) / 0.3) : 0.0;
    // The springs' force on the arm at the tool point, in the base (= {M}: mrf kBase) ...
    const Transform<double> T_B_F = forward_kinematics<double, 7>(c.chain, q);
    const Vec3<double> tip = (T_B_F * c.T_F_T).p;
    Wrench<double> F_M = Wrench<double>::Zero();
    for (int a = 0; a < 3; ++a) {
      const double pen = v_C(a) > 0 ? tip(a) - wall(a) : wall(a) - tip(a);
      if (pen > 0) F_M(a) = (v_C(a) > 0 ? -1.0 : 1.0) * k_N_per_m * pen;
    }
    // ... as the sensor measures it: in {S}, about its origin.
    const Transform<double> T_B_S = T_B_F * c.T_F_S, T_B_M{Mat3<double>::Identity(), tip};
    in.F_S = transform_wrench(T_B_S.inverse() * T_B_M, F_M);
    ctl.step(in, out);
    ASSERT_EQ(out.status, StepStatus::kRunning) << "at " << t << " s";
    q = out.theta_C;
    for (int i = 0; i < 7; ++i) min_distance = std::min({min_distance, q(i) - p.theta_min(i), p.theta_max(i) - q(i)});
    if (t >= 12) {  // the last 4 s
      const Vec3<double> f = out.F_M.head<3>();
      f_sum += f;
      f_min = f_min.cwiseMin(f);
      f_max = f_max.cwiseMax(f);
      ++n;
    }
  }
  const Vec3<double> f_ss = f_sum / n;
  for (int a = 0; a < 3; ++a) {
    const double theory = v_C(a) / p.law.K_F(a);
    std::printf("Panda corner, axis %c: F_ss %.3f N (%.2f lbf), v/K_F %.3f N, error %.3f%%, peak-to-peak %.3f N\n", "XYZ"[a],
                f_ss(a), f_ss(a) / 4.4482216152605, theory, 100 * (f_ss(a) - theory) / theory, f_max(a) - f_min(a));
    EXPECT_NEAR(f_ss(a), theory, 0.03 * std::fabs(theory)) << "axis " << a;
  }
  const double q1_from_stop = p.theta_max(0) - q(0);
  std::printf("Panda corner: closest any joint came to a limit %.3f rad; joint 1 ends %.3f rad from its stop (started 0.297)\n",
              min_distance, q1_from_stop);
  EXPECT_GE(min_distance, 0.1);
  EXPECT_GT(q1_from_stop, 0.297);  // the null space moved it away while the tool did its work
}

}  // namespace
