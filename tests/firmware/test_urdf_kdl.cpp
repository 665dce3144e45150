// Each URDF loaded by ntrfc (hal/src/config/urdf_arm.cpp: origins through the firmware's rpy(),
// fixed joints folded) against Orocos KDL's chain built from the same file the way ROS's
// kdl_parser builds it (urdfdom's own quaternions, one segment per joint, fixed ones included):
// the pose of the control frame and the Jacobian at 1000 random poses.
#include <random>

#include <gtest/gtest.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <urdf_parser/urdf_parser.h>

#include "ntrfc/config/urdf_arm.hpp"
#include "ntrfc/serial_chain.hpp"
#include "kdl_compare.hpp"

namespace {

using namespace ntrfc;
using ntrfc::test::frame_error;

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

KDL::Joint to_kdl(const urdf::Joint& j) {
  const KDL::Frame F = to_kdl(j.parent_to_joint_origin_transform);
  const KDL::Vector axis(j.axis.x, j.axis.y, j.axis.z);
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS: return KDL::Joint(j.name, F.p, F.M * axis, KDL::Joint::RotAxis);
    case urdf::Joint::PRISMATIC: return KDL::Joint(j.name, F.p, F.M * axis, KDL::Joint::TransAxis);
    default: return KDL::Joint(j.name, KDL::Joint::None);
  }
}

/// KDL's chain from `base` to `tip` of the model (kdl_parser's segments).
KDL::Chain kdl_chain(const urdf::ModelInterface& m, const std::string& base, const std::string& tip) {
  std::vector<urdf::JointConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr l = m.getLink(tip); l && l->name != base; l = m.getLink(l->parent_joint->parent_link_name))
    path.insert(path.begin(), l->parent_joint);
  KDL::Chain c;
  for (const auto& j : path) c.addSegment(KDL::Segment(j->child_link_name, to_kdl(*j), to_kdl(j->parent_to_joint_origin_transform)));
  return c;
}

template <int N>
void check(const config::UrdfChainSpec& spec, unsigned seed) {
  const config::UrdfArmLoad r = config::load_urdf_arm(spec);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.value.arm.dof, N);
  const ChainModel<double, N> m = r.value.arm.chain_as<double, N>();
  const Transform<double> T_F_M = r.value.arm.T_F_T(), T_F_S = r.value.arm.T_F_S;
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(spec.path);
  ASSERT_TRUE(model);
  const KDL::Chain to_control = kdl_chain(*model, spec.base_link, spec.control_link);
  const KDL::Chain to_sensor = kdl_chain(*model, spec.base_link, spec.sensor_link);
  ASSERT_EQ(to_control.getNrOfJoints(), static_cast<unsigned>(N));
  KDL::ChainFkSolverPos_recursive fk_control(to_control), fk_sensor(to_sensor);
  KDL::ChainJntToJacSolver jac(to_control);
  std::mt19937 rng(seed);
  double worst_fk = 0, worst_jac = 0;
  for (int n = 0; n < 1000; ++n) {
    Joints<double, N> q;
    KDL::JntArray kq(N);
    for (int i = 0; i < N; ++i) {
      const JointModel<double>& j = m.joints[static_cast<std::size_t>(i)];
      q(i) = std::uniform_real_distribution<double>(std::max(j.lower, -M_PI), std::min(j.upper, M_PI))(rng);
      kq(static_cast<unsigned>(i)) = q(i);
    }
    KDL::Frame f_control, f_sensor;
    ASSERT_GE(fk_control.JntToCart(kq, f_control), 0);
    ASSERT_GE(fk_sensor.JntToCart(kq, f_sensor), 0);
    Jacobian<double, N> J_B;
    worst_fk = std::max(worst_fk, frame_error(f_control, jacobian_base<double, N>(m, q, T_F_M, J_B)));
    worst_fk = std::max(worst_fk, frame_error(f_sensor, forward_kinematics<double, N>(m, q) * T_F_S));
    KDL::Jacobian kj(N);
    ASSERT_GE(jac.JntToJac(kq, kj), 0);  // base frame, reference point the control frame: as J_B
    for (int row = 0; row < 6; ++row)
      for (int c = 0; c < N; ++c)
        worst_jac = std::max(worst_jac, std::fabs(kj(static_cast<unsigned>(row), static_cast<unsigned>(c)) - J_B(row, c)));
  }
  EXPECT_LT(worst_fk, 1e-9);
  EXPECT_LT(worst_jac, 1e-9);
  std::printf("%s: worst |FK - KDL| %.2e, worst |J - KDL| %.2e over 1000 poses\n", spec.path.c_str(), worst_fk, worst_jac);
}

const std::string kSrc = NTRFC_SOURCE_DIR;

TEST(UrdfKdl, MerlinFile) { check<6>({kSrc + "/board/robots/merlin_mr6500.urdf", "base_link", "link_6", "ft_sensor", "tool"}, 11); }
TEST(UrdfKdl, PumaFile) { check<6>({kSrc + "/board/robots/puma560.urdf", "base_link", "link_6", "ft_sensor", "tool"}, 12); }
TEST(UrdfKdl, PandaFile) { check<7>({kSrc + "/board/robots/panda.urdf", "panda_link0", "panda_link8", "ft_sensor", "tool"}, 14); }
TEST(UrdfKdl, SevenJointsWithFixedJointsBetween) {
  check<7>({kSrc + "/tests/data/urdf/folded_7dof.urdf", "base_link", "flange", "ft", "tcp"}, 13);
}

}  // namespace
