#include "ntrfc/sim/scenario_6dof.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <toml++/toml.h>

#include "ntrfc/board/one_line.hpp"
#include "toml_overrides.hpp"

namespace ntrfc::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kKF = kMetrePerInch / kNewtonPerLbf;  // in/(lbf s) -> m/(N s)

using Check = const char* (*)(double);
const char* positive(double v) { return v > 0 ? nullptr : "must be > 0"; }
const char* non_negative(double v) { return v >= 0 ? nullptr : "must be >= 0"; }
const char* non_positive(double v) { return v <= 0 ? nullptr : "must be <= 0 (K_F > 0 is unstable, paper Eq. 9)"; }
const char* any(double) { return nullptr; }

// One field of the file: numbers (count of them, and the factor from the file's unit to SI),
// a list of any length, a word from a set, a flag or an integer.
struct Field {
  const char* section;
  const char* key;
  double* (*num)(Scenario6&) = nullptr;  // first of `count` numbers
  int count = 1;
  double to_si = 1;
  Check check = any;
  bool (*text)(Scenario6&, const std::string&) = nullptr;
  const char* choices = nullptr;
  bool* (*flag)(Scenario6&) = nullptr;
  std::vector<double>* (*list)(Scenario6&) = nullptr;
  long long (*integer)(Scenario6&, long long) = nullptr;  // stores, returns the stored value
};

Field num(const char* sec, const char* key, double* (*f)(Scenario6&), Check c, double si = 1, int count = 1) {
  Field x{sec, key};
  x.num = f;
  x.check = c;
  x.to_si = si;
  x.count = count;
  return x;
}

#define N1(sec, key, member, check) num(sec, key, [](Scenario6& s) { return &s.member; }, check)
#define NU(sec, key, member, check, si) num(sec, key, [](Scenario6& s) { return &s.member; }, check, si)
#define A3(sec, key, member, check, si) num(sec, key, [](Scenario6& s) { return s.member.data(); }, check, si, 3)
#define A6(sec, key, member, check, si) num(sec, key, [](Scenario6& s) { return s.member.data(); }, check, si, 6)

