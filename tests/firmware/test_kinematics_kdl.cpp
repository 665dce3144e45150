// Forward kinematics, Jacobians, the DH converters and the resolved rate against Orocos KDL
// (an independent implementation) at 1000 random configurations per model.
#include <random>

#include <gtest/gtest.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>

#include <Eigen/SVD>

#include "ntrfc/resolved_rate.hpp"
#include "ntrfc/robots.hpp"
#include "ntrfc/serial_chain.hpp"
#include "arm_fixture.hpp"
#include "kdl_compare.hpp"

namespace {

using namespace ntrfc;
using ntrfc::test::frame_error;
using M6 = ChainModel<double, 6>;

KDL::Frame to_kdl(const Transform<double>& T) {
  KDL::Rotation R(T.R(0, 0), T.R(0, 1), T.R(0, 2), T.R(1, 0), T.R(1, 1), T.R(1, 2), T.R(2, 0), T.R(2, 1), T.R(2, 2));
  return KDL::Frame(R, KDL::Vector(T.p(0), T.p(1), T.p(2)));
}

// The chain in KDL's own terms: segment 0 a fixed joint carrying joint 1's origin, then each
// joint with the next origin (or the flange transform, then the tool offset) as its tip.
template <int N>
KDL::Chain kdl_chain(const ChainModel<double, N>& m, const Transform<double>& T_F_E = {}) {
  KDL::Chain c;
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(m.joints[0].origin)));
  for (int i = 0; i < N; ++i) {
    const auto& j = m.joints[static_cast<size_t>(i)];
    const KDL::Vector axis(j.axis(0), j.axis(1), j.axis(2));
    const KDL::Joint kj("j", KDL::Vector::Zero(), axis,
                        j.type == JointType::kPrismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
    const Transform<double> tip = i + 1 < N ? m.joints[static_cast<size_t>(i + 1)].origin : m.T_last_F * T_F_E;
    c.addSegment(KDL::Segment(kj, to_kdl(tip)));
  }
  return c;
}

template <int N>
Joints<double, N> random_q(const ChainModel<double, N>& m, std::mt19937& rng) {
  Joints<double, N> q;
  for (int i = 0; i < N; ++i) {
    const auto& j = m.joints[static_cast<size_t>(i)];
    const double lo = std::max(j.lower, -M_PI), hi = std::min(j.upper, M_PI);
    q(i) = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

// A tool offset from the flange, as the peg holder of the paper's Sec. 4.
const Transform<double> kTool = from_xyz_rpy<double>(Vec3<double>(0.05, -0.02, 0.15), Vec3<double>(0.1, -0.2, 0.3));

template <int N>
void check_against_kdl(const ChainModel<double, N>& m, unsigned seed) {
  const KDL::Chain chain = kdl_chain<N>(m, kTool);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  std::mt19937 rng(seed);
  double worst_fk = 0, worst_jac = 0;
  for (int n = 0; n < 1000; ++n) {
    const auto q = random_q<N>(m, rng);
    KDL::JntArray kq(N);
    for (int i = 0; i < N; ++i) kq(i) = q(i);
    KDL::Frame f;
    ASSERT_GE(fk.JntToCart(kq, f), 0);
    Jacobian<double, N> J_B;
    const Transform<double> T_B_E = jacobian_base<double, N>(m, q, kTool, J_B);
    worst_fk = std::max(worst_fk, frame_error(f, T_B_E));
    worst_fk = std::max(worst_fk, frame_error(f, forward_kinematics<double, N>(m, q) * kTool));
    KDL::Jacobian kj(N);
    ASSERT_GE(jac.JntToJac(kq, kj), 0);  // base frame, reference point the tip: as J_B
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < N; ++c) worst_jac = std::max(worst_jac, std::fabs(kj(static_cast<unsigned>(r), static_cast<unsigned>(c)) - J_B(r, c)));
  }
  EXPECT_LT(worst_fk, 1e-9);
  EXPECT_LT(worst_jac, 1e-9);
}

TEST(KinematicsKdl, Puma560) { check_against_kdl<6>(puma560<double>(), 1); }
TEST(KinematicsKdl, MerlinMr6500) { check_against_kdl<6>(merlin_mr6500<double>(), 2); }

TEST(KinematicsKdl, SevenJointChain) {
  // A redundant arm: the PUMA with an extra roll joint on the flange.
  ChainModel<double, 7> m;
  const M6 p = puma560<double>();
  for (int i = 0; i < 6; ++i) m.joints[static_cast<size_t>(i)] = p.joints[static_cast<size_t>(i)];
  m.joints[6].origin = p.T_last_F * from_xyz_rpy<double>(Vec3<double>(0, 0, 0.1), Vec3<double>(0, 0, 0));
  m.joints[6].axis = Vec3<double>(0, 0, 1);
  check_against_kdl<7>(m, 3);
}

TEST(KinematicsKdl, PrismaticJoints) {
  M6 m = merlin_mr6500<double>();
  m.joints[2].type = JointType::kPrismatic;
  m.joints[2].lower = -0.2;
  m.joints[2].upper = 0.2;
  check_against_kdl<6>(m, 4);
}

// The DH converters against KDL's own DH frames (Frame::DH, Frame::DH_Craig1989) on random tables.
TEST(KinematicsKdl, DhConvertersMatchKdlDhFrames) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> len(-0.5, 0.5), ang(-M_PI, M_PI);
  for (int table = 0; table < 50; ++table) {
    std::array<DhRow<double>, 6> dh;
    for (auto& r : dh) r = {len(rng), ang(rng), len(rng), ang(rng)};
    const M6 standard = from_standard_dh<double, 6>(dh), modified = from_modified_dh<double, 6>(dh);
    for (int n = 0; n < 20; ++n) {
      Joints<double, 6> q;
      for (int i = 0; i < 6; ++i) q(i) = ang(rng);
      KDL::Frame fs = KDL::Frame::Identity(), fm = KDL::Frame::Identity();
      for (int i = 0; i < 6; ++i) {
        const auto& r = dh[static_cast<size_t>(i)];
        fs = fs * KDL::Frame::DH(r.a, r.alpha, r.d, r.theta + q(i));
        fm = fm * KDL::Frame::DH_Craig1989(r.a, r.alpha, r.d, r.theta + q(i));
      }
      EXPECT_LT(frame_error(fs, forward_kinematics<double, 6>(standard, q)), 1e-12);
      EXPECT_LT(frame_error(fm, forward_kinematics<double, 6>(modified, q)), 1e-12);
    }
  }
}

