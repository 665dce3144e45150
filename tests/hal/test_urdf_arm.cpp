// Arms from their URDF (hal/src/config/urdf_arm.cpp): the built-in arms' files load as the built-in
// arms, the generated header (urdf2hpp) equals the loaded chain bit for bit, and every refusal
// names the file and the element in one line. The kinematics of each loaded file against Orocos
// KDL's chain built from the same file: tests/firmware/test_kinematics_kdl.cpp.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "ntrfc/arms.hpp"
#include "ntrfc/robots.hpp"
#include "ntrfc/config/urdf_arm.hpp"
#include "../support/temp_path.hpp"
#include "urdf_chains/merlin_mr6500_chain.hpp"

namespace {

using namespace ntrfc;
using ntrfc::config::load_urdf_arm;
using ntrfc::config::UrdfArmLoad;
using ntrfc::config::UrdfChainSpec;

const std::string kRobots = std::string(NTRFC_SOURCE_DIR) + "/board/robots/";

UrdfChainSpec builtin_spec(const std::string& file) {
  return {kRobots + file, "base_link", "link_6", "ft_sensor", "tool"};
}

bool same(const Transform<double>& a, const Transform<double>& b) { return a.R == b.R && a.p == b.p; }

double worst(const Transform<double>& a, const Transform<double>& b) {
  return std::max((a.R - b.R).cwiseAbs().maxCoeff(), (a.p - b.p).cwiseAbs().maxCoeff());
}

// The file loads as the registry's arm: the chain, limits, rates, sensor and tool within `tol`
// (0: bit for bit), and what URDF carries of the simulation's estimates exactly.
void expect_loads_as_builtin(const std::string& file, const char* builtin, double tol) {
  const UrdfArmLoad r = load_urdf_arm(builtin_spec(file));
  ASSERT_TRUE(r.ok) << r.error;
  const ArmDescription& got = r.value.arm;
  const ArmDescription& want = *find_arm(builtin);
  ASSERT_EQ(got.dof, want.dof);
  EXPECT_EQ(r.value.joint_names.size(), 6u);
  for (int i = 0; i < want.dof; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const JointModel<double>& a = got.chain.joints[k];
    const JointModel<double>& b = want.chain.joints[k];
    SCOPED_TRACE("joint " + std::to_string(i + 1));
    if (tol == 0)
      EXPECT_TRUE(same(a.origin, b.origin));
    else
      EXPECT_LE(worst(a.origin, b.origin), tol);
    EXPECT_EQ(a.axis, b.axis);
    EXPECT_EQ(a.type, b.type);
    EXPECT_EQ(a.lower, b.lower);
    EXPECT_EQ(a.upper, b.upper);
    EXPECT_EQ(a.max_rate, b.max_rate);
    EXPECT_EQ(got.link_mass_kg[k], want.link_mass_kg[k]);
    EXPECT_EQ(got.damping_Nms[k], want.damping_Nms[k]);
    EXPECT_EQ(got.friction_Nm[k], want.friction_Nm[k]);
    EXPECT_EQ(got.torque_limit_Nm[k], want.torque_limit_Nm[k]);
  }
  EXPECT_TRUE(same(got.chain.T_last_F, want.chain.T_last_F));
  EXPECT_TRUE(same(got.T_F_S, want.T_F_S));
  EXPECT_TRUE(r.value.has_control_frame);
  EXPECT_EQ(got.tool_xyz, want.tool_xyz);
  EXPECT_EQ(got.tool_rpy, want.tool_rpy);
}

TEST(UrdfArm, MerlinFileIsTheBuiltInMerlinBitForBit) { expect_loads_as_builtin("merlin_mr6500.urdf", "merlin_mr6500", 0); }

// The built-in PUMA comes through the standard-DH converter, which rotates d_i by Rx(alpha_{i-1})
// (cos(pi/2) = 6e-17 in double); the file writes those offsets as 0.
TEST(UrdfArm, PumaFileIsTheBuiltInPumaToRounding) { expect_loads_as_builtin("puma560.urdf", "puma560", 1e-16); }

// The 7-joint Panda from its maker's modified-DH table (robots.hpp panda()): the file written
// from the same table loads as it, and at q = 0 the flange is where the table puts it.
TEST(UrdfArm, PandaFileIsTheMakersModifiedDhTable) {
  const UrdfArmLoad r = load_urdf_arm({kRobots + "panda.urdf", "panda_link0", "panda_link8", "ft_sensor", "tool"});
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.value.arm.dof, 7);
  const ChainModel<double, 7> got = r.value.arm.chain_as<double, 7>(), want = panda<double>();
  for (std::size_t i = 0; i < 7; ++i) {
    SCOPED_TRACE("joint " + std::to_string(i + 1));
    EXPECT_LE(worst(got.joints[i].origin, want.joints[i].origin), 1e-16);
    EXPECT_EQ(got.joints[i].axis, want.joints[i].axis);
    EXPECT_EQ(got.joints[i].lower, want.joints[i].lower);
    EXPECT_EQ(got.joints[i].upper, want.joints[i].upper);
    EXPECT_EQ(got.joints[i].max_rate, want.joints[i].max_rate);
  }
  EXPECT_TRUE(same(got.T_last_F, want.T_last_F));
  const Transform<double> T0 = forward_kinematics<double, 7>(got, Joints<double, 7>::Zero());
  EXPECT_LT((T0.p - Vec3<double>(0.088, 0, 0.333 + 0.316 + 0.384 - 0.107)).norm(), 1e-15);
  EXPECT_EQ(r.value.arm.torque_limit_Nm[0], 87);
  EXPECT_EQ(r.value.arm.torque_limit_Nm[6], 12);
}