const std::vector<Field>& fields() {
  static const std::vector<Field> f = [] {
    std::vector<Field> v = {
        N1("run", "control_rate", control_rate_hz, positive),
        N1("run", "duration", duration_s, positive),
        N1("run", "physics_step", physics_step_s, positive),
        A6("arm", "start_q_deg", start_q_rad, any, kDeg),
        A6("arm", "armature_kgm2", armature_kgm2, non_negative, 1),
        A6("arm", "joint_damping_Nms", joint_damping_Nms, non_negative, 1),
        A6("arm", "joint_friction_Nm", joint_friction_Nm, non_negative, 1),
        A3("tool", "xyz_m", tool_xyz_m, any, 1),
        A3("tool", "rpy_deg", tool_rpy_rad, any, kDeg),
        N1("tool", "holder_mass_kg", holder_mass_kg, positive),
        N1("tool", "peg_mass_kg", peg_mass_kg, positive),
        N1("tool", "peg_length_m", peg_length_m, positive),
        N1("tool", "peg_diameter_m", peg_diameter_m, positive),
        N1("tool", "spring_N_per_m", spring_N_per_m, positive),
        N1("tool", "spring_damping_Ns_per_m", spring_damping_Ns_per_m, non_negative),
        N1("tool", "spring_travel_m", spring_travel_m, positive),
        N1("ft", "noise_N", noise_N, non_negative),
        N1("ft", "noise_Nm", noise_Nm, non_negative),
        A3("ft", "bias_N", bias_N, any, 1),
        A3("ft", "bias_Nm", bias_Nm, any, 1),
        N1("ft", "counts_per_N", counts_per_N, non_negative),
        N1("ft", "counts_per_Nm", counts_per_Nm, non_negative),
        N1("servo", "bandwidth_hz", bandwidth_hz, positive),
        N1("servo", "damping_ratio", damping_ratio, positive),
        A6("servo", "velocity_limit_deg_s", velocity_limit_rad_s, positive, kDeg),
        A6("servo", "torque_limit_Nm", torque_limit_Nm, positive, 1),
        NU("servo", "following_error_deg", following_error_rad, positive, kDeg),
        A6("servo", "kP_Nm_per_rad", kP_Nm_per_rad, non_negative, 1),
        A6("servo", "kD_Nms_per_rad", kD_Nms_per_rad, non_negative, 1),
        A3("ntrfc", "K_F_lin_in_per_lbf_s", K_F_lin_m_per_Ns, non_positive, kKF),
        A3("ntrfc", "K_F_ang_rad_per_Nms", K_F_ang_rad_per_Nms, non_positive, 1),
        N1("ntrfc", "deadband_N", deadband_N, non_negative),
        N1("ntrfc", "deadband_Nm", deadband_Nm, non_negative),
        N1("ntrfc", "lowpass_hz", lowpass_hz, non_negative),
        N1("ntrfc", "sigma_threshold", sigma_threshold, positive),
        N1("ntrfc", "lambda_max", lambda_max, non_negative),
        A3("operator", "linear_in_per_s", linear_m_per_s, any, kMetrePerInch),
        A3("operator", "linear_start_s", linear_start_s, non_negative, 1),
        A3("operator", "angular_deg_per_s", angular_rad_per_s, any, kDeg),
        A3("operator", "angular_start_s", angular_start_s, non_negative, 1),
        N1("operator", "ramp_s", ramp_s, non_negative),
        N1("operator", "hold_s", hold_s, non_negative),
        N1("phantom", "scale_per_s", phantom_scale_per_s, positive),
        N1("phantom", "reflect_scale", reflect_scale, non_negative),
        N1("phantom", "hand_N_per_m", hand_N_per_m, positive),
        N1("phantom", "hand_damping_Ns_per_m", hand_damping_Ns_per_m, non_negative),
        N1("phantom", "stylus_mass_kg", stylus_mass_kg, positive),
        A3("environment", "corner_gap_m", corner_gap_m, non_negative, 1),
        N1("environment", "contact_timeconst_s", contact_timeconst_s, positive),
        N1("environment", "contact_dampratio", contact_dampratio, positive),
        N1("environment", "friction", friction, non_negative),
        N1("environment", "hole_depth_m", hole_depth_m, positive),
        N1("environment", "approach_gap_m", approach_gap_m, non_negative),
        N1("environment", "misalign_deg", misalign_deg, any),
        N1("environment", "offset_m", offset_m, any),
        N1("supervisor", "contact_force_max_N", contact_force_max_N, positive),
        N1("supervisor", "contact_moment_max_Nm", contact_moment_max_Nm, positive),
        N1("supervisor", "master_timeout_ms", master_timeout_ms, positive),
        N1("supervisor", "hold_ramp_ms", hold_ramp_ms, positive),
        N1("supervisor", "ft_frozen_ms", ft_frozen_ms, positive),
        N1("supervisor", "ft_range_N", ft_range_N, positive),
        N1("supervisor", "ft_range_Nm", ft_range_Nm, positive),
        N1("supervisor", "following_error_deg", sup_following_error_deg, positive),
    };
    Field x{"run", "scalar"};
    x.text = [](Scenario6& s, const std::string& w) {
      if (w == "double") s.scalar = ScalarKind::kDouble;
      else if (w == "float") s.scalar = ScalarKind::kFloat;
      else return false;
      return true;
    };
    x.choices = "\"double\" or \"float\"";
    v.push_back(x);
    x = Field{"run", "seed"};
    x.integer = [](Scenario6& s, long long n) { s.seed = static_cast<std::uint64_t>(n); return n; };
    v.push_back(x);
    x = Field{"ft", "tare"};
    x.flag = [](Scenario6& s) { return &s.tare; };
    v.push_back(x);
    x = Field{"servo", "mode"};
    x.text = [](Scenario6& s, const std::string& w) {
      if (w == "csp") s.servo_mode = ServoMode::kCsp;
      else if (w == "torque") s.servo_mode = ServoMode::kTorque;
      else return false;
      return true;
    };
    x.choices = "\"csp\" or \"torque\"";
    v.push_back(x);
    x = Field{"ntrfc", "payload_compensation"};
    x.flag = [](Scenario6& s) { return &s.payload_compensation; };
    v.push_back(x);
    x = Field{"operator", "master"};
    x.text = [](Scenario6& s, const std::string& w) {
      if (w == "scripted") s.master = MasterKind::kScripted;
      else if (w == "phantom") s.master = MasterKind::kPhantom;
      else return false;
      return true;
    };
    x.choices = "\"scripted\" or \"phantom\"";
    v.push_back(x);
    x = Field{"environment", "kind"};
    x.text = [](Scenario6& s, const std::string& w) {
      if (w == "none") s.environment = Environment6::kNone;
      else if (w == "corner") s.environment = Environment6::kCorner;
      else if (w == "hole") s.environment = Environment6::kHole;
      else return false;
      return true;
    };
    x.choices = "\"none\", \"corner\" or \"hole\"";
    v.push_back(x);
    x = Field{"environment", "hole_clearance_m"};
    x.list = [](Scenario6& s) { return &s.hole_clearance_m; };
    v.push_back(x);
    x = Field{"supervisor", "ft_stale_ticks"};
    x.integer = [](Scenario6& s, long long n) { s.ft_stale_ticks = static_cast<int>(std::min(n, 60001LL)); return n; };
    v.push_back(x);
    x = Field{"supervisor", "overruns_in_row"};
    x.integer = [](Scenario6& s, long long n) { s.overruns_in_row = static_cast<int>(std::min(n, 60001LL)); return n; };
    v.push_back(x);
    x = Field{"environment", "hole_index"};
    x.integer = [](Scenario6& s, long long n) { s.hole_index = static_cast<int>(n); return static_cast<long long>(s.hole_index); };
    v.push_back(x);
    return v;
  }();
  return f;
}

