#include "ntrfc/sim/scenario_1p.hpp"

#include <cmath>
#include <cstdio>

#include "ntrfc/config/schema.hpp"

namespace ntrfc::sim {
namespace {

using config::Range;

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

config::Schema<Scenario1P> make_schema() {
  using S = Scenario1P;
  config::Schema<S> s("1P scenario");
  auto num = [&](const char* sec, const char* key, double& (*at)(S&), const char* unit, Range r, const char* doc) {
    s.number_at(sec, key, at, unit, std::move(r), doc).required = true;
  };
  num("plant", "m", [](S& x) -> double& { return x.plant.m; }, "kg", Range::positive(), "lumped mass of the device");
  num("plant", "c_A", [](S& x) -> double& { return x.plant.c_A; }, "N s/m", Range::non_negative(), "device viscous friction");
  num("plant", "step", [](S& x) -> double& { return x.plant_step_s; }, "s", Range::positive(), "plant integration step");
  s.choice_at("plant", "integrator", {"exact", "rk4"}, [](S& x, int i) { x.plant.integrator = static_cast<Integrator>(i); },
              [](const S& x) { return static_cast<int>(x.plant.integrator); },
              "exact (matrix exponential per contact regime) or rk4")
      .required = true;
  num("environment", "k_E", [](S& x) -> double& { return x.plant.k_E; }, "N/m", Range::positive(), "environment stiffness");
  num("environment", "c_E", [](S& x) -> double& { return x.plant.c_E; }, "N s/m", Range::non_negative(), "environment damping");
  num("environment", "L_0", [](S& x) -> double& { return x.plant.L_0; }, "m", Range::any(), "undisplaced environment location");
  s.choice_at("environment", "contact", {"unilateral", "attached"},
              [](S& x, int i) { x.plant.contact = static_cast<ContactModel>(i); }, [](const S& x) { return static_cast<int>(x.plant.contact); },
              "a wall that pushes and never pulls, or attached (the paper's linear analysis)")
      .required = true;
  num("servo", "kP", [](S& x) -> double& { return x.kP; }, "N/m", Range::positive(), "joint PD servo, proportional gain");
  num("servo", "kD", [](S& x) -> double& { return x.kD; }, "N s/m", Range::non_negative(), "joint PD servo, derivative gain");
  num("fma", "k_F", [](S& x) -> double& { return x.k_F; }, "m/(N s)", Range::any(), "FMA gain (stable where Eq. 9 holds: k_F < 0)");
  num("fma", "deadband", [](S& x) -> double& { return x.deadband_N; }, "N", Range::non_negative(), "shrinking deadband half-width");
  s.choice_at("fma", "law", {"paper", "shaped"}, [](S& x, int i) { x.law = static_cast<FmaLaw>(i); },
              [](const S& x) { return static_cast<int>(x.law); },
              "paper: xdot_M = xdot_C - k_F f_M; shaped: with the contact gain schedule and bounded force-rate damping");
  auto opt = [&](const char* key, double& (*at)(S&), const char* unit, Range r, const char* doc) { s.number_at("fma", key, at, unit, std::move(r), doc); };
  opt("boost", [](S& x) -> double& { return x.boost; }, "", Range::closed(0, 100), "shaped: beta, the schedule's extra gain (mu in [1, 1 + beta])");
  opt("boost_rate", [](S& x) -> double& { return x.boost_rate_mps; }, "m/s", Range::closed(1e-6, 10), "shaped: v_0, the FMA rate |k_F f_M| at which the schedule is half on");
  opt("tau_d", [](S& x) -> double& { return x.tau_d_s; }, "s", Range::closed(0, 10), "shaped: force-rate damping time constant");
  opt("damping_cap", [](S& x) -> double& { return x.damping_cap; }, "", Range::closed(0, 1000), "shaped: gamma, the damping rate is at most gamma |xdot_A|; 0: no damping");
  num("operator", "rate", [](S& x) -> double& { return x.op.rate_mps; }, "m/s", Range::any(), "commanded rate after the ramp");
  num("operator", "ramp_time", [](S& x) -> double& { return x.op.ramp_time_s; }, "s", Range::non_negative(), "linear ramp from 0 to the rate");
  num("operator", "start_time", [](S& x) -> double& { return x.op.start_time_s; }, "s", Range::non_negative(), "when the ramp starts");
  num("run", "control_rate", [](S& x) -> double& { return x.control_rate_hz; }, "Hz", Range::positive(), "control rate");
  num("run", "duration", [](S& x) -> double& { return x.duration_s; }, "s", Range::positive(), "simulated time");
  num("run", "initial_L_A", [](S& x) -> double& { return x.initial_L_A_m; }, "m", Range::any(), "the device starts at rest here");
  s.choice_at("run", "scalar", {"double", "float", "q20", "q16"}, [](S& x, int i) { x.scalar = static_cast<ScalarKind>(i); },
              [](const S& x) { return static_cast<int>(x.scalar); }, "which instantiation of the firmware core runs")
      .required = true;
  s.validate([](const S& x) { return validate_scenario_1p(x); });
  return s;
}

}  // namespace

const config::Schema<Scenario1P>& scenario_1p_schema() {
  static const config::Schema<Scenario1P> s = make_schema();
  return s;
}

const char* to_string(ScalarKind k) {
  switch (k) {
    case ScalarKind::kDouble: return "double";
    case ScalarKind::kFloat: return "float";
    case ScalarKind::kQ20: return "q20";
    case ScalarKind::kQ16: return "q16";
  }
  return "?";
}

std::vector<std::string> scenario_1p_fields() { return scenario_1p_schema().names(); }

std::string validate_scenario_1p(const Scenario1P& s) {
  // Each numeric field in its range (the loader checks these as it reads, to name the origin).
  const std::string range = scenario_1p_schema().check_values(&s);
  if (!range.empty()) return range;
  // Consistency between fields.
  if (s.plant_step_s > s.dt_s() * (1 + 1e-12))
    return "plant.step: must not exceed the control period 1/run.control_rate = " + fmt(s.dt_s()) + " s";
  if (s.duration_s * s.control_rate_hz > 1e8)
    return "run.duration: more than 1e8 control ticks (duration * control_rate)";
  if (s.dt_s() / s.plant_step_s > 1e4)
    return "plant.step: more than 1e4 plant steps per control tick";
  // Stability of the contact loop for these parameters (paper Eq. 9).
  const Linear1PParams lp = s.linear();
  const std::string kf = "fma.k_F = " + fmt(s.k_F) + ": ";
  switch (routh_check(lp, s.k_F)) {
    case RouthViolation::kNone: break;
    case RouthViolation::kA0:
      return kf + "unstable in contact: Routh-Hurwitz needs a0 = -kP k_E k_F > 0, i.e. k_F < 0";
    case RouthViolation::kA2:
      return kf + "unstable in contact: Routh-Hurwitz needs a2 > 0, i.e. k_F < (kD + c_E + c_A)/(kD c_E) = " +
             fmt(routh_conditions(lp).a2_kF_upper);
    case RouthViolation::kQuadratic:
      return kf + "unstable in contact: Routh-Hurwitz needs a2 a1 - a3 a0 > 0 (the quadratic of Eq. 9); "
                  "stable k_F for these parameters: " + format_intervals(stable_kF_set(lp));
  }
  return "";
}

ScenarioLoad load_scenario_1p(const std::string& path, const std::vector<std::string>& overrides) {
  return scenario_1p_schema().load_as<ScenarioLoad>(path, overrides);
}

}  // namespace ntrfc::sim