TEST(KinematicsKdl, PumaStandardDhKnownPose) {
  // q = 0: the arm stretched along x: x = a2 + ... the wrist centre at (a2 + a3, -d3, d1 + d4)
  // = (0.4521, -0.15005, 1.1038), and the flange coincides with it (d6 = 0).
  const auto T = forward_kinematics<double, 6>(puma560<double>(), Joints<double, 6>::Zero());
  EXPECT_NEAR(T.p(0), 0.4521, 1e-12);
  EXPECT_NEAR(T.p(1), -0.15005, 1e-12);
  EXPECT_NEAR(T.p(2), 0.672 + 0.4318, 1e-12);
}

TEST(KinematicsKdl, MerlinWristAxesMeetInOnePoint) {
  const M6 m = merlin_mr6500<double>();
  std::mt19937 rng(6);
  for (int n = 0; n < 100; ++n) {
    const auto q = random_q<6>(m, rng);
    Transform<double> T;
    std::array<Vec3<double>, 6> o, z;
    for (int i = 0; i < 6; ++i) {
      T = T * m.joints[static_cast<size_t>(i)].origin;
      o[static_cast<size_t>(i)] = T.p;
      z[static_cast<size_t>(i)] = T.R * m.joints[static_cast<size_t>(i)].axis;
      T = T * joint_motion(m.joints[static_cast<size_t>(i)], q(i));
    }
    // Distance from the J5 axis/J4 axis intersection point to the J6 axis.
    const Vec3<double> c = o[4] + z[4] * (z[4].dot(o[3] - o[4]));  // J4 and J5 axes are perpendicular
    const double d4 = ((c - o[3]).cross(z[3])).norm(), d6 = ((c - o[5]).cross(z[5])).norm();
    EXPECT_LT(d4, 1e-12);
    EXPECT_LT(d6, 1e-12);
  }
}

