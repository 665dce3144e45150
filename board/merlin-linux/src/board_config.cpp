#include "ntrfc/board/board_config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "ntrfc/board/one_line.hpp"

namespace ntrfc::board {

double JointConfig::counts_per_unit() const {
  const double per_turn = prismatic ? screw_lead_m : 2.0 * M_PI;
  return static_cast<double>(direction) * encoder_counts_per_rev * gear_ratio / per_turn;
}

int BoardConfig::ticks(double ms) const {
  const double t = std::ceil(ms * 1e-3 * control_rate_hz - 1e-9);
  return t < 1 ? 1 : static_cast<int>(t);
}

namespace {

std::string hex(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%03X", v);
  return b;
}

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

/// Reads typed, range-checked fields and remembers which keys each table has had read, so that
/// anything left over is reported as unknown. The first error wins.
class Reader {
 public:
  std::string error;

  bool ok() const { return error.empty(); }
  void fail(const std::string& field, const std::string& why) {
    if (error.empty()) error = field + ": " + why;
  }

  const toml::table* table(const toml::table& doc, const std::string& name) {
    const toml::node* n = doc.get(name);
    if (!n) {
      fail(name, "missing section");
      return nullptr;
    }
    if (!n->is_table()) {
      fail(name, "must be a table [" + name + "]");
      return nullptr;
    }
    return n->as_table();
  }

  const toml::node* node(const toml::table* t, const std::string& sec, const std::string& key, bool required) {
    used_[t].insert(key);
    if (!t) return nullptr;
    const toml::node* n = t->get(key);
    if (!n && required) fail(sec + "." + key, "missing");
    return n;
  }

  void number(const toml::table* t, const std::string& sec, const std::string& key, double& out, double lo, double hi,
              bool required = true) {
    const toml::node* n = node(t, sec, key, required);
    if (!n || !ok()) return;
    if (!n->is_integer() && !n->is_floating_point()) return fail(sec + "." + key, "must be a number");
    const double v = n->value<double>().value_or(NAN);
    if (!std::isfinite(v)) return fail(sec + "." + key, "must be finite");
    if (v < lo || v > hi) return fail(sec + "." + key, "must be in [" + fmt(lo) + ", " + fmt(hi) + "] (got " + fmt(v) + ")");
    out = v;
  }

  template <class Int>
  void integer(const toml::table* t, const std::string& sec, const std::string& key, Int& out, long long lo, long long hi,
               bool required = true) {
    const toml::node* n = node(t, sec, key, required);
    if (!n || !ok()) return;
    if (!n->is_integer()) return fail(sec + "." + key, "must be an integer");
    const long long v = n->value<long long>().value_or(0);
    if (v < lo || v > hi)
      return fail(sec + "." + key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " + std::to_string(v) + ")");
    out = static_cast<Int>(v);
  }

  void boolean(const toml::table* t, const std::string& sec, const std::string& key, bool& out, bool required = true) {
    const toml::node* n = node(t, sec, key, required);
    if (!n || !ok()) return;
    if (!n->is_boolean()) return fail(sec + "." + key, "must be true or false");
    out = n->value<bool>().value_or(false);
  }

  void text(const toml::table* t, const std::string& sec, const std::string& key, std::string& out, bool required = true) {
    const toml::node* n = node(t, sec, key, required);
    if (!n || !ok()) return;
    if (!n->is_string()) return fail(sec + "." + key, "must be a string");
    out = n->value<std::string>().value_or("");
  }

  /// A number or an array of `count` numbers (one per axis or joint).
  void numbers(const toml::table* t, const std::string& sec, const std::string& key, std::vector<double>& out, int count,
               double lo, double hi) {
    const toml::node* n = node(t, sec, key, true);
    if (!n || !ok()) return;
    const std::string field = sec + "." + key;
    out.clear();
    auto one = [&](const toml::node& e, const std::string& where) {
      if (!e.is_integer() && !e.is_floating_point()) return fail(where, "must be a number");
      const double v = e.value<double>().value_or(NAN);
      if (!std::isfinite(v) || v < lo || v > hi)
        return fail(where, "must be in [" + fmt(lo) + ", " + fmt(hi) + "] (got " + fmt(v) + ")");
      out.push_back(v);
    };
    if (const toml::array* a = n->as_array()) {
      if (static_cast<int>(a->size()) != count)
        return fail(field, "needs " + std::to_string(count) + " values, one per axis or joint (got " + std::to_string(a->size()) + ")");
      for (std::size_t i = 0; i < a->size() && ok(); ++i) one(*a->get(i), field + "[" + std::to_string(i) + "]");
    } else {
      one(*n, field);
      if (ok()) out.assign(static_cast<std::size_t>(count), out.front());
    }
  }

