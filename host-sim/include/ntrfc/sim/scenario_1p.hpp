// A 1P scenario: every parameter of a run of the paper's Sec. 3 example, read from a TOML file
// (host-sim/scenarios/*.toml), each field overridable from the command line as
// --section.field=value. SI units throughout.
#pragma once

#include <string>
#include <vector>

#include "ntrfc/config/schema.hpp"
#include "ntrfc/ntrfc_law.hpp"
#include "ntrfc/sim/devices_1p.hpp"
#include "ntrfc/sim/plant_1p.hpp"
#include "ntrfc/sim/stability_1p.hpp"

namespace ntrfc::sim {

/// Which instantiation of the firmware core runs: IEEE double or float, or fixed point Q11.20 or
/// Q15.16 (firmware/include/ntrfc/fixed.hpp).
enum class ScalarKind { kDouble, kFloat, kQ20, kQ16 };
const char* to_string(ScalarKind k);

struct Scenario1P {
  std::string source;  ///< the file it came from, for messages
  Plant1PParams plant;
  double plant_step_s = 1e-4;
  double kP = 500, kD = 75;
  double k_F = -0.0225;
  double deadband_N = 0;
  /// The FMA law and the shaped law's parameters (firmware/include/ntrfc/ntrfc_law.hpp); a file
  /// that does not name the law gets the shaped law (docs/contact-transients.md).
  FmaLaw law = FmaLaw::kShaped;
  double boost = 2.0;             ///< beta
  double boost_rate_mps = 0.01;   ///< v_0, m/s
  double tau_d_s = 0.01;          ///< force-rate damping, s
  double damping_cap = 10.0;      ///< gamma
  RateProfile op;
  double control_rate_hz = 1000;
  double duration_s = 5;
  double initial_L_A_m = 0;
  ScalarKind scalar = ScalarKind::kDouble;

  double dt_s() const { return 1.0 / control_rate_hz; }
  Linear1PParams linear() const {
    return {plant.m, plant.c_A, plant.k_E, plant.c_E, kP, kD};
  }
};

/// Either a scenario or one line naming the file (or flag), the field and the reason.
struct ScenarioLoad {
  bool ok = false;
  std::string error;
  Scenario1P scenario;
  Scenario1P& value() { return scenario; }
};

/// Reads `path`, applies `overrides` ("section.field=value", as given after --), validates
/// every field and the stability of k_F for the given parameters.
ScenarioLoad load_scenario_1p(const std::string& path, const std::vector<std::string>& overrides);

/// Checks a scenario built in code the same way the loader checks a file. "" if valid,
/// otherwise "field: reason".
std::string validate_scenario_1p(const Scenario1P& s);

/// The names of every field, "section.field", in file order.
std::vector<std::string> scenario_1p_fields();

/// The schema: every field with its unit, range, default and doc (ntrfc-1p --help-config).
const config::Schema<Scenario1P>& scenario_1p_schema();

}  // namespace ntrfc::sim
