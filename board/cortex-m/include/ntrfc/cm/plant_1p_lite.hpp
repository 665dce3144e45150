// The paper's 1P device and its wall, small enough for the Cortex-M self-test image: the same
// equations as host-sim's Plant1P (Eq. 1 with the unilateral contact, docs/1p-model.md),
// integrated by classical RK4 with the contact force evaluated at every stage, as Plant1P's rk4
// integrator does. Double precision, no Eigen, no heap, bounded loops. tests/cortex-m checks it
// against Plant1P on the host.
//
//   m L_A'' + c_A L_A' = f_A + f_M,   x = L_A - L_0,
//   f_M = -(k_E x + c_E x') while x > 0 and k_E x + c_E x' > 0 (the wall pushes), else 0.
#pragma once

namespace ntrfc::cm {

struct Plant1PLiteParams {
  double m = 1.0;     ///< kg
  double c_A = 0.4;   ///< N s/m
  double k_E = 1000;  ///< N/m
  double c_E = 1.0;   ///< N s/m
  double L_0 = 0.10;  ///< m
};

class Plant1PLite {
 public:
  static constexpr int kMaxSubsteps = 1000;  ///< per advance(): the bound on the loop

  /// `step_s` is the integration step; advance() splits its interval into equal steps no
  /// longer than it.
  Plant1PLite(const Plant1PLiteParams& p, double step_s) : p_(p), step_s_(step_s) {}

  void set_state(double L_A_m, double Ldot_A_mps) {
    L_ = L_A_m;
    v_ = Ldot_A_mps;
  }
  double L_A() const { return L_; }
  double Ldot_A() const { return v_; }
  bool in_contact() const { return contact(L_, v_); }
  /// f_M in the current state, N (<= 0: the wall only pushes).
  double contact_force() const { return force(L_, v_); }

  /// Advances by dt_s with the actuator force f_A_N held (zero-order hold).
  void advance(double f_A_N, double dt_s) {
    int n = static_cast<int>(dt_s / step_s_ + 0.999999);
    if (n < 1) n = 1;
    if (n > kMaxSubsteps) n = kMaxSubsteps;
    const double h = dt_s / n;
    for (int i = 0; i < n; ++i) rk4(f_A_N, h);
  }

 private:
  bool contact(double L, double v) const {
    const double x = L - p_.L_0;
    return x > 0.0 && p_.k_E * x + p_.c_E * v > 0.0;
  }
  double force(double L, double v) const {
    if (!contact(L, v)) return 0.0;
    const double f = -(p_.k_E * (L - p_.L_0) + p_.c_E * v);
    return f < 0.0 ? f : 0.0;
  }
  double accel(double f_A, double L, double v) const { return (f_A + force(L, v) - p_.c_A * v) / p_.m; }
  void rk4(double f_A, double h) {
    const double k1L = v_, k1v = accel(f_A, L_, v_);
    const double k2L = v_ + 0.5 * h * k1v, k2v = accel(f_A, L_ + 0.5 * h * k1L, v_ + 0.5 * h * k1v);
    const double k3L = v_ + 0.5 * h * k2v, k3v = accel(f_A, L_ + 0.5 * h * k2L, v_ + 0.5 * h * k2v);
    const double k4L = v_ + h * k3v, k4v = accel(f_A, L_ + h * k3L, v_ + h * k3v);
    L_ += (h / 6.0) * (k1L + 2.0 * k2L + 2.0 * k3L + k4L);
    v_ += (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }

  Plant1PLiteParams p_;
  double step_s_;
  double L_ = 0.0, v_ = 0.0;
};

}  // namespace ntrfc::cm
