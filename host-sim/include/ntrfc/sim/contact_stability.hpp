// Stability of the 1P in contact for either FMA law, continuous and at the control rate.
//
// The laws (firmware/include/ntrfc/ntrfc_law.hpp), linearised about steady contact (the mass
// attached to the environment, F_M = -(k_E x + c_E x'), e = 0 there, so the contact gain
// schedule is the constant mu_ss = 1 + beta |xdot_C| / (|xdot_C| + v_0)):
//   paper                  xdot_M = -k_F F_M                                (Eq. 6, Eq. 9)
//   shaped, rate branch    xdot_M = -mu k_F (F_M + tau_d F_M')               (|a| < gamma |x'|)
//   shaped, speed branch   xdot_M = -mu k_F F_M - gamma x'                   (the cap binds)
// The shaped law's damping a = mu k_F tau_d F_M' is clamped at gamma |x'|; with F_M' close to
// -k_E x' the rate branch holds where kappa = mu |k_F| tau_d k_E / gamma < 1, the speed branch
// above. Each branch is a cubic in s (docs/contact-transients.md derives them):
//   rate:   a3 = m - K tau_d kD c_E
//           a2 = c_A + kD + c_E - K (kD c_E + tau_d (kD k_E + kP c_E))
//           a1 = kP + k_E - K (kD k_E + kP c_E + tau_d kP k_E)
//           a0 = -K kP k_E                                        (K = mu k_F)
//   speed:  a3 = m,  a2 = c_A + (1 + gamma) kD + c_E - K kD c_E
//           a1 = (1 + gamma) kP + k_E - K (kD k_E + kP c_E),  a0 = -K kP k_E
// and the paper law is the rate branch with mu = 1, tau_d = 0. Continuous verdict: Routh-Hurwitz
// on the cubic (a3 > 0: all a_i > 0 and a2 a1 > a3 a0), checked against the cubic's roots.
// Discrete verdict: the sampled loop as the board runs it (the plant held over each period T,
// the force read at the tick, L_C integrated and the PD effort applied at once; state x, x',
// L_C and last tick's force), its characteristic polynomial from the matrix (Faddeev-LeVerrier)
// judged by the Jury (Schur-Cohn) test, checked against the matrix's eigenvalues.
// (Implemented in host-sim/src/stability_1p.cpp, with the paper law's analysis: one translation unit
// for Eigen's eigensolvers.)
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ntrfc/ntrfc_law.hpp"
#include "ntrfc/sim/stability_1p.hpp"

namespace ntrfc::sim {

enum class LawBranch { kPaper, kRate, kSpeed };
const char* to_string(LawBranch b);

/// A law linearised about steady contact.
struct LinearLaw {
  LawBranch branch = LawBranch::kPaper;
  double k_F = 0;    ///< m/(N s)
  double mu = 1;     ///< contact gain schedule at steady contact
  double tau_d = 0;  ///< s (rate branch)
  double gamma = 0;  ///< speed branch
};

/// The shaped law's parameters as the 1P scenario states them.
struct ShapedLawParams {
  double boost = 0, boost_rate = 0.01, tau_d = 0, gamma = 0;
};
/// mu at steady contact under the operator rate xdot_C.
double steady_mu(const ShapedLawParams& s, double xdot_C);
/// kappa = mu |k_F| tau_d k_E / gamma: below 1 the rate branch holds, above it the speed branch
/// (+inf when gamma = 0 and tau_d > 0: no damping at all, reported as the rate branch with tau_d = 0).
double damping_ratio_kappa(const ShapedLawParams& s, double k_F, double mu, double k_E);
/// The branch that holds at k_E, linearised.
LinearLaw shaped_branch_at(const ShapedLawParams& s, double k_F, double xdot_C, double k_E);

/// The continuous cubic of a linearised law in contact.
CharPoly3 contact_char_poly(const Linear1PParams& p, const LinearLaw& law);
/// The continuous state matrix (x, x', L_C - L_0) of the same loop, derived independently of the
/// cubic (the rate branch's algebraic loop through F_M' solved for x''): its eigenvalues are the
/// cubic's roots.
Eigen::Matrix3d contact_state_matrix(const Linear1PParams& p, const LinearLaw& law);
/// The sampled loop at period T_s: state (x, x', L_C - L_0, F_M of the last tick).
Eigen::Matrix4d sampled_contact_matrix(const Linear1PParams& p, const LinearLaw& law, double T_s);

/// Characteristic polynomial det(zI - A), monic, highest power first (Faddeev-LeVerrier).
std::vector<double> char_poly(const Eigen::MatrixXd& A);
/// Jury / Schur-Cohn: every root of `c` (highest power first) strictly inside the unit circle.
bool jury_stable(std::vector<double> c);

struct ContactStability {
  LinearLaw law;
  bool routh = false;        ///< continuous: Routh-Hurwitz on the cubic
  double max_re_s = 0;       ///< continuous: the largest real part of the cubic's roots
  bool jury = false;         ///< discrete: Jury on the sampled loop's polynomial
  double max_abs_z = 0;      ///< discrete: the largest |eigenvalue| of the sampled loop
  bool continuous_agrees() const { return routh == (max_re_s < 0); }
  bool discrete_agrees() const { return jury == (max_abs_z < 1); }
  bool stable() const { return routh && jury; }
};
ContactStability contact_stability(const Linear1PParams& p, const LinearLaw& law, double T_s);

}  // namespace ntrfc::sim