#undef N1
#undef NU
#undef A3
#undef A6

std::string name_of(const Field& f) { return std::string(f.section) + "." + f.key; }

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string read_number(const toml::node& node, const Field& f, double& out) {
  if (!node.is_integer() && !node.is_floating_point()) return "must be a number";
  const double v = node.value<double>().value_or(NAN);
  if (!std::isfinite(v)) return "must be finite (got " + fmt(v) + ")";
  if (const char* why = f.check(v)) return std::string(why) + " (got " + fmt(v) + ")";
  out = v * f.to_si;
  return "";
}

// Reads one field from its node into s. "" on success, otherwise the reason.
std::string read_field(const Field& f, const toml::node& node, Scenario6& s) {
  if (f.num && f.count == 1) return read_number(node, f, *f.num(s));
  if (f.num) {
    const toml::array* a = node.as_array();
    if (!a || static_cast<int>(a->size()) != f.count)
      return "must be an array of " + std::to_string(f.count) + " numbers";
    for (int i = 0; i < f.count; ++i) {
      const std::string why = read_number(*a->get(static_cast<size_t>(i)), f, f.num(s)[i]);
      if (!why.empty()) return "element " + std::to_string(i) + " " + why;
    }
    return "";
  }
  if (f.list) {
    const toml::array* a = node.as_array();
    if (!a || a->empty() || a->size() > 8) return "must be an array of 1 to 8 numbers";
    std::vector<double>& out = *f.list(s);
    out.assign(a->size(), 0);
    for (size_t i = 0; i < a->size(); ++i) {
      Field g = f;
      g.check = positive;
      const std::string why = read_number(*a->get(i), g, out[i]);
      if (!why.empty()) return "element " + std::to_string(i) + " " + why;
    }
    return "";
  }
  if (f.flag) {
    if (!node.is_boolean()) return "must be true or false";
    *f.flag(s) = node.value<bool>().value_or(false);
    return "";
  }
  if (f.integer) {
    if (!node.is_integer()) return "must be an integer";
    const long long n = node.value<long long>().value_or(-1);
    if (n < 0 || n > 0x7fffffff) return "must be in 0..2147483647 (got " + std::to_string(n) + ")";
    f.integer(s, n);
    return "";
  }
  if (!node.is_string()) return std::string("must be a string: ") + f.choices;
  const std::string v = node.value<std::string>().value_or("");
  if (!f.text(s, v)) return std::string("must be ") + f.choices + " (got \"" + v + "\")";
  return "";
}

}  // namespace

std::vector<std::string> scenario_6dof_fields() {
  std::vector<std::string> out;
  for (const auto& f : fields()) out.push_back(name_of(f));
  return out;
}