TEST(KinematicsKdl, ResolvedRateMatchesKdlPinvAwayFromSingularities) {
  for (const M6& m : {puma560<double>(), merlin_mr6500<double>()}) {
    const KDL::Chain chain = kdl_chain<6>(m, kTool);
    KDL::ChainIkSolverVel_pinv ik(chain, 1e-12, 500);
    ResolvedRate<double, 6> rr;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.2, 0.2);
    int checked = 0;
    double worst = 0;
    for (int n = 0; n < 1000; ++n) {
      const auto q = random_q<6>(m, rng);
      Jacobian<double, 6> J_B;
      jacobian_base<double, 6>(m, q, kTool, J_B);
      const double smin = Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>>(J_B).singularValues()(5);
      if (smin < 2 * rr.params().sigma_threshold) continue;  // regular workspace only
      Twist<double> xdot;
      for (int i = 0; i < 6; ++i) xdot(i) = u(rng);
      rr.reset();
      Joints<double, 6> qd;
      ASSERT_TRUE(rr.solve(J_B, xdot, Joints<double, 6>::Constant(1e9), qd));
      KDL::JntArray kq(6), kqd(6);
      for (int i = 0; i < 6; ++i) kq(i) = q(i);
      KDL::Twist t(KDL::Vector(xdot(0), xdot(1), xdot(2)), KDL::Vector(xdot(3), xdot(4), xdot(5)));
      ASSERT_GE(ik.CartToJnt(kq, t, kqd), 0);
      for (int i = 0; i < 6; ++i) worst = std::max(worst, std::fabs(kqd(i) - qd(i)) / (1 + std::fabs(qd(i))));
      ++checked;
    }
    EXPECT_GT(checked, 300);
    EXPECT_LT(worst, 1e-9);
  }
}

}  // namespace

// The controller's wrench transform and payload model against KDL (moved from
// test_controller_6dof.cpp, which runs without KDL).
namespace kdl_controller {
using namespace ntrfc;
using namespace ntrfc::test;
KDL::Frame kdl(const Transform<double>& T) {
  return KDL::Frame(KDL::Rotation(T.R(0, 0), T.R(0, 1), T.R(0, 2), T.R(1, 0), T.R(1, 1), T.R(1, 2), T.R(2, 0),
                                  T.R(2, 1), T.R(2, 2)),
                    KDL::Vector(T.p(0), T.p(1), T.p(2)));
}
W from_kdl(const KDL::Wrench& w) {
  W out;
  out << w.force.x(), w.force.y(), w.force.z(), w.torque.x(), w.torque.y(), w.torque.z();
  return out;
}
KDL::Wrench to_kdl(const W& w) { return KDL::Wrench(KDL::Vector(w(0), w(1), w(2)), KDL::Vector(w(3), w(4), w(5))); }

TEST(Kinematics6, WrenchTransformMatchesKdl) {
  for (MrfAttachment mrf : {MrfAttachment::kTool, MrfAttachment::kBase}) {
    Kin kin(merlin_config(mrf));
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int n = 0; n < 200; ++n) {
      Q q = kMerlinNominal;
      for (int i = 0; i < 6; ++i) q(i) += 0.5 * u(rng);
      kin.update(q);
      W F_S;
      for (int i = 0; i < 6; ++i) F_S(i) = 10 * u(rng);
      // KDL: Frame * Wrench re-expresses the wrench and moves its reference point.
      const W expect = from_kdl(kdl(kin.T_M_S()) * to_kdl(F_S));
      EXPECT_LT((kin.wrench_to_control_frame(F_S) - expect).norm(), 1e-12);
    }
  }
}


TEST(Kinematics6, PayloadIsCompensatedAtEveryPose) {
  // The sensor reading of a 1.2 kg peg holder, computed independently with KDL (weight at the
  // centre of mass, moved to the sensor frame), is removed at every pose.
  Kin::Config c = merlin_config();
  c.payload_mass_kg = 1.2;
  c.payload_com_S = Vec3<double>(0.01, -0.02, 0.08);
  Kin kin(c);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int n = 0; n < 200; ++n) {
    Q q = kMerlinNominal;
    for (int i = 0; i < 6; ++i) q(i) += u(rng);
    kin.update(q);
    const Transform<double> T_B_S = kin.T_B_M() * kin.T_M_S();
    const KDL::Frame T_S_com(kdl(T_B_S).M.Inverse(), KDL::Vector(c.payload_com_S(0), c.payload_com_S(1), c.payload_com_S(2)));
    // Weight expressed in base axes at the centre of mass -> sensor axes at the sensor origin.
    const KDL::Wrench weight_S = T_S_com * KDL::Wrench(KDL::Vector(0, 0, -9.80665 * 1.2), KDL::Vector::Zero());
    const W reading = from_kdl(weight_S);
    EXPECT_LT(kin.compensate_payload(reading, W::Zero()).norm(), 1e-12);
  }
}

}  // namespace kdl_controller
