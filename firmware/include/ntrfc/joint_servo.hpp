// Joint PD servo G_C = kP + kD s (paper Eq. 2), for plants where the firmware closes the
// joint loop and sends an effort (force for a prismatic joint, torque for a revolute one).
//
//   effort = kP (theta_C - theta_A) + kD (thetadot_C - thetadot_A)
//
// The derivative acts on the error, as in the paper's T(s) = (kD s + kP)/(m s^2 + (c_A+kD) s + kP):
// thetadot_C is the resolved-rate output (known exactly, no differentiation), thetadot_A the
// measured joint rate.
#pragma once

#include "ntrfc/types.hpp"

namespace ntrfc {

template <class Scalar, int NJoint>
struct JointPdGains {
  Joints<Scalar, NJoint> kP = Joints<Scalar, NJoint>::Zero();  ///< N/m or N m/rad
  Joints<Scalar, NJoint> kD = Joints<Scalar, NJoint>::Zero();  ///< N s/m or N m s/rad

  bool valid() const {
    if (!all_finite(kP) || !all_finite(kD)) return false;
    for (int i = 0; i < NJoint; ++i) {
      if (kP(i) < Scalar(0) || kD(i) < Scalar(0)) return false;
    }
    return true;
  }
};

template <class Scalar, int NJoint>
Joints<Scalar, NJoint> joint_pd_effort(const JointPdGains<Scalar, NJoint>& g,
                                       const Joints<Scalar, NJoint>& theta_C,
                                       const Joints<Scalar, NJoint>& thetadot_C,
                                       const Joints<Scalar, NJoint>& theta_A,
                                       const Joints<Scalar, NJoint>& thetadot_A) {
  return g.kP.cwiseProduct(theta_C - theta_A) + g.kD.cwiseProduct(thetadot_C - thetadot_A);
}

}  // namespace ntrfc
