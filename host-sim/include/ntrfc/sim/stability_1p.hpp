// Linear analysis of the 1P device in contact under NTRFC (paper Sec. 3.2, Eqs. 6 and 9).
//
// With the mass attached to the environment, the contact force responds to the operator's
// rate through T(s) = -[kD c_E s^2 + (kD k_E + kP c_E) s + kP k_E] / (a3 s^3 + a2 s^2 + a1 s + a0):
//   a3 = m
//   a2 = c_A + c_E + kD - kD c_E k_F
//   a1 = k_E + kP - (kD k_E + kP c_E) k_F
//   a0 = -kP k_E k_F
// Routh-Hurwitz (a3 > 0): a2 > 0, a2 a1 - a3 a0 > 0, a0 > 0. The middle condition is the
// quadratic qa k_F^2 + qb k_F + qc > 0 of Eq. 9.
#pragma once

#include <array>
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ntrfc::sim {

struct Linear1PParams {
  double m, c_A, k_E, c_E, kP, kD;
};

struct CharPoly3 {
  double a3, a2, a1, a0;
};

CharPoly3 contact_char_poly(const Linear1PParams& p, double k_F);

/// The closed-loop poles: roots of the characteristic polynomial (companion-matrix eigenvalues).
std::array<std::complex<double>, 3> roots(const CharPoly3& c);

/// The eigenvalues of a square matrix (Eigen's EigenSolver, compiled once for every size here).
std::vector<std::complex<double>> eigenvalues(const Eigen::MatrixXd& A);

/// Which Routh-Hurwitz condition a k_F violates.
enum class RouthViolation { kNone, kA0, kA2, kQuadratic };

/// The Routh-Hurwitz conditions in closed form (Eq. 9, with the erratum: a0 = -kP k_E k_F).
struct RouthConditions {
  double a2_kF_upper;  ///< a2 > 0  <=>  k_F < (kD + c_E + c_A)/(kD c_E)  (+inf if kD c_E = 0)
  double qa, qb, qc;   ///< a2 a1 - a3 a0 = qa k_F^2 + qb k_F + qc
};
RouthConditions routh_conditions(const Linear1PParams& p);
RouthViolation routh_check(const Linear1PParams& p, double k_F);

/// An open interval (lo, hi); lo may be -inf, hi may be 0.
struct Interval {
  double lo, hi;
};
/// The set of k_F for which the closed loop is stable, in closed form: a union of open
/// intervals, ascending.
std::vector<Interval> stable_kF_set(const Linear1PParams& p);
std::string format_intervals(const std::vector<Interval>& set);

/// The contact-force step response of the linear model (Eq. 6) to xdot_C = rate (a step at
/// t = 0, mass attached at rest at x = 0), sampled every dt_s for n samples: exact
/// discretisation of the third-order state-space form, independent of the firmware code.
/// The state-space matrix is also returned, to cross-check its eigenvalues against roots().
std::vector<double> linear_contact_step(const Linear1PParams& p, double k_F, double rate,
                                        double dt_s, int n);
Eigen::Matrix3d linear_contact_matrix(const Linear1PParams& p, double k_F);

}  // namespace ntrfc::sim

namespace ntrfc::sim {

/// m y'' + c y' + k y = u with u held over T (zero-order hold), exact: (y, y')+ = phi (y, y') + gamma u.
struct HeldMassSpring {
  Eigen::Matrix2d phi;
  Eigen::Vector2d gamma;
};
HeldMassSpring held_mass_spring(double m, double c, double k, double T_s);

/// Free-motion response of L_A to a step of L_C (paper Eq. 3, T(s) = (kD s + kP)/(m s^2 +
/// (c_A + kD) s + kP)), exact discretisation, sampled every dt_s for n samples.
std::vector<double> free_motion_step_linear(const Linear1PParams& p, double step_m, double dt_s, int n);

}  // namespace ntrfc::sim
