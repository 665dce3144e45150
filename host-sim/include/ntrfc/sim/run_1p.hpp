// Runs a 1P scenario: the 1P laboratory (lab_1p.hpp: the one board runtime over the HAL's mock
// hardware on the plant), the plant integrated between ticks.
#pragma once

#include <cstdint>
#include <vector>

#include "ntrfc/sim/metrics.hpp"
#include "ntrfc/sim/scenario_1p.hpp"

namespace ntrfc::sim {

/// One sample per control tick, taken when the tick runs (before the plant advances).
struct Trace1P {
  std::vector<double> t_s, xdot_C, xdot_F, xdot_M, L_C, L_A, f_M, f_A;
  std::vector<int> contact;
};

struct Summary1P {
  bool contacted = false;
  double t_contact_s = 0;       ///< first tick in contact
  double f_Mss_N = 0;           ///< measured final contact force (metrics' final value)
  double f_Mss_theory_N = 0;    ///< xdot_C / k_F, shifted by the deadband (Eq. 8)
  double x_ss_m = 0;            ///< measured final environment displacement
  double x_ss_theory_m = 0;     ///< -f_Mss_theory / k_E
  double L_A_final_m = 0;
  ResponseMetrics metrics;      ///< of f_M from the contact on
  bool stable = false;          ///< the contact force decays to its steady value
  int separations = 0;          ///< times contact was lost (unilateral wall)
  double max_pull_N = 0;        ///< largest f_M > 0 (the environment pulling), 0 if never
  int held_ticks = 0;           ///< ticks where the controller held (invalid input)
  std::uint32_t fixed_overflows = 0;  ///< fixed-point saturations during the run (fixed-point scalars)
};

/// Runs the scenario. `trace` (optional) receives every tick.
Summary1P run_1p(const Scenario1P& s, Trace1P* trace = nullptr);

/// The contact force samples of a run and its summary, for sweeps that need only f_M.
Summary1P run_1p_force(const Scenario1P& s, std::vector<double>& f_M);

/// Free motion under the firmware's servo: L_C stepped by step_m in one tick (an impulse of
/// xdot_C through the full NTRFC step), L_A sampled every tick for duration_s.
std::vector<double> free_motion_step_firmware(const Scenario1P& s, double step_m, double duration_s);

}  // namespace ntrfc::sim
