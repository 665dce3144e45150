// A serial chain of N joints (revolute or prismatic), N a compile-time constant.
//
// One representation, as in URDF: each joint is a fixed transform from its parent frame
// (origin xyz, rpy) followed by a motion about / along a unit axis of the joint frame:
//
//   T_B_F(q) = Π_i [ origin_i · motion_i(q_i) ] · T_last_F
//
// where {B} is the base, {F} the flange and T_last_F a fixed transform after the last joint.
// Standard and modified DH tables are converted to this form (from_standard_dh,
// from_modified_dh); nothing else in the firmware knows about DH.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "ntrfc/rigid.hpp"
#include "ntrfc/sincos.hpp"

namespace ntrfc {

enum class JointType : std::uint8_t { kRevolute = 0, kPrismatic };

template <class Scalar>
struct JointModel {
  Transform<Scalar> origin;  ///< T_parent_joint at q = 0
  Vec3<Scalar> axis = Vec3<Scalar>(Scalar(0), Scalar(0), Scalar(1));  ///< unit, in the joint frame
  JointType type = JointType::kRevolute;
  Scalar lower = -std::numeric_limits<Scalar>::max();  ///< rad or m
  Scalar upper = std::numeric_limits<Scalar>::max();
  Scalar max_rate = std::numeric_limits<Scalar>::max();  ///< rad/s or m/s
};

template <class Scalar, int N>
struct ChainModel {
  std::array<JointModel<Scalar>, N> joints{};
  Transform<Scalar> T_last_F;  ///< last joint frame -> flange
};

/// One row of a DH table. For a revolute joint `theta` is the offset added to q; for a
/// prismatic joint `d` is.
template <class Scalar>
struct DhRow {
  Scalar a, alpha, d, theta;
  JointType type = JointType::kRevolute;
};

namespace detail {
template <class Scalar>
Transform<Scalar> rot_x(Scalar a) {
  return {axis_angle(Vec3<Scalar>(Scalar(1), Scalar(0), Scalar(0)), a), Vec3<Scalar>::Zero()};
}
template <class Scalar>
Transform<Scalar> rot_z(Scalar a) {
  return {axis_angle(Vec3<Scalar>(Scalar(0), Scalar(0), Scalar(1)), a), Vec3<Scalar>::Zero()};
}
template <class Scalar>
Transform<Scalar> trans(Scalar x, Scalar y, Scalar z) {
  return {Mat3<Scalar>::Identity(), Vec3<Scalar>(x, y, z)};
}
}  // namespace detail

/// Standard DH (Denavit-Hartenberg, as Corke): link i is Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
/// Rz and Tz commute, so joint i's origin is Tx(a_{i-1}) Rx(alpha_{i-1}) Tz(d_i) Rz(theta_i) with
/// its axis z, and Tx(a_N) Rx(alpha_N) becomes T_last_F.
template <class Scalar, int N>
ChainModel<Scalar, N> from_standard_dh(const std::array<DhRow<Scalar>, N>& dh) {
  using namespace detail;
  ChainModel<Scalar, N> m;
  Transform<Scalar> prev;  // Tx(a_{i-1}) Rx(alpha_{i-1})
  for (int i = 0; i < N; ++i) {
    const DhRow<Scalar>& r = dh[static_cast<size_t>(i)];
    JointModel<Scalar>& j = m.joints[static_cast<size_t>(i)];
    j.type = r.type;
    j.origin = prev * trans(Scalar(0), Scalar(0), r.d) * rot_z(r.theta);
    prev = trans(r.a, Scalar(0), Scalar(0)) * rot_x(r.alpha);
  }
  m.T_last_F = prev;
  return m;
}

/// Modified DH (Craig): link i is Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i); row i holds
/// (a_{i-1}, alpha_{i-1}, d_i, theta_i). Joint i's origin is Rx(alpha_{i-1}) Tx(a_{i-1}) Tz(d_i)
/// Rz(theta_i), axis z; the flange is the last joint frame.
template <class Scalar, int N>
ChainModel<Scalar, N> from_modified_dh(const std::array<DhRow<Scalar>, N>& dh) {
  using namespace detail;
  ChainModel<Scalar, N> m;
  for (int i = 0; i < N; ++i) {
    const DhRow<Scalar>& r = dh[static_cast<size_t>(i)];
    JointModel<Scalar>& j = m.joints[static_cast<size_t>(i)];
    j.type = r.type;
    j.origin = rot_x(r.alpha) * trans(r.a, Scalar(0), Scalar(0)) * trans(Scalar(0), Scalar(0), r.d) *
               rot_z(r.theta);
  }
  return m;
}

template <class Scalar>
Transform<Scalar> joint_motion(const JointModel<Scalar>& j, Scalar q) {
  if (j.type == JointType::kPrismatic) return {Mat3<Scalar>::Identity(), j.axis * q};
  return {axis_angle(j.axis, q), Vec3<Scalar>::Zero()};
}

/// Pose of the flange in the base frame, T_B_F(q).
template <class Scalar, int N>
Transform<Scalar> forward_kinematics(const ChainModel<Scalar, N>& m, const Joints<Scalar, N>& q) {
  Transform<Scalar> T;
  for (int i = 0; i < N; ++i) {
    const JointModel<Scalar>& j = m.joints[static_cast<size_t>(i)];
    T = T * j.origin * joint_motion(j, q(i));
  }
  return T * m.T_last_F;
}

template <class Scalar, int N>
using Jacobian = Eigen::Matrix<Scalar, 6, N>;

/// A chain prepared for the control tick: per joint, what its origin and motion need, decided
/// once (whether the origin rotates, whether the axis is a principal one) instead of every tick.
template <class Scalar>
struct JointStep {
  Mat3<Scalar> R_origin;
  Vec3<Scalar> p_origin;
  Vec3<Scalar> axis;
  bool origin_rotates = true;
  int principal = -1;    ///< 0, 1, 2 for an axis +-x, +-y, +-z; -1 otherwise
  Scalar sign = Scalar(1);  ///< of the principal axis
  JointType type = JointType::kRevolute;
};

template <class Scalar, int N>
struct CompiledChain {
  std::array<JointStep<Scalar>, N> steps{};
  Transform<Scalar> T_last_F;
};

template <class Scalar, int N>
CompiledChain<Scalar, N> compile(const ChainModel<Scalar, N>& m) {
  CompiledChain<Scalar, N> c;
  for (int i = 0; i < N; ++i) {
    const JointModel<Scalar>& j = m.joints[static_cast<size_t>(i)];
    JointStep<Scalar>& st = c.steps[static_cast<size_t>(i)];
    st.R_origin = j.origin.R;
    st.p_origin = j.origin.p;
    st.axis = j.axis;
    st.type = j.type;
    st.origin_rotates = !(j.origin.R == Mat3<Scalar>::Identity());
    for (int k = 0; k < 3; ++k) {
      const int a = (k + 1) % 3, b = (k + 2) % 3;
      if (j.axis(a) == Scalar(0) && j.axis(b) == Scalar(0) && (j.axis(k) == Scalar(1) || j.axis(k) == Scalar(-1))) {
        st.principal = k;
        st.sign = j.axis(k);
      }
    }
  }
  c.T_last_F = m.T_last_F;
  return c;
}

/// Geometric Jacobian of a frame {E} rigidly attached to the flange (T_F_E), with its reference
/// point at the origin of {E}, expressed in the base frame {B}: twist_B@E = J_B q'. Also returns
/// T_B_E. Rows: (v, omega).
template <class Scalar, int N>
Transform<Scalar> jacobian_base(const CompiledChain<Scalar, N>& m, const Joints<Scalar, N>& q,
                                const Transform<Scalar>& T_F_E, Jacobian<Scalar, N>& J_B) {
  std::array<Vec3<Scalar>, N> z, o;
  Mat3<Scalar> R = Mat3<Scalar>::Identity();
  Vec3<Scalar> p = Vec3<Scalar>::Zero();
  for (int i = 0; i < N; ++i) {
    const JointStep<Scalar>& j = m.steps[static_cast<size_t>(i)];
    p.noalias() += R * j.p_origin;
    if (j.origin_rotates) R = (R * j.R_origin).eval();
    const Vec3<Scalar> zi = j.principal >= 0 ? Vec3<Scalar>(R.col(j.principal) * j.sign) : Vec3<Scalar>(R * j.axis);
    z[static_cast<size_t>(i)] = zi;
    o[static_cast<size_t>(i)] = p;
    if (j.type == JointType::kPrismatic) {
      p += zi * q(i);
    } else if (j.principal >= 0) {
      // Rotation about a principal axis k mixes only the other two columns.
      Scalar sn, cs;
      sincos(q(i), sn, cs);
      sn *= j.sign;
      const int a = (j.principal + 1) % 3, b = (j.principal + 2) % 3;
      const Vec3<Scalar> ca = R.col(a), cb = R.col(b);
      R.col(a) = cs * ca + sn * cb;
      R.col(b) = cs * cb - sn * ca;
    } else {
      R = (R * axis_angle(j.axis, q(i))).eval();
    }
  }
  const Transform<Scalar> T_B_E = Transform<Scalar>{R, p} * m.T_last_F * T_F_E;
  for (int i = 0; i < N; ++i) {
    const Vec3<Scalar>& zi = z[static_cast<size_t>(i)];
    if (m.steps[static_cast<size_t>(i)].type == JointType::kPrismatic) {
      J_B.col(i) << zi, Vec3<Scalar>::Zero();
    } else {
      J_B.col(i) << zi.cross(T_B_E.p - o[static_cast<size_t>(i)]), zi;
    }
  }
  return T_B_E;
}

/// The same from the model (compiles it first): for tests and one-off use, not the tick.
template <class Scalar, int N>
Transform<Scalar> jacobian_base(const ChainModel<Scalar, N>& m, const Joints<Scalar, N>& q,
                                const Transform<Scalar>& T_F_E, Jacobian<Scalar, N>& J_B) {
  return jacobian_base<Scalar, N>(compile<Scalar, N>(m), q, T_F_E, J_B);
}

/// Re-expresses a Jacobian (or twist) from {B} to a frame with rotation R_B_X, same reference point.
template <class Scalar, int N>
Jacobian<Scalar, N> rotate_jacobian(const Mat3<Scalar>& R_B_X, const Jacobian<Scalar, N>& J_B) {
  Jacobian<Scalar, N> J_X;
  for (int c = 0; c < N; ++c) {
    J_X.col(c).template head<3>().noalias() = R_B_X.transpose() * J_B.col(c).template head<3>();
    J_X.col(c).template tail<3>().noalias() = R_B_X.transpose() * J_B.col(c).template tail<3>();
  }
  return J_X;
}

}  // namespace ntrfc