  /// Keys of `t` that were never asked for.
  void unknown(const toml::table* t, const std::string& sec) {
    if (!t || !ok()) return;
    for (const auto& [k, v] : *t) {
      if (!used_[t].count(std::string(k.str()))) return fail(sec + "." + std::string(k.str()), "unknown field");
    }
  }

 private:
  std::map<const toml::table*, std::set<std::string>> used_;
};

void apply_overrides(toml::table& doc, const std::vector<std::string>& overrides, std::string& error, std::set<std::string>& overridden) {
  for (const std::string& ov : overrides) {
    const auto eq = ov.find('=');
    const std::string key = ov.substr(0, eq);
    const auto dot = key.find('.');
    if (eq == std::string::npos || dot == std::string::npos) {
      error = "command line (--" + key + "): expected --section.field=value";
      return;
    }
    const std::string value = ov.substr(eq + 1);
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + value);
    } catch (const toml::parse_error&) {
      parsed = toml::table{{"v", value}};
    }
    // "joint[i].field" addresses the i-th [[joint]] table.
    const std::string sec_name = key.substr(0, dot);
    toml::table* sec = nullptr;
    const auto bracket = sec_name.find('[');
    if (bracket != std::string::npos && sec_name.back() == ']') {
      toml::array* arr = doc[sec_name.substr(0, bracket)].as_array();
      char* end = nullptr;
      const std::string idx = sec_name.substr(bracket + 1, sec_name.size() - bracket - 2);
      const long i = std::strtol(idx.c_str(), &end, 10);
      if (arr && !idx.empty() && *end == 0 && i >= 0 && static_cast<std::size_t>(i) < arr->size())
        sec = arr->get(static_cast<std::size_t>(i))->as_table();
    } else {
      sec = doc[sec_name].as_table();
    }
    if (!sec) {
      error = "command line (--" + key + "): " + key.substr(0, dot) + ": unknown section";
      return;
    }
    sec->insert_or_assign(key.substr(dot + 1), *parsed.get("v"));
    overridden.insert(key);
  }
}

}  // namespace

