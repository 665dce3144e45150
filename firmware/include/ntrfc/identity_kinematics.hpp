// Kinematics of a device whose joints are its Cartesian axes (J = J^-1 = 1), such as the
// paper's 1-dof 1P device: one prismatic joint along X, L_A the total displacement.
//
// A kinematics policy, as used by NtrfcController, provides:
//   kCart, kJoints                                 sizes
//   bool joint_rates(theta_C, xdot_M, thetadot_C)  resolved rate thetadot_C = J_M^-1 xdot_M
//   F_M = wrench_to_control_frame(theta_A, F_S)    sensor wrench {S} -> wrench in {M}
// The 6-dof serial-chain policy (Jacobian, LU, damping near singularities) has the same shape.
#pragma once

#include "ntrfc/types.hpp"

namespace ntrfc {

template <class Scalar, int N>
struct IdentityKinematics {
  static constexpr int kCart = N;
  static constexpr int kJoints = N;

  /// thetadot_C = J^-1 xdot_M with J = 1. Always succeeds.
  bool joint_rates(const Joints<Scalar, N>& /*theta_C*/, const Cartesian<Scalar, N>& xdot_M,
                   Joints<Scalar, N>& thetadot_C) const {
    thetadot_C = xdot_M;
    return true;
  }

  /// {S} and {M} coincide: F_M = F_S.
  Cartesian<Scalar, N> wrench_to_control_frame(const Joints<Scalar, N>& /*theta_A*/,
                                               const Cartesian<Scalar, N>& F_S) const {
    return F_S;
  }
};

}  // namespace ntrfc
