// Rigid-body transforms, rotations and the wrench transform (Craig, Introduction to Robotics).
//
// Naming: T_A_B is the pose of frame {B} in frame {A}: a point p_B in {B} is p_A = T_A_B * p_B,
// with R_A_B its rotation and p_A_B the position of {B}'s origin in {A}.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()

#include "ntrfc/sincos.hpp"
#include "ntrfc/types.hpp"

namespace ntrfc {

template <class Scalar>
using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
template <class Scalar>
using Mat3 = Eigen::Matrix<Scalar, 3, 3>;
template <class Scalar>
using Wrench = Vec<Scalar, 6>;  ///< (f, m): force N, moment N m
template <class Scalar>
using Twist = Vec<Scalar, 6>;   ///< (v, omega): m/s, rad/s

template <class Scalar>
struct Transform {
  Mat3<Scalar> R = Mat3<Scalar>::Identity();
  Vec3<Scalar> p = Vec3<Scalar>::Zero();

  Transform operator*(const Transform& b) const { return {R * b.R, R * b.p + p}; }
  Vec3<Scalar> operator*(const Vec3<Scalar>& x) const { return R * x + p; }
  Transform inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
  static Transform identity() { return {}; }
};

/// Rotation about a unit axis by an angle (Rodrigues).
template <class Scalar>
Mat3<Scalar> axis_angle(const Vec3<Scalar>& axis, Scalar angle_rad) {
  Scalar s, c;
  sincos(angle_rad, s, c);
  const Scalar v = Scalar(1) - c;
  const Scalar x = axis(0), y = axis(1), z = axis(2);
  Mat3<Scalar> R;
  R << c + x * x * v, x * y * v - z * s, x * z * v + y * s,  //
      y * x * v + z * s, c + y * y * v, y * z * v - x * s,   //
      z * x * v - y * s, z * y * v + x * s, c + z * z * v;
  return R;
}

/// URDF roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll) (rotations about the fixed axes x, y, z).
template <class Scalar>
Mat3<Scalar> rpy(Scalar roll, Scalar pitch, Scalar yaw) {
  const Vec3<Scalar> ex(Scalar(1), Scalar(0), Scalar(0)), ey(Scalar(0), Scalar(1), Scalar(0)),
      ez(Scalar(0), Scalar(0), Scalar(1));
  return axis_angle(ez, yaw) * axis_angle(ey, pitch) * axis_angle(ex, roll);
}

template <class Scalar>
Transform<Scalar> from_xyz_rpy(const Vec3<Scalar>& xyz, const Vec3<Scalar>& rpy_rad) {
  return {rpy(rpy_rad(0), rpy_rad(1), rpy_rad(2)), xyz};
}

template <class Scalar>
Mat3<Scalar> skew(const Vec3<Scalar>& v) {
  Mat3<Scalar> S;
  S << Scalar(0), -v(2), v(1), v(2), Scalar(0), -v(0), -v(1), v(0), Scalar(0);
  return S;
}

/// Rigid-body wrench transform (Craig Eq. 5.105): a wrench F_B = (f_B, m_B) measured in {B} at
/// {B}'s origin, expressed in {A} at {A}'s origin:
///   f_A = R_A_B f_B,   m_A = R_A_B m_B + p_A_B x (R_A_B f_B)
template <class Scalar>
Wrench<Scalar> transform_wrench(const Transform<Scalar>& T_A_B, const Wrench<Scalar>& F_B) {
  Wrench<Scalar> F_A;
  const Vec3<Scalar> f = T_A_B.R * F_B.template head<3>();
  F_A.template head<3>() = f;
  F_A.template tail<3>() = T_A_B.R * F_B.template tail<3>() + T_A_B.p.cross(f);
  return F_A;
}

}  // namespace ntrfc
