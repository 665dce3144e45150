// The 1P device against environments from soft to rigid (issue 15): one configuration (the
// scenario's k_F, servo, operator and FMA law), the wall's stiffness k_E swept over
// {1e2, 3e2, 1e3, 3e3, 1e4, 3e4, 1e5} N/m with damping c_E = k_E/1000 N s/m; per point the
// transient after contact (TS, PO, PW: docs/metrics.md), the peak force, the separations, the
// steady force against xdot_C/k_F, the stability of the linear contact loop (continuous and at
// the control rate, each verdict checked against the roots: contact_stability.hpp), the
// one-sample impact reference k_E v T + |f_ss| (what the wall pushes back in one control period
// T at the approach speed v before any controller can react), and the wiggle bound of the first
// contact sample (docs/contact-transients.md): a law that never drives the arm further in while
// the force exceeds its target must let the force fall below f_ss after the impact, so PW is at
// least |f_M(first sample in contact)| / |f_ss| - 1.
#pragma once

#include <string>
#include <vector>

#include "ntrfc/sim/contact_stability.hpp"
#include "ntrfc/sim/run_1p.hpp"
#include "ntrfc/sim/scenario_1p.hpp"

namespace ntrfc::sim {

/// The goals for one point (the shaped law is held to them; the paper law is measured
/// against them too).
struct EnvSweepGoals {
  bool steady = false;     ///< |steady error| <= 0.5 %
  bool no_separation = false;
  bool settling = false;   ///< TS <= 1.0 s
  bool transient = false;  ///< k_E <= 3e3: PO <= 10 % and PW <= 10 %; k_E >= 1e4: peak <= 1.5 x reference and PW <= 25 %
  bool met() const { return steady && no_separation && settling && transient; }
  std::string missed() const;  ///< "" or the goals missed, comma-separated
};

struct EnvSweepPoint {
  FmaLaw law = FmaLaw::kPaper;
  double k_E_N_per_m = 0, c_E_Ns_per_m = 0;
  ContactStability stability;       ///< the linear contact loop of this law (its branch) at this k_E
  double kappa = 0;                 ///< shaped law: mu |k_F| tau_d k_E / gamma (< 1: rate branch)
  Summary1P run;                    ///< the firmware's closed loop on the plant
  double peak_force_N = 0;          ///< largest |f_M| after contact
  double impact_reference_N = 0;    ///< k_E v T + |f_ss|
  double first_force_N = 0;         ///< |f_M| at the first tick in contact
  double wiggle_bound_pct = 0;      ///< 100 max(0, first / |f_ss| - 1)
  double steady_error_pct = 0;      ///< 100 (f_ss - xdot_C/k_F) / (xdot_C/k_F)
  EnvSweepGoals goals;
};

/// The stiffnesses of the sweep, N/m.
const std::vector<double>& envsweep_stiffnesses();

/// The linear contact loop of the scenario's law at its k_E (the shaped law's branch by kappa).
LinearLaw linear_law_of(const Scenario1P& s);

/// One point: `base` (its law) with k_E and c_E = k_E/1000. `f_M` (optional) gets the force trace.
EnvSweepPoint envsweep_point(const Scenario1P& base, double k_E_N_per_m, std::vector<double>* f_M = nullptr);

}  // namespace ntrfc::sim
