// The linear analysis of the 1P in contact: the paper law (stability_1p.hpp) and both FMA laws
// (contact_stability.hpp), in one translation unit so that Eigen's eigensolvers and matrix
// exponential are compiled once.
#include "ntrfc/sim/stability_1p.hpp"
#include "ntrfc/sim/contact_stability.hpp"

#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

namespace ntrfc::sim {

CharPoly3 contact_char_poly(const Linear1PParams& p, double k_F) {
  return CharPoly3{
      p.m,
      p.c_A + p.c_E + p.kD - p.kD * p.c_E * k_F,
      p.k_E + p.kP - (p.kD * p.k_E + p.kP * p.c_E) * k_F,
      -p.kP * p.k_E * k_F,
  };
}

// Eigen's eigensolver and matrix exponential, instantiated once on dynamic-size matrices: each
// fixed size instantiates them again (this unit was the slowest compile of the host build).
std::vector<std::complex<double>> eigenvalues(const Eigen::MatrixXd& A) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
  return {ev.data(), ev.data() + ev.size()};
}

namespace {
Eigen::MatrixXd expm(const Eigen::MatrixXd& M) { return M.exp(); }
}  // namespace

std::array<std::complex<double>, 3> roots(const CharPoly3& c) {
  Eigen::Matrix3d companion = Eigen::Matrix3d::Zero();
  companion(0, 0) = -c.a2 / c.a3;
  companion(0, 1) = -c.a1 / c.a3;
  companion(0, 2) = -c.a0 / c.a3;
  companion(1, 0) = 1.0;
  companion(2, 1) = 1.0;
  const std::vector<std::complex<double>> ev = eigenvalues(companion);
  return {ev[0], ev[1], ev[2]};
}

RouthConditions routh_conditions(const Linear1PParams& p) {
  RouthConditions r{};
  const double kdce = p.kD * p.c_E;
  r.a2_kF_upper = kdce > 0 ? (p.kD + p.c_E + p.c_A) / kdce : std::numeric_limits<double>::infinity();
  // a2 a1 - a3 a0 expanded in k_F (Eq. 9).
  const double s = p.kD + p.c_E + p.c_A;
  const double w = p.kP * p.c_E + p.kD * p.k_E;
  r.qa = kdce * w;
  r.qb = p.m * p.kP * p.k_E - s * w - kdce * (p.kP + p.k_E);
  r.qc = s * (p.kP + p.k_E);
  return r;
}

RouthViolation routh_check(const Linear1PParams& p, double k_F) {
  const CharPoly3 c = contact_char_poly(p, k_F);
  if (!(c.a0 > 0)) return RouthViolation::kA0;
  if (!(c.a2 > 0)) return RouthViolation::kA2;
  if (!(c.a2 * c.a1 - c.a3 * c.a0 > 0)) return RouthViolation::kQuadratic;
  return RouthViolation::kNone;
}

std::vector<Interval> stable_kF_set(const Linear1PParams& p) {
  const double inf = std::numeric_limits<double>::infinity();
  const RouthConditions r = routh_conditions(p);
  // a0 > 0 and a2 > 0: k_F < min(0, a2_kF_upper) = 0 since a2_kF_upper > 0.
  const double hi = std::fmin(0.0, r.a2_kF_upper);
  // Quadratic > 0 on (-inf, 0): remove the interval between its real roots, if any.
  std::vector<Interval> out;
  if (r.qa > 0) {
    const double disc = r.qb * r.qb - 4 * r.qa * r.qc;
    if (disc <= 0) return {{-inf, hi}};
    const double sq = std::sqrt(disc);
    // Numerically stable pair of roots.
    const double q = -0.5 * (r.qb + std::copysign(sq, r.qb));
    double d = q / r.qa, e = r.qc / q;
    if (d > e) std::swap(d, e);
    if (d >= hi) return {{-inf, hi}};
    out.push_back({-inf, d});
    if (e < hi) out.push_back({e, hi});
    return out;
  }
  // qa == 0 (kD c_E = 0): linear condition qb k_F + qc > 0.
  if (r.qb == 0) return r.qc > 0 ? std::vector<Interval>{{-inf, hi}} : std::vector<Interval>{};
  const double root = -r.qc / r.qb;
  if (r.qb > 0) {  // k_F > root
    if (root >= hi) return {};
    return {{root, hi}};
  }
  return {{-inf, std::fmin(root, hi)}};  // k_F < root
}

