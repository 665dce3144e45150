// The 1P device against environments from soft to rigid (issue 15, "measure first"): one
// configuration (the scenario's k_F, servo, operator), the wall's stiffness k_E swept over
// {1e2, 3e2, 1e3, 3e3, 1e4, 3e4, 1e5} N/m with damping c_E = k_E/1000 N s/m; per point the
// transient after contact (TS, PO, PW: docs/metrics.md), the peak force, the separations, the
// steady force against xdot_C/k_F, Eq. 9's verdict for the linear contact loop, and the
// one-sample impact reference k_E v T + |f_ss|: what the wall pushes back in one control period
// T at the approach speed v before any controller can react (a floor on the peak force of any
// law that reads the sensor once a period).
#pragma once

#include <vector>

#include "ntrfc/sim/run_1p.hpp"
#include "ntrfc/sim/scenario_1p.hpp"

namespace ntrfc::sim {

struct EnvSweepPoint {
  double k_E_N_per_m = 0, c_E_Ns_per_m = 0;
  bool stable_eq9 = false;          ///< Eq. 9 (Routh-Hurwitz of the linear contact loop) says stable
  Summary1P run;                    ///< the firmware's closed loop on the plant
  double peak_force_N = 0;          ///< largest |f_M| after contact
  double impact_reference_N = 0;    ///< k_E v T + |f_ss|
  double steady_error_pct = 0;      ///< 100 (f_ss - xdot_C/k_F) / (xdot_C/k_F)
};

/// The stiffnesses of the sweep, N/m.
const std::vector<double>& envsweep_stiffnesses();

/// One point: `base` with k_E and c_E = k_E/1000. `f_M` (optional) gets the force trace.
EnvSweepPoint envsweep_point(const Scenario1P& base, double k_E_N_per_m, std::vector<double>* f_M = nullptr);

}  // namespace ntrfc::sim