BoardConfigLoad load_board_config(const std::string& path, const std::vector<std::string>& overrides) {
  BoardConfigLoad out;
  toml::table doc;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    out.error = one_line(path + ": cannot read the file: " + std::strerror(errno));
    return out;
  }
  try {
    doc = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << path << ": line " << e.source().begin.line << ": " << e.description();
    out.error = one_line(os.str());
    return out;
  }
  std::string ov_error;
  std::set<std::string> overridden;  // a bad value given on the command line names the flag
  apply_overrides(doc, overrides, ov_error, overridden);
  if (!ov_error.empty()) {
    out.error = one_line(ov_error);
    return out;
  }

  BoardConfig c;
  c.source = path;
  Reader r;
  static const std::set<std::string> kSections = {"board", "can", "servo", "joint", "ntrfc", "servo_pd", "ft", "master", "supervisor", "log"};
  for (const auto& [k, v] : doc)
    if (!kSections.count(std::string(k.str()))) r.fail(std::string(k.str()), "unknown section");

  const toml::table* b = r.ok() ? r.table(doc, "board") : nullptr;
  r.text(b, "board", "model", c.model);
  if (r.ok() && c.model != "1p")
    r.fail("board.model", "must be \"1p\" (got \"" + c.model + "\"; the 6-dof board is not built yet)");
  r.number(b, "board", "control_rate", c.control_rate_hz, 10, 10000);
  r.number(b, "board", "duration", c.duration_s, 0, 1e6);
  r.integer(b, "board", "rt_priority", c.rt_priority, 1, 99);
  r.boolean(b, "board", "lock_memory", c.lock_memory);
  r.unknown(b, "board");

  const toml::table* can = r.ok() ? r.table(doc, "can") : nullptr;
  r.text(can, "can", "interface", c.can_interface);
  if (r.ok() && (c.can_interface.empty() || c.can_interface.size() > 15))
    r.fail("can.interface", "must be an interface name of 1 to 15 characters");
  r.integer(can, "can", "rcvbuf_bytes", c.rcvbuf_bytes, 0, 64 << 20);
  r.unknown(can, "can");

  const toml::table* sv = r.ok() ? r.table(doc, "servo") : nullptr;
  r.integer(sv, "servo", "heartbeat_producer_ms", c.heartbeat_producer_ms, 1, 10000);
  r.integer(sv, "servo", "heartbeat_timeout_ms", c.heartbeat_timeout_ms, 1, 60000);
  r.integer(sv, "servo", "response_timeout_ms", c.response_timeout_ms, 1, 60000);
  r.integer(sv, "servo", "velocity_window", c.velocity_window, 1, 16);
  r.unknown(sv, "servo");
  if (r.ok() && c.heartbeat_timeout_ms <= c.heartbeat_producer_ms)
    r.fail("servo.heartbeat_timeout_ms", "must exceed servo.heartbeat_producer_ms (" + std::to_string(c.heartbeat_producer_ms) + ")");
  if (r.ok() && 1000.0 / c.control_rate_hz != std::floor(1000.0 / c.control_rate_hz))
    r.fail("board.control_rate", "must give a whole number of milliseconds per period (CiA 402 interpolation period 0x60C2)");

  // [[joint]]
  if (r.ok()) {
    const toml::node* jn = doc.get("joint");
    const toml::array* ja = jn ? jn->as_array() : nullptr;
    if (!ja || !ja->is_array_of_tables()) {
      r.fail("joint", "missing: one [[joint]] table per joint");
    } else if (static_cast<int>(ja->size()) != c.joint_count()) {
      r.fail("joint", "model \"" + c.model + "\" needs " + std::to_string(c.joint_count()) + " [[joint]] tables (got " +
                          std::to_string(ja->size()) + ")");
    } else {
      std::set<int> nodes;
      for (std::size_t i = 0; i < ja->size() && r.ok(); ++i) {
        const toml::table* t = ja->get(i)->as_table();
        const std::string sec = "joint[" + std::to_string(i) + "]";
        JointConfig j;
        std::string type;
        r.text(t, sec, "name", j.name);
        r.integer(t, sec, "node", j.node, 1, 127);
        r.text(t, sec, "type", type);
        if (r.ok() && type != "revolute" && type != "prismatic")
          r.fail(sec + ".type", "must be \"revolute\" or \"prismatic\" (got \"" + type + "\")");
        j.prismatic = type == "prismatic";
        r.number(t, sec, "encoder_counts_per_rev", j.encoder_counts_per_rev, 1, 1e9);
        r.number(t, sec, "gear_ratio", j.gear_ratio, 1e-3, 1e5);
        if (j.prismatic) r.number(t, sec, "screw_lead", j.screw_lead_m, 1e-6, 1);
        r.integer(t, sec, "direction", j.direction, -1, 1);
        if (r.ok() && j.direction == 0) r.fail(sec + ".direction", "must be 1 or -1");
        r.integer(t, sec, "zero_counts", j.zero_counts, -2147483647LL, 2147483647LL);
        r.number(t, sec, "min", j.min, -1e3, 1e3);
        r.number(t, sec, "max", j.max, -1e3, 1e3);
        r.number(t, sec, "max_rate", j.max_rate, 1e-9, 1e3);
        r.unknown(t, sec);
        if (r.ok() && !(j.min < j.max)) r.fail(sec + ".min", "must be below " + sec + ".max (" + fmt(j.max) + ")");
        if (r.ok() && !nodes.insert(j.node).second)
          r.fail(sec + ".node", "node id " + std::to_string(j.node) + " is used by another joint");
        // The joint's range must fit in the amplifier's 32-bit position.
        if (r.ok()) {
          const double cpu = std::fabs(j.counts_per_unit());
          const double reach = std::fmax(std::fabs(j.min), std::fabs(j.max)) * cpu + std::fabs(static_cast<double>(j.zero_counts));
          if (reach > 2147483647.0) r.fail(sec + ".max", "the range exceeds the 32-bit encoder position at this scaling");
        }
        c.joints.push_back(j);
      }
    }
  }

  const toml::table* n = r.ok() ? r.table(doc, "ntrfc") : nullptr;
  const int nc = c.cart_axes(), nj = c.joint_count();
  r.numbers(n, "ntrfc", "k_F", c.k_F, nc, -1e3, 0);
  r.numbers(n, "ntrfc", "rate_scale", c.rate_scale, nc, 0, 1e3);
  r.numbers(n, "ntrfc", "deadband", c.deadband, nc, 0, 1e4);
  r.number(n, "ntrfc", "lpf_cutoff_hz", c.lpf_cutoff_hz, 0, 1e4);
  r.unknown(n, "ntrfc");
  if (r.ok() && c.lpf_cutoff_hz >= c.control_rate_hz / 2)
    r.fail("ntrfc.lpf_cutoff_hz", "must be below half the control rate (" + fmt(c.control_rate_hz / 2) + " Hz)");

  const toml::table* pd = r.ok() ? r.table(doc, "servo_pd") : nullptr;
  r.numbers(pd, "servo_pd", "kP", c.kP, nj, 0, 1e9);
  r.numbers(pd, "servo_pd", "kD", c.kD, nj, 0, 1e9);
  r.unknown(pd, "servo_pd");

  const toml::table* ft = r.ok() ? r.table(doc, "ft") : nullptr;
  r.integer(ft, "ft", "base_id", c.ft_base_id, 0, 0x7F);
  r.integer(ft, "ft", "axis", c.ft_axis, 0, 5);
  std::string cal;
  r.text(ft, "ft", "calibration", cal);
  if (r.ok() && cal != "bus" && cal != "config")
    r.fail("ft.calibration", "must be \"bus\" (read from the sensor) or \"config\" (ft.matrix and the counts)");
  c.ft_calibration_from_bus = cal == "bus";
  if (r.ok() && !c.ft_calibration_from_bus) {
    std::vector<double> flat;
    r.numbers(ft, "ft", "matrix", flat, 36, -1e9, 1e9);
    for (std::size_t i = 0; i < flat.size(); ++i) c.ft_matrix[i / 6][i % 6] = static_cast<float>(flat[i]);
    r.integer(ft, "ft", "counts_per_force", c.ft_counts_per_force, 1, 0xFFFFFFFFLL);
    r.integer(ft, "ft", "counts_per_torque", c.ft_counts_per_torque, 1, 0xFFFFFFFFLL);
  }
  r.integer(ft, "ft", "stale_ticks", c.ft_stale_ticks, 1, 1000);
  r.boolean(ft, "ft", "tare", c.ft_tare);
  r.unknown(ft, "ft");

  const toml::table* m = r.ok() ? r.table(doc, "master") : nullptr;
  r.integer(m, "master", "base_id", c.master_base_id, 0, 0x7FC);
  r.integer(m, "master", "timeout_ms", c.master_timeout_ms, 1, 10000);
  r.integer(m, "master", "axis", c.master_axis, 0, 5);
  r.boolean(m, "master", "reflect", c.master_reflect);
  r.boolean(m, "master", "station_control", c.master_station_control, false);
  r.integer(m, "master", "control_timeout_ms", c.master_control_timeout_ms, 1, 10000, false);
  r.unknown(m, "master");

  const toml::table* su = r.ok() ? r.table(doc, "supervisor") : nullptr;
  r.number(su, "supervisor", "contact_force_max", c.contact_force_max, 1e-3, 1e5);
  r.number(su, "supervisor", "following_error_max", c.following_error_max, 1e-6, 10);
  r.number(su, "supervisor", "ft_range", c.ft_range, 1e-3, 1e6);
  r.integer(su, "supervisor", "ft_frozen_ms", c.ft_frozen_ms, 1, 60000);
  r.integer(su, "supervisor", "overruns_in_row", c.overruns_in_row, 1, 1000);
  r.integer(su, "supervisor", "hold_ramp_ms", c.hold_ramp_ms, 1, 10000);
  r.number(su, "supervisor", "xddot_max", c.xddot_max, 1e-6, 1e6);
  r.number(su, "supervisor", "thetaddot_max", c.thetaddot_max, 1e-6, 1e6);
  r.unknown(su, "supervisor");

  const toml::table* lg = r.ok() ? r.table(doc, "log") : nullptr;
  r.text(lg, "log", "pcap", c.log_pcap);
  r.text(lg, "log", "candump", c.log_candump);
  r.unknown(lg, "log");

  // Identifier clashes between the devices on one bus.
  if (r.ok()) {
    const std::uint32_t ft_lo = static_cast<std::uint32_t>(c.ft_base_id) << 4, ft_hi = ft_lo + 0xF;
    auto clashes = [&](std::uint32_t id) { return id >= ft_lo && id <= ft_hi; };
    const std::uint32_t master_frames = c.master_station_control ? 4 : 3;
    for (std::uint32_t k = 0; k < master_frames; ++k)
      if (clashes(c.master_base_id + k))
        r.fail("master.base_id", "its frames (" + hex(c.master_base_id) + "..+" + std::to_string(master_frames - 1) +
                                     ") overlap the F/T sensor's identifiers");
    for (const auto& j : c.joints)
      for (std::uint32_t base : {0x080u, 0x180u, 0x200u, 0x580u, 0x600u, 0x700u})
        if (r.ok() && (clashes(base + j.node) || (base + j.node >= c.master_base_id && base + j.node < c.master_base_id + master_frames)))
          r.fail("ft.base_id", "an identifier of the F/T sensor or the master link is also a CANopen identifier of node " +
                                   std::to_string(j.node));
  }

  if (!r.ok()) {
    const std::string field = r.error.substr(0, r.error.find(':'));
    out.error = one_line((overridden.count(field) ? "command line (--" + field + ")" : path) + ": " + r.error);
    return out;
  }
  out.ok = true;
  out.config = c;
  return out;
}

}  // namespace ntrfc::board