std::string format_intervals(const std::vector<Interval>& set) {
  if (set.empty()) return "none";
  std::string s;
  char buf[96];
  for (size_t i = 0; i < set.size(); ++i) {
    const auto& iv = set[i];
    if (std::isinf(iv.lo)) {
      std::snprintf(buf, sizeof buf, "(-inf, %.6g)", iv.hi);
    } else {
      std::snprintf(buf, sizeof buf, "(%.6g, %.6g)", iv.lo, iv.hi);
    }
    if (i) s += " U ";
    s += buf;
  }
  return s;
}

Eigen::Matrix3d linear_contact_matrix(const Linear1PParams& p, double k_F) {
  // State z = (e_C, x, x') with e_C = L_C - L_0 and x = L_A - L_0, mass attached:
  //   e_C' = xdot_C - k_F f_M = xdot_C + k_F (k_E x + c_E x')
  //   m x'' = kP (e_C - x) + kD (e_C' - x') - (c_A + c_E) x' - k_E x
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  A(0, 1) = k_F * p.k_E;
  A(0, 2) = k_F * p.c_E;
  A(1, 2) = 1.0;
  A(2, 0) = p.kP / p.m;
  A(2, 1) = (-p.kP - p.k_E + p.kD * k_F * p.k_E) / p.m;
  A(2, 2) = (p.kD * k_F * p.c_E - p.kD - p.c_A - p.c_E) / p.m;
  return A;
}

std::vector<double> linear_contact_step(const Linear1PParams& p, double k_F, double rate,
                                        double dt_s, int n) {
  const Eigen::Matrix3d A = linear_contact_matrix(p, k_F);
  Eigen::Vector3d B(1.0, 0.0, p.kD / p.m);  // the input xdot_C enters e_C' and, through kD, x''
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M.topLeftCorner<3, 3>() = A;
  M.topRightCorner<3, 1>() = B;
  const Eigen::Matrix4d E = expm(M * dt_s);
  const Eigen::Matrix3d phi = E.topLeftCorner<3, 3>();
  const Eigen::Vector3d gamma = E.topRightCorner<3, 1>();
  std::vector<double> f(static_cast<size_t>(n));
  Eigen::Vector3d z = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    f[static_cast<size_t>(i)] = -(p.k_E * z(1) + p.c_E * z(2));
    z = phi * z + gamma * rate;
  }
  return f;
}

}  // namespace ntrfc::sim

namespace ntrfc::sim {

HeldMassSpring held_mass_spring(double m, double c, double k, double T_s) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  M(0, 1) = 1.0;
  M(1, 0) = -k / m;
  M(1, 1) = -c / m;
  M(1, 2) = 1.0 / m;
  const Eigen::Matrix3d E = expm(M * T_s);
  return {E.topLeftCorner<2, 2>(), E.topRightCorner<2, 1>()};
}

std::vector<double> free_motion_step_linear(const Linear1PParams& p, double step_m, double dt_s, int n) {
  // m g'' + (c_A + kD) g' + kP g = step; the output is L_A = (kP g + kD g') / 1 per unit of g's input.
  const HeldMassSpring h = held_mass_spring(p.m, p.c_A + p.kD, p.kP, dt_s);
  const Eigen::Matrix2d& phi = h.phi;
  const Eigen::Vector2d& gamma = h.gamma;
  std::vector<double> y(static_cast<size_t>(n));
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) {
    y[static_cast<size_t>(i)] = p.kP * g(0) + p.kD * g(1);
    g = phi * g + gamma * step_m;
  }
  return y;
}

}  // namespace ntrfc::sim

