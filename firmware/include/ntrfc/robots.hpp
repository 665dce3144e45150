// Robot models as data (docs/robots.md gives sources and what is measured vs assumed).
#pragma once

#include "ntrfc/serial_chain.hpp"

namespace ntrfc {

namespace detail {
template <class Scalar>
constexpr Scalar deg(double d) {
  return static_cast<Scalar>(d * 3.14159265358979323846 / 180.0);
}
}  // namespace detail

/// PUMA 560, standard DH as in Corke's Robotics Toolbox (mdl_puma560), with its joint limits.
template <class Scalar>
ChainModel<Scalar, 6> puma560() {
  using detail::deg;
  const Scalar pi2 = static_cast<Scalar>(1.57079632679489661923);
  const std::array<DhRow<Scalar>, 6> dh = {{
      {Scalar(0), pi2, Scalar(0.672), Scalar(0)},
      {Scalar(0.4318), Scalar(0), Scalar(0), Scalar(0)},
      {Scalar(0.0203), -pi2, Scalar(0.15005), Scalar(0)},
      {Scalar(0), pi2, Scalar(0.4318), Scalar(0)},
      {Scalar(0), -pi2, Scalar(0), Scalar(0)},
      {Scalar(0), Scalar(0), Scalar(0), Scalar(0)},
  }};
  ChainModel<Scalar, 6> m = from_standard_dh<Scalar, 6>(dh);
  const double lim[6][2] = {{-160, 160}, {-45, 225}, {-225, 45}, {-110, 170}, {-100, 100}, {-266, 266}};
  for (int i = 0; i < 6; ++i) {
    m.joints[static_cast<size_t>(i)].lower = deg<Scalar>(lim[i][0]);
    m.joints[static_cast<size_t>(i)].upper = deg<Scalar>(lim[i][1]);
  }
  return m;
}

/// Franka Emika Panda (7 joints): its maker's modified-DH table and joint limits (Franka Control
/// Interface documentation, "Robot and interface specifications"; docs/robots.md), the flange
/// 0.107 m along joint 7's z. The same chain as board/robots/panda.urdf (UrdfArm.PandaFile...).
template <class Scalar>
ChainModel<Scalar, 7> panda() {
  const Scalar pi2 = static_cast<Scalar>(1.57079632679489661923);
  const std::array<DhRow<Scalar>, 7> mdh = {{
      {Scalar(0), Scalar(0), Scalar(0.333), Scalar(0)},
      {Scalar(0), -pi2, Scalar(0), Scalar(0)},
      {Scalar(0), pi2, Scalar(0.316), Scalar(0)},
      {Scalar(0.0825), pi2, Scalar(0), Scalar(0)},
      {Scalar(-0.0825), -pi2, Scalar(0.384), Scalar(0)},
      {Scalar(0), pi2, Scalar(0), Scalar(0)},
      {Scalar(0.088), pi2, Scalar(0), Scalar(0)},
  }};
  ChainModel<Scalar, 7> m = from_modified_dh<Scalar, 7>(mdh);
  m.T_last_F = {Mat3<Scalar>::Identity(), Vec3<Scalar>(Scalar(0), Scalar(0), Scalar(0.107))};
  const double lim[7][3] = {{-2.8973, 2.8973, 2.1750}, {-1.7628, 1.7628, 2.1750}, {-2.8973, 2.8973, 2.1750},
                            {-3.0718, -0.0698, 2.1750}, {-2.8973, 2.8973, 2.6100}, {-0.0175, 3.7525, 2.6100},
                            {-2.8973, 2.8973, 2.6100}};
  for (int i = 0; i < 7; ++i) {
    JointModel<Scalar>& j = m.joints[static_cast<size_t>(i)];
    j.lower = static_cast<Scalar>(lim[i][0]);
    j.upper = static_cast<Scalar>(lim[i][1]);
    j.max_rate = static_cast<Scalar>(lim[i][2]);
  }
  return m;
}

/// Merlin MR6500 as published in a public community robot description: joint origins and axes
/// measured by that community, not factory data. J1 and J5 limits are from that description; the
/// J2, J3, J4 and J6 limits are ours (docs/robots.md). Axes 4-6 meet in one point.
template <class Scalar>
ChainModel<Scalar, 6> merlin_mr6500() {
  ChainModel<Scalar, 6> m;
  const double xyz[6][3] = {{0, 0, 0.822325},       {0, -0.1778, 0.357907},       {0, -0.2032, -0.441452},
                            {-0.3556, 0.0762, 0}, {-0.082296, 0, -0.045846}, {-0.0889, 0, 0.045846}};
  const double axis[6][3] = {{0, 0, -1}, {0, -1, 0}, {0, -1, 0}, {-1, 0, 0}, {0, 0, -1}, {1, 0, 0}};
  const double lim[6][2] = {{-4.537856, 0.523599}, {-2.356194, 2.356194}, {-2.356194, 2.356194},
                            {-3.141593, 3.141593}, {-1.570796, 1.570796}, {-3.141593, 3.141593}};
  for (int i = 0; i < 6; ++i) {
    JointModel<Scalar>& j = m.joints[static_cast<size_t>(i)];
    j.origin.p = Vec3<Scalar>(static_cast<Scalar>(xyz[i][0]), static_cast<Scalar>(xyz[i][1]),
                              static_cast<Scalar>(xyz[i][2]));
    j.axis = Vec3<Scalar>(static_cast<Scalar>(axis[i][0]), static_cast<Scalar>(axis[i][1]),
                          static_cast<Scalar>(axis[i][2]));
    j.lower = static_cast<Scalar>(lim[i][0]);
    j.upper = static_cast<Scalar>(lim[i][1]);
  }
  return m;
}

}  // namespace ntrfc
