// An arm from its URDF (Debian's liburdfdom, no ROS): the serial chain between a base link and a
// tip link becomes the firmware's chain model (serial_chain.hpp: per moving joint a fixed origin
// and a motion about / along a unit axis), with the F/T sensor's link and the control frame {M}
// placed on the tip — the names ros2_controllers' admittance controller takes (kinematics.base,
// kinematics.tip, ft_sensor.frame, control.frame).
//
//   - revolute, continuous and prismatic joints move; fixed joints are folded into the next
//     moving joint's origin (those after the last one into T_last_F); N = 6 or 7 moving joints;
//   - origins are read as the file writes them (xyz, rpy) and turned into a rotation with the
//     firmware's rpy(): a chain loaded from a file equals the built-in one written the same way
//     bit for bit (urdfdom's own quaternion would come back with rounding);
//   - limits: lower/upper (continuous: none), velocity -> max_rate, effort -> torque limit;
//     <dynamics damping friction> and the masses rigidly attached to each moving joint's child
//     (links off the chain are not counted) -> the simulation's estimates;
//   - refused in one line naming the file and the element: a missing file, malformed XML, an
//     unknown link, no chain between the links, N outside 6..7, a mimic, floating or planar joint
//     in the chain, a zero axis, a revolute or prismatic joint without lower and upper limits, a
//     sensor or control link not fixed to the tip.
//
// Host code (liburdfdom and its tinyxml are the build machine's): bare-metal images compile a
// generated header instead (urdf_chain_header below; tools/ntrfc urdf2hpp).
#pragma once

#include <string>
#include <vector>

#include "ntrfc/arms.hpp"

namespace ntrfc::config {

struct UrdfChainSpec {
  std::string path;          ///< the URDF file
  std::string base_link;     ///< the chain's base {B}
  std::string tip_link;      ///< the flange {F}
  std::string sensor_link;   ///< the F/T sensor's frame {S} ("": the tip)
  std::string control_link;  ///< the control frame {M} ("": none; the tool then comes from elsewhere)
};

struct UrdfArm {
  ArmDescription arm;                    ///< name "urdf"; dof 6 or 7; what URDF does not say is left zero
  std::string robot_name;                ///< <robot name>
  std::vector<std::string> joint_names;  ///< the moving joints, base to tip
  bool has_control_frame = false;        ///< arm.tool_xyz/tool_rpy came from control_link
};

struct UrdfArmLoad {
  bool ok = false;
  std::string error;  ///< one line: "FILE: element: reason"
  UrdfArm value;
};

UrdfArmLoad load_urdf_arm(const UrdfChainSpec& spec);

/// A C++17 header with the chain as constexpr data (hexadecimal floating literals, in the build's scalar) and a
/// function `ChainModel<S, N> NAME_chain<S>()` in namespace ntrfc::urdf, plus the sensor and the
/// control frame on the flange, for builds without an XML parser. `source` is written into the
/// header's comment (the file it came from, as the user named it).
std::string urdf_chain_header(const UrdfArm& arm, const std::string& name, const std::string& source,
                              const UrdfChainSpec& spec);

}  // namespace ntrfc::config