TEST(UrdfArm, FixedJointsFoldIntoTheNextOriginAndMassesIntoTheMovingLink) {
  const std::string file = std::string(NTRFC_SOURCE_DIR) + "/tests/data/urdf/folded_7dof.urdf";
  const UrdfArmLoad r = load_urdf_arm({file, "base_link", "flange", "ft", "tcp"});
  ASSERT_TRUE(r.ok) << r.error;
  const ArmDescription& a = r.value.arm;
  ASSERT_EQ(a.dof, 7);
  EXPECT_EQ(r.value.joint_names, (std::vector<std::string>{"j1", "j2", "j3", "j4", "j5", "j6", "j7"}));
  // j2's origin is the fixed cover's origin times its own; j4's carries two fixed joints.
  const Transform<double> cover = from_xyz_rpy<double>(Vec3<double>(0, 0.05, 0), Vec3<double>(0, 0, 0));
  const Transform<double> j2 = from_xyz_rpy<double>(Vec3<double>(0, -0.05, 0.1), Vec3<double>(-1.5707963267948966, 0, 0));
  EXPECT_TRUE(same(a.chain.joints[1].origin, cover * j2));
  const Transform<double> j3a = from_xyz_rpy<double>(Vec3<double>(0.08, 0, 0.1), Vec3<double>(0.2, 0.3, -0.4));
  const Transform<double> j3b = from_xyz_rpy<double>(Vec3<double>(0, 0.02, 0), Vec3<double>(0, 0, 1));
  const Transform<double> j4 = from_xyz_rpy<double>(Vec3<double>(0.05, 0, 0.2), Vec3<double>(0, 0, 0));
  EXPECT_TRUE(same(a.chain.joints[3].origin, j3a * j3b * j4));
  // Axes come out unit; the prismatic joint in m; continuous joints unbounded.
  EXPECT_DOUBLE_EQ(a.chain.joints[2].axis.norm(), 1.0);
  EXPECT_EQ(a.chain.joints[2].axis, Vec3<double>(0.6, 0, 0.8));
  EXPECT_NEAR(a.chain.joints[3].axis(0), std::sqrt(0.5), 2.3e-16);  // 1 / |(1, 1, 0)|: one ulp
  EXPECT_EQ(a.chain.joints[3].type, JointType::kPrismatic);
  EXPECT_EQ(a.chain.joints[3].upper, 0.25);
  EXPECT_EQ(a.chain.joints[2].upper, std::numeric_limits<double>::max());
  EXPECT_EQ(a.chain.joints[6].lower, -std::numeric_limits<double>::max());
  // The flange after the last joint; the cover's mass counted with link 1; the camera branch not.
  EXPECT_TRUE(same(a.chain.T_last_F, from_xyz_rpy<double>(Vec3<double>(0, 0, 0.05), Vec3<double>(0, 0, -0.785398163397448))));
  EXPECT_EQ(a.link_mass_kg[0], 3.5);
  EXPECT_EQ(a.damping_Nms[0], 1.5);
  EXPECT_EQ(a.friction_Nm[0], 0.3);
  EXPECT_EQ(a.torque_limit_Nm[3], 300);
  // The sensor one fixed joint from the flange; the control frame three (its rpy recovered).
  EXPECT_TRUE(same(a.T_F_S, from_xyz_rpy<double>(Vec3<double>(0, 0, 0.01), Vec3<double>(3.14159265358979, 0, 0))));
  const Transform<double> tcp = a.T_F_S * from_xyz_rpy<double>(Vec3<double>(0, 0, -0.03), Vec3<double>(0, 0, 0)) *
                                from_xyz_rpy<double>(Vec3<double>(0.02, 0, -0.1), Vec3<double>(0.3, 0.2, 0.1));
  EXPECT_LT(worst(a.T_F_T(), tcp), 1e-15);
}

