#include "ntrfc/sim/envsweep_1p.hpp"

#include <cmath>

namespace ntrfc::sim {

const std::vector<double>& envsweep_stiffnesses() {
  static const std::vector<double> k = {1e2, 3e2, 1e3, 3e3, 1e4, 3e4, 1e5};
  return k;
}

std::string EnvSweepGoals::missed() const {
  std::string s;
  auto add = [&](bool ok, const char* what) {
    if (ok) return;
    if (!s.empty()) s += ",";
    s += what;
  };
  add(steady, "steady");
  add(no_separation, "separation");
  add(settling, "TS");
  add(transient, "transient");
  return s;
}

namespace {
ShapedLawParams shaped_params_of(const Scenario1P& s) { return {s.boost, s.boost_rate_mps, s.tau_d_s, s.damping_cap}; }
}  // namespace

LinearLaw linear_law_of(const Scenario1P& s) {
  if (s.law == FmaLaw::kPaper) {
    LinearLaw l;
    l.k_F = s.k_F;
    return l;
  }
  return shaped_branch_at(shaped_params_of(s), s.k_F, s.op.rate_mps, s.plant.k_E);
}

EnvSweepPoint envsweep_point(const Scenario1P& base, double k_E_N_per_m, std::vector<double>* f_M) {
  Scenario1P s = base;
  s.plant.k_E = k_E_N_per_m;
  s.plant.c_E = k_E_N_per_m / 1000.0;
  EnvSweepPoint p;
  p.law = s.law;
  p.k_E_N_per_m = s.plant.k_E;
  p.c_E_Ns_per_m = s.plant.c_E;
  const LinearLaw law = linear_law_of(s);
  p.stability = contact_stability(s.linear(), law, s.dt_s());
  if (s.law == FmaLaw::kShaped)
    p.kappa = damping_ratio_kappa(shaped_params_of(s), s.k_F, law.mu, s.plant.k_E);
  std::vector<double> f;
  p.run = run_1p_force(s, f);
  const std::size_t i0 = static_cast<std::size_t>(std::llround(p.run.t_contact_s * s.control_rate_hz));
  for (std::size_t i = i0; p.run.contacted && i < f.size(); ++i) p.peak_force_N = std::fmax(p.peak_force_N, std::fabs(f[i]));
  const double v = std::fabs(s.op.rate_mps);
  const double f_ss = std::fabs(p.run.f_Mss_theory_N);
  p.impact_reference_N = s.plant.k_E * v * s.dt_s() + f_ss;
  if (p.run.contacted && i0 < f.size()) p.first_force_N = std::fabs(f[i0]);
  p.wiggle_bound_pct = f_ss > 0 ? 100 * std::fmax(0.0, p.first_force_N / f_ss - 1) : 0;
  p.steady_error_pct = p.run.f_Mss_theory_N != 0 ? 100 * (p.run.f_Mss_N - p.run.f_Mss_theory_N) / p.run.f_Mss_theory_N : 0;
  const auto& m = p.run.metrics;
  p.goals.steady = p.run.contacted && m.settled && std::fabs(p.steady_error_pct) <= 0.5;
  p.goals.no_separation = p.run.contacted && p.run.separations == 0;
  p.goals.settling = p.run.contacted && m.ts_s <= 1.0;
  p.goals.transient = k_E_N_per_m <= 3e3 ? m.overshoot_pct <= 10 && m.wiggle_pct <= 10
                                         : p.peak_force_N <= 1.5 * p.impact_reference_N && m.wiggle_pct <= 25;
  if (f_M) *f_M = std::move(f);
  return p;
}

}  // namespace ntrfc::sim
