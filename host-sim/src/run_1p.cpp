#include "ntrfc/sim/run_1p.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ntrfc/fixed.hpp"
#include "ntrfc/sim/lab_1p.hpp"

namespace ntrfc::sim {
namespace {

template <class Scalar>
Summary1P run(const Scenario1P& s, Trace1P* trace, std::vector<double>& f_M) {
  Summary1P sum;
  Lab1P<Scalar> lab(s);
  if (!lab.ok()) return sum;
  Plant1P& plant = lab.plant();

  const double dt = s.dt_s();
  const long n = std::lround(s.duration_s / dt);
  f_M.clear();
  f_M.reserve(static_cast<size_t>(n));
  long i_contact = -1;
  for (long k = 0; k < n; ++k) {
    const double t_s = lab.t_s();
    const double f = plant.contact_force();
    lab.control();
    const auto& out = lab.out();
    if (out.status != StepStatus::kRunning) ++sum.held_ticks;
    if (i_contact < 0 && plant.in_contact()) i_contact = k;
    f_M.push_back(f);
    sum.max_pull_N = std::max(sum.max_pull_N, f);
    if (trace) {
      trace->t_s.push_back(t_s);
      trace->xdot_C.push_back(s.op.at(t_s));
      trace->xdot_F.push_back(static_cast<double>(out.xdot_F(0)));
      trace->xdot_M.push_back(static_cast<double>(out.xdot_M(0)));
      trace->L_C.push_back(static_cast<double>(out.theta_C(0)));
      trace->L_A.push_back(plant.L_A());
      trace->f_M.push_back(f);
      trace->f_A.push_back(lab.f_A_N());
      trace->contact.push_back(plant.in_contact() ? 1 : 0);
    }
    lab.advance();
  }
  sum.fixed_overflows = static_cast<std::uint32_t>(lab.runtime().controller().saturations());

  // Steady state of Eq. 8, with the shrinking deadband shifting the force by its half-width.
  const double q = s.op.rate_mps / s.k_F;
  sum.f_Mss_theory_N = q + std::copysign(s.deadband_N, q);
  sum.x_ss_theory_m = -sum.f_Mss_theory_N / s.plant.k_E;
  sum.L_A_final_m = plant.L_A();
  sum.separations = plant.separations();
  sum.contacted = i_contact >= 0;
  if (!sum.contacted) return sum;
  sum.t_contact_s = static_cast<double>(i_contact) * dt;
  const auto i0 = static_cast<size_t>(i_contact);
  sum.metrics = response_metrics(f_M, dt, i0);
  sum.f_Mss_N = sum.metrics.final_value;
  sum.x_ss_m = plant.x();
  sum.stable = decays(f_M, i0, sum.f_Mss_theory_N);
  return sum;
}

template <class Scalar>
std::vector<double> free_step(const Scenario1P& s, double step_m, double duration_s) {
  // Through the board: at rest with no environment until the supervisor's soft start is over,
  // then one tick of xdot_C = step / dt (L_C steps by step_m), L_A sampled every tick after it.
  Scenario1P free = s;
  free.plant.L_0 = std::numeric_limits<double>::infinity();  // no environment
  free.initial_L_A_m = 0.0;
  const double dt = s.dt_s();
  const long k0 = 200;
  free.op = RateProfile{step_m / dt, 0.0, (static_cast<double>(k0) - 0.5) * dt, dt};
  std::vector<double> y;
  Lab1P<Scalar> lab(free);
  if (!lab.ok()) return y;
  for (long k = 0; k < k0; ++k) lab.tick();
  const long n = std::lround(duration_s / dt);
  for (long k = 0; k < n; ++k) {
    y.push_back(lab.plant().L_A());
    lab.tick();
  }
  return y;
}

/// Calls f with a value of the scenario's scalar type (its value is not used).
template <class Fn>
auto with_scalar(ScalarKind k, Fn&& f) {
  switch (k) {
    case ScalarKind::kFloat: return f(float{});
    case ScalarKind::kQ20: return f(Q20{});
    case ScalarKind::kQ16: return f(Q16{});
    case ScalarKind::kDouble: break;
  }
  return f(double{});
}

}  // namespace

std::vector<double> free_motion_step_firmware(const Scenario1P& s, double step_m, double duration_s) {
  return with_scalar(s.scalar, [&](auto x) { return free_step<decltype(x)>(s, step_m, duration_s); });
}

Summary1P run_1p_force(const Scenario1P& s, std::vector<double>& f_M) {
  return with_scalar(s.scalar, [&](auto x) { return run<decltype(x)>(s, nullptr, f_M); });
}

Summary1P run_1p(const Scenario1P& s, Trace1P* trace) {
  std::vector<double> f_M;
  return with_scalar(s.scalar, [&](auto x) { return run<decltype(x)>(s, trace, f_M); });
}

}  // namespace ntrfc::sim
