// Arms as data: one description per arm, chosen by name ("1p", "merlin_mr6500", "puma560"):
// its chain (joints in URDF form, limits and rates), the sensor's and the default tool's place
// on the flange, the servo scaling of its drives, a start pose, and the dynamics estimates the
// simulation needs. Boards and laboratories read an arm from here and nothing else; adding an arm
// is one entry in arms() (docs/architecture.md). Sources and what is measured versus assumed:
// docs/robots.md and docs/sim-6dof.md.
//
// No heap, no exceptions: the table is built once, on first use, in static storage. Bare-metal
// images that need only one chain call its model directly (robots.hpp) instead.
#pragma once

#include <array>
#include <cstring>
#include <initializer_list>

#include "ntrfc/rigid.hpp"
#include "ntrfc/robots.hpp"
#include "ntrfc/serial_chain.hpp"

namespace ntrfc {

inline constexpr int kMaxArmJoints = 7;
using ArmArray = std::array<double, kMaxArmJoints>;

struct ArmDescription {
  const char* name = "";
  const char* summary = "";
  int dof = 0;
  /// The joints [0, dof) in URDF form (origin, axis, type, limits, rate limits) and T_last_F.
  ChainModel<double, kMaxArmJoints> chain;
  Transform<double> T_F_S;  ///< the wrist sensor on the flange
  /// The default tool on the flange (the paper's L-shaped peg holder on the 6-dof arms): the tool
  /// point (m) and the tool's roll, pitch, yaw (rad) in the flange frame.
  std::array<double, 3> tool_xyz{}, tool_rpy{};
  ArmArray start_q{};       ///< a start pose clear of singularities and limits (rad or m)
  // The drives' scaling: encoder counts per motor turn, motor turns per joint turn (or per screw
  // turn), the screw's lead for a prismatic joint (m), the encoder's direction.
  ArmArray encoder_counts_per_rev{}, gear_ratio{}, screw_lead_m{};
  std::array<int, kMaxArmJoints> direction{};
  // The dynamics the simulation needs (estimates; docs/sim-6dof.md): link masses and capsule
  // radii, reflected rotor inertia J_m G^2, viscous friction B G^2, Coulomb friction, the
  // amplifiers' torque limits, and the firmware PD for torque mode.
  ArmArray link_mass_kg{}, link_radius_m{}, armature_kgm2{}, damping_Nms{}, friction_Nm{}, torque_limit_Nm{};
  ArmArray kP_Nm_per_rad{}, kD_Nms_per_rad{};

  Transform<double> T_F_T() const {
    return from_xyz_rpy<double>(Vec3<double>(tool_xyz[0], tool_xyz[1], tool_xyz[2]), Vec3<double>(tool_rpy[0], tool_rpy[1], tool_rpy[2]));
  }