// --- urdf2hpp: the generated header is the loaded chain ---------------------------------------

TEST(UrdfArm, GeneratedHeaderIsCurrentAndEqualsTheLoadedChainBitForBit) {
  const UrdfChainSpec spec = builtin_spec("merlin_mr6500.urdf");
  const UrdfArmLoad r = load_urdf_arm(spec);
  ASSERT_TRUE(r.ok) << r.error;
  // The committed header (which the Cortex-M images compile) is what urdf2hpp writes today.
  UrdfChainSpec as_named = spec;
  as_named.path = "board/robots/merlin_mr6500.urdf";
  const std::string want = config::urdf_chain_header(r.value, "merlin_mr6500", as_named.path, as_named);
  std::ifstream in(std::string(NTRFC_SOURCE_DIR) + "/board/robots/urdf_chains/merlin_mr6500_chain.hpp");
  std::stringstream committed;
  committed << in.rdbuf();
  EXPECT_EQ(committed.str(), want) << "regenerate: tools/ntrfc urdf2hpp board/robots/merlin_mr6500.urdf --base base_link "
                                      "--tip link_6 --sensor ft_sensor --control tool --name merlin_mr6500";
  // The compiled header's chain equals the loaded one and the built-in one exactly.
  const ChainModel<double, 6> gen = urdf::merlin_mr6500_chain<double>();
  const ChainModel<double, 6> builtin = merlin_mr6500<double>();
  for (std::size_t i = 0; i < 6; ++i) {
    const JointModel<double>& b = builtin.joints[i];
    EXPECT_TRUE(same(gen.joints[i].origin, b.origin));
    EXPECT_EQ(gen.joints[i].axis, b.axis);
    EXPECT_EQ(gen.joints[i].lower, b.lower);
    EXPECT_EQ(gen.joints[i].upper, b.upper);
    const JointModel<double>& l = r.value.arm.chain.joints[i];
    EXPECT_TRUE(same(gen.joints[i].origin, l.origin));
    EXPECT_EQ(gen.joints[i].axis, l.axis);
    EXPECT_EQ(gen.joints[i].type, l.type);
    EXPECT_EQ(gen.joints[i].lower, l.lower);
    EXPECT_EQ(gen.joints[i].upper, l.upper);
    EXPECT_EQ(gen.joints[i].max_rate, l.max_rate);
  }
  EXPECT_TRUE(same(gen.T_last_F, r.value.arm.chain.T_last_F));
  EXPECT_TRUE(same(urdf::merlin_mr6500_T_F_S<double>(), r.value.arm.T_F_S));
  EXPECT_TRUE(same(urdf::merlin_mr6500_T_F_M<double>(), r.value.arm.T_F_T()));
  // In float, what chain_as<float> gives.
  const ChainModel<float, 6> f = urdf::merlin_mr6500_chain<float>(), g = r.value.arm.chain_as<float, 6>();
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_TRUE(f.joints[i].origin.R == g.joints[i].origin.R && f.joints[i].origin.p == g.joints[i].origin.p);
    EXPECT_EQ(f.joints[i].upper, g.joints[i].upper);
  }
}

