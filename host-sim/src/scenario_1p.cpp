#include "ntrfc/sim/scenario_1p.hpp"

#include <cmath>
#include <cstdio>
#include <map>

#include <toml++/toml.h>

#include "ntrfc/board/one_line.hpp"
#include "toml_overrides.hpp"

namespace ntrfc::sim {
namespace {

using NumRef = double& (*)(Scenario1P&);
using NumCheck = const char* (*)(double);
using TextSet = bool (*)(Scenario1P&, const std::string&);

struct Field {
  const char* section;
  const char* key;
  NumRef num;        // numeric field, or nullptr
  NumCheck check;    // range check of a numeric field: nullptr if fine, else the reason
  TextSet text;      // text field: false if the value is not one of `choices`
  const char* choices;
};

const char* positive(double v) { return v > 0 ? nullptr : "must be > 0"; }
const char* non_negative(double v) { return v >= 0 ? nullptr : "must be >= 0"; }
const char* any_finite(double) { return nullptr; }

const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      {"plant", "m", [](Scenario1P& s) -> double& { return s.plant.m; }, positive, nullptr, nullptr},
      {"plant", "c_A", [](Scenario1P& s) -> double& { return s.plant.c_A; }, non_negative, nullptr, nullptr},
      {"plant", "step", [](Scenario1P& s) -> double& { return s.plant_step_s; }, positive, nullptr, nullptr},
      {"plant", "integrator", nullptr, nullptr,
       [](Scenario1P& s, const std::string& v) {
         if (v == "exact") s.plant.integrator = Integrator::kExact;
         else if (v == "rk4") s.plant.integrator = Integrator::kRk4;
         else return false;
         return true;
       },
       "\"exact\" or \"rk4\""},
      {"environment", "k_E", [](Scenario1P& s) -> double& { return s.plant.k_E; }, positive, nullptr, nullptr},
      {"environment", "c_E", [](Scenario1P& s) -> double& { return s.plant.c_E; }, non_negative, nullptr, nullptr},
      {"environment", "L_0", [](Scenario1P& s) -> double& { return s.plant.L_0; }, any_finite, nullptr, nullptr},
      {"environment", "contact", nullptr, nullptr,
       [](Scenario1P& s, const std::string& v) {
         if (v == "unilateral") s.plant.contact = ContactModel::kUnilateral;
         else if (v == "attached") s.plant.contact = ContactModel::kAttached;
         else return false;
         return true;
       },
       "\"unilateral\" or \"attached\""},
      {"servo", "kP", [](Scenario1P& s) -> double& { return s.kP; }, positive, nullptr, nullptr},
      {"servo", "kD", [](Scenario1P& s) -> double& { return s.kD; }, non_negative, nullptr, nullptr},
      {"fma", "k_F", [](Scenario1P& s) -> double& { return s.k_F; }, any_finite, nullptr, nullptr},
      {"fma", "deadband", [](Scenario1P& s) -> double& { return s.deadband_N; }, non_negative, nullptr, nullptr},
      {"operator", "rate", [](Scenario1P& s) -> double& { return s.op.rate_mps; }, any_finite, nullptr, nullptr},
      {"operator", "ramp_time", [](Scenario1P& s) -> double& { return s.op.ramp_time_s; }, non_negative, nullptr, nullptr},
      {"operator", "start_time", [](Scenario1P& s) -> double& { return s.op.start_time_s; }, non_negative, nullptr, nullptr},
      {"run", "control_rate", [](Scenario1P& s) -> double& { return s.control_rate_hz; }, positive, nullptr, nullptr},
      {"run", "duration", [](Scenario1P& s) -> double& { return s.duration_s; }, positive, nullptr, nullptr},
      {"run", "initial_L_A", [](Scenario1P& s) -> double& { return s.initial_L_A_m; }, any_finite, nullptr, nullptr},
      {"run", "scalar", nullptr, nullptr,
       [](Scenario1P& s, const std::string& v) {
         if (v == "double") s.scalar = ScalarKind::kDouble;
         else if (v == "float") s.scalar = ScalarKind::kFloat;
         else if (v == "q20") s.scalar = ScalarKind::kQ20;
         else if (v == "q16") s.scalar = ScalarKind::kQ16;
         else return false;
         return true;
       },
       "\"double\", \"float\", \"q20\" or \"q16\""},
  };
  return f;
}

std::string name_of(const Field& f) { return std::string(f.section) + "." + f.key; }

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// Reads one field from its node into s. "" on success, otherwise the reason.
std::string read_field(const Field& f, const toml::node& node, Scenario1P& s) {
  if (f.num) {
    if (!node.is_integer() && !node.is_floating_point()) return "must be a number";
    const double v = node.value<double>().value_or(NAN);
    if (!std::isfinite(v)) return "must be finite (got " + fmt(v) + ")";
    if (const char* why = f.check(v)) return std::string(why) + " (got " + fmt(v) + ")";
    f.num(s) = v;
    return "";
  }
  if (!node.is_string()) return std::string("must be a string: ") + f.choices;
  const std::string v = node.value<std::string>().value_or("");
  if (!f.text(s, v)) return std::string("must be ") + f.choices + " (got \"" + v + "\")";
  return "";
}

}  // namespace

const char* to_string(ScalarKind k) {
  switch (k) {
    case ScalarKind::kDouble: return "double";
    case ScalarKind::kFloat: return "float";
    case ScalarKind::kQ20: return "q20";
    case ScalarKind::kQ16: return "q16";
  }
  return "?";
}

std::vector<std::string> scenario_1p_fields() {
  std::vector<std::string> out;
  for (const auto& f : fields()) out.push_back(name_of(f));
  return out;
}

std::string validate_scenario_1p(const Scenario1P& s) {
  // Each numeric field in its range (the loader checks these as it reads, to name the origin).
  Scenario1P copy = s;
  for (const auto& f : fields()) {
    if (!f.num) continue;
    const double v = f.num(copy);
    if (!std::isfinite(v)) return name_of(f) + ": must be finite (got " + fmt(v) + ")";
    if (const char* why = f.check(v)) return name_of(f) + ": " + why + " (got " + fmt(v) + ")";
  }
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
  ScenarioLoad out;
  auto fail = [&](const std::string& where, const std::string& msg) {
    out.ok = false;
    out.error = board::one_line(where + ": " + msg);
    return out;
  };

  // Where each field's value came from (the file or a command-line override), for messages.
  toml::table doc;
  std::map<std::string, std::string> origin;
  std::string why = load_document(path, overrides, scenario_1p_fields(), doc, origin);
  if (!why.empty()) {
    out.error = board::one_line(why);
    return out;
  }

  Scenario1P s;
  s.source = path;
  // Every field present, typed and in range.
  for (const auto& f : fields()) {
    const std::string name = name_of(f);
    const toml::node* node = doc[f.section][f.key].node();
    if (!node) return fail(path, name + ": missing");
    why = read_field(f, *node, s);
    if (!why.empty()) return fail(origin.count(name) ? origin[name] : path, name + ": " + why);
  }
  why = validate_scenario_1p(s);
  if (!why.empty()) {
    const std::string field = why.substr(0, why.find_first_of(" :"));
    return fail(origin.count(field) ? origin[field] : path, why);
  }
  out.ok = true;
  out.scenario = s;
  return out;
}

}  // namespace ntrfc::sim