std::string validate_scenario_6dof(const Scenario6& s) {
  const double dt = s.dt_s();
  if (s.physics_step_s > dt * (1 + 1e-12)) return "run.physics_step: must not exceed the control period 1/run.control_rate = " + fmt(dt) + " s";
  const double ratio = dt / s.physics_step_s;
  if (std::abs(ratio - std::round(ratio)) > 1e-6) return "run.physics_step: must divide the control period " + fmt(dt) + " s";
  if (s.duration_s * s.control_rate_hz > 1e7) return "run.duration: more than 1e7 control ticks (duration * control_rate)";
  if (s.bandwidth_hz * 2 * 3.14159265358979323846 * s.physics_step_s > 0.3)
    return "servo.bandwidth_hz: too high for run.physics_step (2 pi bandwidth * step must be <= 0.3)";
  if (s.peg_length_m <= s.peg_diameter_m) return "tool.peg_length_m: must exceed tool.peg_diameter_m";
  if (s.environment == Environment6::kHole) {
    if (s.hole_clearance_m.empty()) return "environment.hole_clearance_m: a hole board needs at least one hole";
    if (s.hole_index >= static_cast<int>(s.hole_clearance_m.size()))
      return "environment.hole_index: " + std::to_string(s.hole_index) + " is past the last hole (" +
             std::to_string(s.hole_clearance_m.size()) + " holes)";
    for (double c : s.hole_clearance_m) {
      if (s.peg_diameter_m + c > 0.04) return "environment.hole_clearance_m: holes wider than 40 mm do not fit the board's 50 mm pitch";
    }
  }
  for (int i = 0; i < 6; ++i) {
    const double q = s.start_q_rad[static_cast<size_t>(i)];
    static const double lo[6] = {-4.537856, -2.356194, -2.356194, -3.141593, -1.570796, -3.141593};
    static const double hi[6] = {0.523599, 2.356194, 2.356194, 3.141593, 1.570796, 3.141593};
    if (q < lo[i] || q > hi[i])
      return "arm.start_q_deg: joint " + std::to_string(i + 1) + " at " + fmt(q / kDeg) + " deg is outside its range [" +
             fmt(lo[i] / kDeg) + ", " + fmt(hi[i] / kDeg) + "]";
  }
  if (s.master_timeout_ms * 1e-3 * s.control_rate_hz > 60000) return "supervisor.master_timeout_ms: more than 60000 control ticks";
  if (s.ft_frozen_ms * 1e-3 * s.control_rate_hz > 60000) return "supervisor.ft_frozen_ms: more than 60000 control ticks";
  if (s.ft_stale_ticks < 1 || s.ft_stale_ticks > 60000) return "supervisor.ft_stale_ticks: must be in 1..60000";
  if (s.overruns_in_row < 1 || s.overruns_in_row > 60000) return "supervisor.overruns_in_row: must be in 1..60000";
  if (s.master == MasterKind::kPhantom) {
    for (int i = 0; i < 3; ++i) {
      if (s.angular_rad_per_s[static_cast<size_t>(i)] != 0)
        return "operator.angular_deg_per_s: the phantom master has three encoders (translation only)";
    }
  }
  return "";
}

Scenario6Load load_scenario_6dof(const std::string& path, const std::vector<std::string>& overrides) {
  Scenario6Load out;
  auto fail = [&](const std::string& where, const std::string& msg) {
    out.ok = false;
    out.error = board::one_line(where + ": " + msg);
    return out;
  };

  // Where each field's value came from (the file or a command-line override), for messages.
  toml::table doc;
  std::map<std::string, std::string> origin;
  std::string why = load_document(path, overrides, scenario_6dof_fields(), doc, origin);
  if (!why.empty()) {
    out.error = board::one_line(why);
    return out;
  }
  // Fields absent from the file keep the defaults of Scenario6 (docs/sim-6dof.md lists them).
  Scenario6 s;
  s.source = path;
  for (const auto& f : fields()) {
    const std::string name = name_of(f);
    const toml::node* node = doc[f.section][f.key].node();
    if (!node) continue;
    why = read_field(f, *node, s);
    if (!why.empty()) return fail(origin.count(name) ? origin[name] : path, name + ": " + why);
  }
  why = validate_scenario_6dof(s);
  if (!why.empty()) {
    const std::string field = why.substr(0, why.find_first_of(" :"));
    return fail(origin.count(field) ? origin[field] : path, why);
  }
  out.ok = true;
  out.scenario = s;
  return out;
}

}  // namespace ntrfc::sim
