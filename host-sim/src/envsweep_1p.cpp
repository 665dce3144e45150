#include "ntrfc/sim/envsweep_1p.hpp"

#include <cmath>

#include "ntrfc/sim/stability_1p.hpp"

namespace ntrfc::sim {

const std::vector<double>& envsweep_stiffnesses() {
  static const std::vector<double> k = {1e2, 3e2, 1e3, 3e3, 1e4, 3e4, 1e5};
  return k;
}

EnvSweepPoint envsweep_point(const Scenario1P& base, double k_E_N_per_m, std::vector<double>* f_M) {
  Scenario1P s = base;
  s.plant.k_E = k_E_N_per_m;
  s.plant.c_E = k_E_N_per_m / 1000.0;
  EnvSweepPoint p;
  p.k_E_N_per_m = s.plant.k_E;
  p.c_E_Ns_per_m = s.plant.c_E;
  p.stable_eq9 = routh_check(s.linear(), s.k_F) == RouthViolation::kNone;
  std::vector<double> f;
  p.run = run_1p_force(s, f);
  const std::size_t i0 = static_cast<std::size_t>(std::llround(p.run.t_contact_s * s.control_rate_hz));
  for (std::size_t i = i0; p.run.contacted && i < f.size(); ++i) p.peak_force_N = std::fmax(p.peak_force_N, std::fabs(f[i]));
  const double v = std::fabs(s.op.rate_mps);
  p.impact_reference_N = s.plant.k_E * v * s.dt_s() + std::fabs(p.run.f_Mss_theory_N);
  p.steady_error_pct = p.run.f_Mss_theory_N != 0 ? 100 * (p.run.f_Mss_N - p.run.f_Mss_theory_N) / p.run.f_Mss_theory_N : 0;
  if (f_M) *f_M = std::move(f);
  return p;
}

}  // namespace ntrfc::sim
