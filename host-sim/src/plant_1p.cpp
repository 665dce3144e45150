#include "ntrfc/sim/plant_1p.hpp"

#include <cmath>

namespace ntrfc::sim {
namespace {

// exp(A) by scaling and squaring: A / 2^s with its 1-norm at most 1/2, the Taylor series to
// order 18 (truncation below 1e-22), squared s times. Fixed 3x3 and no heap, so that the
// plant builds for bare metal too (the R5 plant core); Eigen's MatrixFunctions can reach malloc.
Eigen::Matrix3d expm(const Eigen::Matrix3d& A) {
  const double norm = A.cwiseAbs().colwise().sum().maxCoeff();
  int s = 0;
  double scale = 1.0;
  for (; norm * scale > 0.5 && s < 64; ++s) scale *= 0.5;
  const Eigen::Matrix3d X = A * scale;
  Eigen::Matrix3d term = Eigen::Matrix3d::Identity(), sum = Eigen::Matrix3d::Identity();
  for (int k = 1; k <= 18; ++k) {
    term = (term * X) / static_cast<double>(k);
    sum += term;
  }
  for (int i = 0; i < s; ++i) sum = (sum * sum).eval();
  return sum;
}

// The plant in one regime is z' = A z + e2 u with z = (L_A, L_A') and u an acceleration.
// exp([[A, e2], [0, 0]] h) = [[Phi, gamma], [0, 1]]: the exact zero-order-hold transition.
void transition(const Plant1PParams& p, bool contact, double h, Eigen::Matrix2d& phi,
                Eigen::Vector2d& gamma) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  M(0, 1) = 1.0;
  M(1, 1) = -(p.c_A + (contact ? p.c_E : 0.0)) / p.m;
  M(1, 0) = contact ? -p.k_E / p.m : 0.0;
  M(1, 2) = 1.0;
  const Eigen::Matrix3d E = expm(M * h);
  phi = E.topLeftCorner<2, 2>();
  gamma = E.topRightCorner<2, 1>();
}

}  // namespace

Plant1P::Plant1P(const Plant1PParams& p, double step_s) : p_(p), step_s_(step_s) {
  for (int r = 0; r < 2; ++r) transition(p_, r == 1, step_s_, phi_[r], gamma_[r]);
}

void Plant1P::set_state(double L_A_m, double Ldot_A_mps) {
  z_ << L_A_m, Ldot_A_mps;
  contact_ = contact_condition(z_);
  if (contact_ && p_.contact == ContactModel::kAttached) attached_ = true;
}

bool Plant1P::contact_condition(const State& z) const {
  const double x = z(0) - p_.L_0;
  if (p_.contact == ContactModel::kAttached) return attached_ || x > 0.0;
  return x > 0.0 && p_.k_E * x + p_.c_E * z(1) > 0.0;
}

double Plant1P::force_at(const State& z, bool contact) const {
  if (!contact) return 0.0;
  const double x = z(0) - p_.L_0;
  return -(p_.k_E * x + p_.c_E * z(1));
}

double Plant1P::contact_force() const {
  const double f = force_at(z_, contact_);
  // A wall only pushes; at a regime boundary the linear law can read a hair above zero.
  return p_.contact == ContactModel::kUnilateral ? std::fmin(f, 0.0) : f;
}

Plant1P::State Plant1P::exact_flow(const State& z, double f_A, double h, bool contact) const {
  const double u = (f_A + (contact ? p_.k_E * p_.L_0 : 0.0)) / p_.m;
  const int r = contact ? 1 : 0;
  if (h == step_s_) return phi_[r] * z + gamma_[r] * u;
  Eigen::Matrix2d phi;
  Eigen::Vector2d gamma;
  transition(p_, contact, h, phi, gamma);
  return phi * z + gamma * u;
}

void Plant1P::advance_exact(double f_A, double h) {
  // At most a few regime changes per step; each is located to ~1e-12 of the step by bisection.
  constexpr int kMaxSwitchesPerStep = 4;
  constexpr int kBisections = 40;
  for (int sw = 0; sw <= kMaxSwitchesPerStep && h > 0.0; ++sw) {
    const State end = exact_flow(z_, f_A, h, contact_);
    if (contact_condition(end) == contact_ || sw == kMaxSwitchesPerStep) {
      z_ = end;
      return;
    }
    double lo = 0.0, hi = h;  // the regime flips somewhere in (lo, hi]
    for (int i = 0; i < kBisections; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (contact_condition(exact_flow(z_, f_A, mid, contact_)) == contact_) lo = mid; else hi = mid;
    }
    z_ = exact_flow(z_, f_A, hi, contact_);
    if (contact_) ++separations_;
    contact_ = !contact_;
    if (contact_ && p_.contact == ContactModel::kAttached) attached_ = true;
    h -= hi;
  }
}

Plant1P::State Plant1P::rk4_step(const State& z, double f_A, double h) const {
  auto deriv = [&](const State& s) {
    const bool c = contact_condition(s);
    State d;
    d(0) = s(1);
    d(1) = (f_A + force_at(s, c) - p_.c_A * s(1)) / p_.m;
    return d;
  };
  const State k1 = deriv(z);
  const State k2 = deriv(z + 0.5 * h * k1);
  const State k3 = deriv(z + 0.5 * h * k2);
  const State k4 = deriv(z + h * k3);
  return z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

void Plant1P::advance(double f_A_N, double dt_s) {
  // Whole integration steps, the last one shortened so the plant lands exactly on dt_s.
  const double eps = 1e-9 * step_s_;
  long whole = static_cast<long>((dt_s + eps) / step_s_);
  double rest = dt_s - static_cast<double>(whole) * step_s_;
  if (rest < eps) rest = 0.0;
  if (p_.integrator == Integrator::kExact) {
    // Fast path: the precomputed one-step transition of the current regime; a step that ends
    // in the other regime is redone with the event located (advance_exact).
    const double u[2] = {f_A_N / p_.m, (f_A_N + p_.k_E * p_.L_0) / p_.m};
    for (long i = 0; i < whole; ++i) {
      const int r = contact_ ? 1 : 0;
      const State end = phi_[r] * z_ + gamma_[r] * u[r];
      if (contact_condition(end) == contact_) {
        z_ = end;
      } else {
        advance_exact(f_A_N, step_s_);
      }
    }
    if (rest > 0.0) advance_exact(f_A_N, rest);
    return;
  }
  for (long i = 0; i <= whole; ++i) {
    const double h = i < whole ? step_s_ : rest;
    if (h <= 0.0) continue;
    z_ = rk4_step(z_, f_A_N, h);
    const bool now = contact_condition(z_);
    if (contact_ && !now) ++separations_;
    contact_ = now;
    if (contact_ && p_.contact == ContactModel::kAttached) attached_ = true;
  }
}

}  // namespace ntrfc::sim