// --- refusals: one line naming the file and the element -----------------------------------------

std::string write(const std::string& name, const std::string& text) {
  const std::string path = test::temp_path(name);
  std::ofstream(path) << text;
  return path;
}

// A chain of `n` revolute joints l0 -> l1 -> ... -> ln and a fixed sensor link "ft" on ln; joint
// j2 takes the type, the extra elements (axis, mimic) and the limit given, the others are plain.
std::string chain_urdf(int n, const std::string& joint2_extra = "", const std::string& joint2_type = "revolute",
                       const std::string& joint2_limit = "<limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/>") {
  std::string s = "<?xml version=\"1.0\"?>\n<robot name=\"t\">\n";
  for (int i = 0; i <= n; ++i) s += "  <link name=\"l" + std::to_string(i) + "\"/>\n";
  s += "  <link name=\"ft\"/>\n";
  for (int i = 1; i <= n; ++i) {
    const bool special = i == 2;
    s += "  <joint name=\"j" + std::to_string(i) + "\" type=\"" + (special ? joint2_type : "revolute") + "\">";
    s += "<parent link=\"l" + std::to_string(i - 1) + "\"/><child link=\"l" + std::to_string(i) + "\"/>";
    s += "<origin xyz=\"0 0 0.1\"/>";
    s += special ? joint2_extra + joint2_limit : "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/>";
    s += "</joint>\n";
  }
  s += "  <joint name=\"ft_mount\" type=\"fixed\"><parent link=\"l" + std::to_string(n) + "\"/><child link=\"ft\"/></joint>\n";
  s += "</robot>\n";
  return s;
}

void expect_refused(const UrdfChainSpec& spec, const std::string& element, const std::string& reason) {
  const UrdfArmLoad r = load_urdf_arm(spec);
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.error.rfind(spec.path + ": ", 0), 0u) << r.error;
  EXPECT_NE(r.error.find(element), std::string::npos) << r.error;
  EXPECT_NE(r.error.find(reason), std::string::npos) << r.error;
  EXPECT_EQ(r.error.find('\n'), std::string::npos) << r.error;
}

UrdfChainSpec spec_of(const std::string& path, int n) { return {path, "l0", "l" + std::to_string(n), "ft", ""}; }

TEST(UrdfArmRefuses, AGoodChainLoads) {
  const UrdfArmLoad r = load_urdf_arm(spec_of(write("good.urdf", chain_urdf(6, "<axis xyz=\"0 1 0\"/>")), 6));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.value.arm.dof, 6);
}

TEST(UrdfArmRefuses, AMissingFile) {
  expect_refused(spec_of(test::temp_path("absent.urdf"), 6), "absent.urdf", "cannot read the file");
}

TEST(UrdfArmRefuses, MalformedXmlWithItsLine) {
  std::string text = chain_urdf(6);
  text.insert(text.find("<joint name=\"j3\""), "<joint name=\"broken\" type=\"revolute\"\n");
  expect_refused(spec_of(write("malformed.urdf", text), 6), "line ", "malformed XML");
}