  /// The chain in the controller's scalar and size (N must be the arm's dof).
  template <class S, int N>
  ChainModel<S, N> chain_as() const {
    ChainModel<S, N> m;
    for (int i = 0; i < N; ++i) {
      const JointModel<double>& j = chain.joints[static_cast<std::size_t>(i)];
      JointModel<S>& o = m.joints[static_cast<std::size_t>(i)];
      o.origin.R = j.origin.R.cast<S>();
      o.origin.p = j.origin.p.cast<S>();
      o.axis = j.axis.cast<S>();
      o.type = j.type;
      o.lower = static_cast<S>(j.lower);
      o.upper = static_cast<S>(j.upper);
      o.max_rate = static_cast<S>(j.max_rate);
    }
    m.T_last_F.R = chain.T_last_F.R.cast<S>();
    m.T_last_F.p = chain.T_last_F.p.cast<S>();
    return m;
  }
};

namespace detail {

template <int N>
void put_chain(ArmDescription& a, const ChainModel<double, N>& m) {
  a.dof = N;
  for (int i = 0; i < N; ++i) a.chain.joints[static_cast<std::size_t>(i)] = m.joints[static_cast<std::size_t>(i)];
  a.chain.T_last_F = m.T_last_F;
}

inline void fill(ArmArray& a, std::initializer_list<double> v) {
  std::size_t i = 0;
  for (double x : v) a[i++] = x;
}

/// The 6-dof arms' shared estimates: the PUMA 560's published dynamics (Armstrong, Khatib and
/// Burdick 1986, as in Corke's mdl_puma560: J_m G^2, B G^2 and Coulomb |T_c| G per joint, link
/// masses of links 2-6) and a 10 kg turret, the L-shaped holder, and our torque limits.
inline void puma_like_dynamics(ArmDescription& a) {
  fill(a.link_mass_kg, {10.0, 17.4, 4.8, 0.82, 0.34, 0.09});
  fill(a.link_radius_m, {0.09, 0.07, 0.05, 0.04, 0.03, 0.025});
  fill(a.armature_kgm2, {0.784, 2.325, 0.577, 0.191, 0.171, 0.194});
  fill(a.damping_Nms, {5.80, 9.50, 3.98, 0.412, 0.427, 0.216});
  fill(a.friction_Nm, {26.0, 10.6, 6.36, 1.07, 0.853, 0.555});
  fill(a.torque_limit_Nm, {150, 250, 150, 60, 60, 60});
  fill(a.kP_Nm_per_rad, {20000, 40000, 10000, 1500, 1500, 1500});
  fill(a.kD_Nms_per_rad, {400, 800, 200, 20, 20, 20});
  fill(a.encoder_counts_per_rev, {4096, 4096, 4096, 4096, 4096, 4096});
  fill(a.gear_ratio, {62.6111, 107.815, 53.7063, 76.0364, 71.923, 76.686});
  for (int i = 0; i < 6; ++i) a.direction[static_cast<std::size_t>(i)] = 1;
  // The paper's L-shaped peg holder: the tool point 0.2 m back and 0.08 m below the flange's
  // origin, turned half a turn about the flange's Z (the peg's axis is the tool's X).
  a.tool_xyz = {-0.2, 0, -0.08};
  a.tool_rpy = {0, 0, 3.14159265358979};
}

inline std::array<ArmDescription, 3> make_arms() {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  std::array<ArmDescription, 3> arms{};

  ArmDescription& p1 = arms[0];
  p1.name = "1p";
  p1.summary = "the paper's 1-dof 1P device: one prismatic joint along X";
  ChainModel<double, 1> one;
  one.joints[0].type = JointType::kPrismatic;
  one.joints[0].axis = Vec3<double>(1, 0, 0);
  one.joints[0].lower = -0.05;
  one.joints[0].upper = 0.30;
  one.joints[0].max_rate = 0.5;
  put_chain(p1, one);
  p1.encoder_counts_per_rev[0] = 4096;
  p1.gear_ratio[0] = 10;
  p1.screw_lead_m[0] = 0.005;
  p1.direction[0] = 1;
  p1.link_mass_kg[0] = 1.0;
  p1.kP_Nm_per_rad[0] = 500;
  p1.kD_Nms_per_rad[0] = 75;

  ArmDescription& merlin = arms[1];
  merlin.name = "merlin_mr6500";
  merlin.summary = "the Merlin MR6500 of the paper's section 4 (a community description; docs/robots.md)";
  put_chain(merlin, merlin_mr6500<double>());
  puma_like_dynamics(merlin);
  fill(merlin.start_q, {0, 0.174532925199, -0.174532925199, 0, 0.523598775598, 0});  // 0, 10, -10, 0, 30, 0 deg

  ArmDescription& puma = arms[2];
  puma.name = "puma560";
  puma.summary = "the PUMA 560, standard DH as in Corke's mdl_puma560";
  put_chain(puma, puma560<double>());
  puma_like_dynamics(puma);  // Corke gives link 1 no mass (it turns about the vertical): the turret's 10 kg
  // Corke's nominal pose qn (elbow up, wrist down) with q3 = -180 deg, inside the joint's range.
  fill(puma.start_q, {0, 45 * kDeg, -180 * kDeg, 0, 45 * kDeg, 0});

  // Joint-rate limits: 90 deg/s on the arm joints, 180 deg/s on the wrist (the labs' amplifiers;
  // the figures the 6-dof laboratory was measured with).
  for (ArmDescription* a : {&merlin, &puma})
    for (int i = 0; i < 6; ++i) a->chain.joints[static_cast<std::size_t>(i)].max_rate = i < 3 ? 1.5708 : 3.1416;
  return arms;
}

}  // namespace detail

/// Every arm, in registry order.
inline const std::array<ArmDescription, 3>& arms() {
  static const std::array<ArmDescription, 3> a = detail::make_arms();
  return a;
}

/// The arm of that name, or nullptr.
inline const ArmDescription* find_arm(const char* name) {
  for (const ArmDescription& a : arms())
    if (std::strcmp(a.name, name) == 0) return &a;
  return nullptr;
}

}  // namespace ntrfc
