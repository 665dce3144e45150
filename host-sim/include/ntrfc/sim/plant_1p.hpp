// The paper's 1-dof 1P device (Sec. 3.2, Eq. 1) and its environment.
//
//   m L_A'' + c_A L_A' = f_A + f_M
//   x = L_A - L_0,   f_M = -(k_E x + c_E x')  in contact, 0 in free motion
//
// Contact models (docs/1p-plant.md):
//   unilateral  a real wall: it pushes and never pulls. In contact while x > 0 and
//               k_E x + c_E x' > 0; f_M <= 0 always. The device can bounce off.
//   attached    the paper's linear analysis: at the first contact the mass attaches to the
//               environment and f_M = -(k_E x + c_E x') from then on, of either sign.
//
// Integration between control ticks, with the actuator force held (zero-order hold):
//   exact       the plant is linear in each contact regime, so each step is the exact matrix
//               exponential of that regime; a regime change inside a step is located by
//               bisection and the step is split there.
//   rk4         classical Runge-Kutta on the same equations (contact force evaluated at every
//               stage), for cross-checking.
#pragma once

#include <Eigen/Core>

namespace ntrfc::sim {

enum class ContactModel { kUnilateral, kAttached };
enum class Integrator { kExact, kRk4 };

struct Plant1PParams {
  double m = 1.0;     ///< kg
  double c_A = 0.4;   ///< N s/m, device viscous friction
  double k_E = 1000;  ///< N/m, environment stiffness
  double c_E = 1.0;   ///< N s/m, environment damping
  double L_0 = 0.10;  ///< m, undisplaced environment location
  ContactModel contact = ContactModel::kUnilateral;
  Integrator integrator = Integrator::kExact;
};

class Plant1P {
 public:
  /// `step_s` is the integration step; advance() takes whole steps of it (the last one
  /// shortened to land exactly on the requested time).
  Plant1P(const Plant1PParams& p, double step_s);

  void set_state(double L_A_m, double Ldot_A_mps);
  double L_A() const { return z_(0); }
  double Ldot_A() const { return z_(1); }
  double x() const { return z_(0) - p_.L_0; }  ///< environment displacement, m
  bool in_contact() const { return contact_; }
  /// True once the attached model has latched (first contact); always false when unilateral.
  bool attached() const { return attached_; }

  /// The contact force on the device in the current state, N (f_M of Eq. 1).
  double contact_force() const;

  /// Advance by dt_s with the actuator force f_A_N held constant.
  void advance(double f_A_N, double dt_s);

  /// Number of times contact was lost (unilateral model) since construction.
  int separations() const { return separations_; }

  const Plant1PParams& params() const { return p_; }

 private:
  using State = Eigen::Vector2d;
  bool contact_condition(const State& z) const;
  State exact_flow(const State& z, double f_A, double h, bool contact) const;
  State rk4_step(const State& z, double f_A, double h) const;
  double force_at(const State& z, bool contact) const;
  void advance_exact(double f_A, double h);

  Plant1PParams p_;
  double step_s_;
  State z_ = State::Zero();
  bool contact_ = false;
  bool attached_ = false;
  int separations_ = 0;
  // Precomputed exact transition over one nominal step, per regime: z+ = Phi z + gamma u.
  Eigen::Matrix2d phi_[2];
  Eigen::Vector2d gamma_[2];
};

}  // namespace ntrfc::sim