TEST(UrdfArmRefuses, AnUnknownLink) {
  UrdfChainSpec s = spec_of(write("unknown.urdf", chain_urdf(6)), 6);
  s.tip_link = "l66";
  expect_refused(s, "tip_link 'l66'", "no such link");
  s = spec_of(s.path, 6);
  s.sensor_link = "wrist_ft";
  expect_refused(s, "sensor_link 'wrist_ft'", "no such link");
}

TEST(UrdfArmRefuses, NoChainBetweenTheLinks) {
  UrdfChainSpec s = spec_of(write("reversed.urdf", chain_urdf(6)), 6);
  std::swap(s.base_link, s.tip_link);
  expect_refused(s, "no chain from base_link 'l6' to tip_link 'l0'", "is not below");
}

TEST(UrdfArmRefuses, FiveOrEightMovingJoints) {
  expect_refused(spec_of(write("five.urdf", chain_urdf(5)), 5), "the chain 'l0' -> 'l5'", "has 5 moving joints; ntrfc drives 6 or 7");
  expect_refused(spec_of(write("eight.urdf", chain_urdf(8)), 8), "the chain 'l0' -> 'l8'", "has 8 moving joints");
}

TEST(UrdfArmRefuses, MimicFloatingAndPlanarJointsInTheChain) {
  expect_refused(spec_of(write("mimic.urdf", chain_urdf(6, "<axis xyz=\"0 0 1\"/><mimic joint=\"j1\" multiplier=\"1\"/>")), 6),
                 "joint 'j2'", "a mimic joint cannot be in the chain");
  expect_refused(spec_of(write("floating.urdf", chain_urdf(6, "", "floating", "")), 6), "joint 'j2'",
                 "a floating joint cannot be in the chain");
  expect_refused(spec_of(write("planar.urdf", chain_urdf(6, "<axis xyz=\"0 0 1\"/>", "planar", "")), 6), "joint 'j2'",
                 "a planar joint cannot be in the chain");
}

TEST(UrdfArmRefuses, AZeroAxis) {
  expect_refused(spec_of(write("zero_axis.urdf", chain_urdf(6, "<axis xyz=\"0 0 0\"/>")), 6), "joint 'j2': <axis xyz>",
                 "the axis is zero");
}

TEST(UrdfArmRefuses, ARevoluteJointWithoutLimits) {
  expect_refused(spec_of(write("no_limit.urdf", chain_urdf(6, "<axis xyz=\"0 0 1\"/>", "revolute", "")), 6), "joint 'j2': <limit>",
                 "a revolute joint needs lower and upper");
  expect_refused(spec_of(write("no_lower.urdf", chain_urdf(6, "<axis xyz=\"0 0 1\"/>", "revolute",
                                                            "<limit upper=\"1\" velocity=\"1\" effort=\"1\"/>")),
                         6),
                 "joint 'j2': <limit>", "a revolute joint needs lower and upper");
  expect_refused(spec_of(write("prismatic.urdf", chain_urdf(6, "<axis xyz=\"0 0 1\"/>", "prismatic",
                                                             "<limit velocity=\"1\" effort=\"1\"/>")),
                         6),
                 "joint 'j2': <limit>", "a prismatic joint needs lower and upper");
}

TEST(UrdfArmRefuses, ASensorThatMovesAgainstTheFlange) {
  UrdfChainSpec s = spec_of(write("sensor_moves.urdf", chain_urdf(7)), 6);
  s.sensor_link = "l7";
  expect_refused(s, "sensor_link 'l7': joint 'j7'", "moves (it must be fixed to the flange)");
  s.sensor_link = "l2";
  expect_refused(s, "sensor_link 'l2'", "not below tip_link 'l6'");
}

TEST(UrdfArmRefuses, ABrokenTreeInUrdfdomsWords) {
  std::string text = chain_urdf(6);
  text.replace(text.find("<child link=\"l4\"/>"), 18, "<child link=\"l9\"/>");
  expect_refused(spec_of(write("tree.urdf", text), 6), "urdfdom:", "child link [l9] of joint [j4] not found");
}

}  // namespace