// --- both FMA laws (contact_stability.hpp) ---

namespace ntrfc::sim {

const char* to_string(LawBranch b) {
  switch (b) {
    case LawBranch::kPaper: return "paper";
    case LawBranch::kRate: return "rate";
    case LawBranch::kSpeed: return "speed";
  }
  return "?";
}

double steady_mu(const ShapedLawParams& s, double xdot_C) {
  const double u = std::fabs(xdot_C);
  return 1.0 + s.boost * u / (u + s.boost_rate);
}

double damping_ratio_kappa(const ShapedLawParams& s, double k_F, double mu, double k_E) {
  const double a = mu * std::fabs(k_F) * s.tau_d * k_E;
  if (s.gamma > 0) return a / s.gamma;
  return a > 0 ? std::numeric_limits<double>::infinity() : 0.0;
}

LinearLaw shaped_branch_at(const ShapedLawParams& s, double k_F, double xdot_C, double k_E) {
  LinearLaw l;
  l.k_F = k_F;
  l.mu = steady_mu(s, xdot_C);
  if (s.gamma <= 0) {  // no damping: the schedule alone
    l.branch = LawBranch::kRate;
    return l;
  }
  const double kappa = damping_ratio_kappa(s, k_F, l.mu, k_E);
  if (kappa < 1) {
    l.branch = LawBranch::kRate;
    l.tau_d = s.tau_d;
  } else {
    l.branch = LawBranch::kSpeed;
    l.gamma = s.gamma;
  }
  return l;
}

CharPoly3 contact_char_poly(const Linear1PParams& p, const LinearLaw& law) {
  const double K = law.mu * law.k_F;
  const double w = p.kD * p.k_E + p.kP * p.c_E;
  if (law.branch == LawBranch::kSpeed) {
    const double g = 1.0 + law.gamma;
    return CharPoly3{p.m, p.c_A + g * p.kD + p.c_E - K * p.kD * p.c_E, g * p.kP + p.k_E - K * w, -K * p.kP * p.k_E};
  }
  const double td = law.branch == LawBranch::kPaper ? 0.0 : law.tau_d;
  return CharPoly3{p.m - K * td * p.kD * p.c_E, p.c_A + p.kD + p.c_E - K * (p.kD * p.c_E + td * w),
                   p.kP + p.k_E - K * (w + td * p.kP * p.k_E), -K * p.kP * p.k_E};
}

namespace {

// The law's row: xdot_M as a function of (x, x', e_C) and of x'' (coefficient `acc`), for the
// continuous model. F_M = -(k_E x + c_E x'), F_M' = -(k_E x' + c_E x'').
struct LawRow {
  double x, v, e, acc;
};
LawRow law_row(const Linear1PParams& p, const LinearLaw& law) {
  const double K = law.mu * law.k_F;
  LawRow r{K * p.k_E, K * p.c_E, 0, 0};  // -K F_M
  if (law.branch == LawBranch::kRate) {
    r.v += K * law.tau_d * p.k_E;  // -K tau_d F_M'
    r.acc = K * law.tau_d * p.c_E;
  } else if (law.branch == LawBranch::kSpeed) {
    r.v -= law.gamma;
  }
  return r;
}

}  // namespace

Eigen::Matrix3d contact_state_matrix(const Linear1PParams& p, const LinearLaw& law) {
  // m x'' = kP (e_C - x) + kD (xdot_M - x') - (c_A + c_E) x' - k_E x, xdot_M = e_C' from law_row.
  const LawRow r = law_row(p, law);
  const double den = p.m - p.kD * r.acc;  // the algebraic loop through x''
  Eigen::Vector3d acc;                    // x'' = acc . (x, x', e_C)
  acc(0) = (-p.kP - p.k_E + p.kD * r.x) / den;
  acc(1) = (p.kD * r.v - p.kD - p.c_A - p.c_E) / den;
  acc(2) = p.kP / den;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  A(0, 1) = 1.0;
  A.row(1) = acc.transpose();
  A.row(2) = Eigen::RowVector3d(r.x, r.v, 0.0) + r.acc * acc.transpose();
  return A;
}

Eigen::Matrix4d sampled_contact_matrix(const Linear1PParams& p, const LinearLaw& law, double T) {
  // The plant (x, x') under the effort f held over T: exact.
  const HeldMassSpring h = held_mass_spring(p.m, p.c_A + p.c_E, p.k_E, T);
  const Eigen::Matrix2d& phi = h.phi;
  const Eigen::Vector2d& gam = h.gamma;
  // Rows over the state s = (x, x', e_C, F_prev).
  using Row = Eigen::RowVector4d;
  const Row F(-p.k_E, -p.c_E, 0, 0);
  const double K = law.mu * law.k_F;
  Row xdot_M = -K * F;
  if (law.branch == LawBranch::kRate) xdot_M -= K * (law.tau_d / T) * (F - Row(0, 0, 0, 1));
  if (law.branch == LawBranch::kSpeed) xdot_M -= law.gamma * Row(0, 1, 0, 0);
  const Row e_next = Row(0, 0, 1, 0) + T * xdot_M;
  const Row effort = p.kP * (e_next - Row(1, 0, 0, 0)) + p.kD * (xdot_M - Row(0, 1, 0, 0));
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  A.row(0) = phi(0, 0) * Row(1, 0, 0, 0) + phi(0, 1) * Row(0, 1, 0, 0) + gam(0) * effort;
  A.row(1) = phi(1, 0) * Row(1, 0, 0, 0) + phi(1, 1) * Row(0, 1, 0, 0) + gam(1) * effort;
  A.row(2) = e_next;
  A.row(3) = F;
  return A;
}

std::vector<double> char_poly(const Eigen::MatrixXd& A) {
  // Faddeev-LeVerrier: M_0 = 0, c_n = 1; M_k = A M_{k-1} + c_{n-k+1} I, c_{n-k} = -tr(A M_k)/k.
  const int n = static_cast<int>(A.rows());
  std::vector<double> c(static_cast<size_t>(n + 1), 0.0);
  c[0] = 1.0;
  Eigen::MatrixXd Mk = Eigen::MatrixXd::Zero(n, n);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  for (int k = 1; k <= n; ++k) {
    Mk = A * Mk + c[static_cast<size_t>(k - 1)] * I;
    c[static_cast<size_t>(k)] = -(A * Mk).trace() / k;
  }
  return c;
}

bool jury_stable(std::vector<double> c) {
  // Schur-Cohn recursion on p(z) = c0 z^n + ... + cn: stable iff |cn| < |c0| and the degree n-1
  // polynomial (c0 p(z) - cn p*(z)) / z is stable (p* the reversed polynomial).
  while (c.size() > 1) {
    const double a = c.front(), b = c.back();
    if (!(std::fabs(b) < std::fabs(a))) return false;
    const size_t n = c.size() - 1;
    std::vector<double> r(n);
    for (size_t i = 0; i < n; ++i) r[i] = a * c[i] - b * c[n - i];
    c = std::move(r);
  }
  return true;
}

ContactStability contact_stability(const Linear1PParams& p, const LinearLaw& law, double T) {
  ContactStability s;
  s.law = law;
  const CharPoly3 c = contact_char_poly(p, law);
  s.routh = c.a3 > 0 && c.a2 > 0 && c.a1 > 0 && c.a0 > 0 && c.a2 * c.a1 > c.a3 * c.a0;
  s.max_re_s = -std::numeric_limits<double>::infinity();
  for (const auto& r : roots(c)) s.max_re_s = std::fmax(s.max_re_s, r.real());
  const Eigen::Matrix4d A = sampled_contact_matrix(p, law, T);
  s.jury = jury_stable(char_poly(A));
  for (const std::complex<double>& z : eigenvalues(A)) s.max_abs_z = std::fmax(s.max_abs_z, std::abs(z));
  return s;
}

}  // namespace ntrfc::sim
