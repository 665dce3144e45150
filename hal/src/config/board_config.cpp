#include "ntrfc/config/board_config.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

namespace ntrfc::config {

double JointConfig::counts_per_unit() const {
  const double per_turn = prismatic ? screw_lead_m : 2.0 * M_PI;
  return static_cast<double>(direction) * encoder_counts_per_rev * gear_ratio / per_turn;
}

BoardConfig::BoardConfig() { ft_matrix.fill(std::numeric_limits<double>::quiet_NaN()); }

const std::vector<std::string>& board_models() {
  static const std::vector<std::string> m = [] {
    std::vector<std::string> v;
    for (const ArmDescription& a : arms()) v.push_back(a.name);
    return v;
  }();
  return m;
}

const ArmDescription& BoardConfig::arm() const {
  return arms()[model >= 0 && static_cast<std::size_t>(model) < arms().size() ? static_cast<std::size_t>(model) : 0];
}

const char* BoardConfig::model_name() const {
  return model >= 0 && static_cast<std::size_t>(model) < board_models().size() ? board_models()[static_cast<std::size_t>(model)].c_str()
                                                                                 : "?";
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

Schema<JointConfig> joint_schema() {
  Schema<JointConfig> s("[[joint]]");
  s.text("", "name", &JointConfig::name, "the joint's name (for messages)").required = true;
  s.integer("", "node", &JointConfig::node, 1, 127, "", "CANopen node id of the joint's amplifier").required = true;
  s.choice_at("", "type", {"revolute", "prismatic"}, [](JointConfig& j, int i) { j.prismatic = i == 1; },
              [](const JointConfig& j) { return j.prismatic ? 1 : 0; }, "revolute joints are in rad, prismatic ones in m")
      .required = true;
  s.number("", "encoder_counts_per_rev", &JointConfig::encoder_counts_per_rev, "counts", Range::closed(1, 1e9),
           "motor encoder counts per motor revolution")
      .required = true;
  s.number("", "gear_ratio", &JointConfig::gear_ratio, "", Range::closed(1e-3, 1e5),
           "motor revolutions per joint revolution (or per screw turn)")
      .required = true;
  s.number("", "screw_lead", &JointConfig::screw_lead_m, "m", Range::closed(1e-6, 1), "prismatic joints: travel per screw turn");
  s.integer("", "direction", &JointConfig::direction, -1, 1, "", "1, or -1 when the encoder counts against the joint's + direction")
      .required = true;
  s.integer("", "zero_counts", &JointConfig::zero_counts, -2147483647LL, 2147483647LL, "counts", "encoder reading at joint position 0")
      .required = true;
  s.number("", "min", &JointConfig::min, "rad or m", Range::closed(-1e3, 1e3), "position limit, low").required = true;
  s.number("", "max", &JointConfig::max, "rad or m", Range::closed(-1e3, 1e3), "position limit, high").required = true;
  s.number("", "max_rate", &JointConfig::max_rate, "rad/s or m/s", Range::closed(1e-9, 1e3), "rate limit").required = true;
  return s;
}

std::string validate(const BoardConfig& c) {
  if (c.joint_count() != 1)
    return "board.model: the Linux board runs the 1p model so far (\"" + std::string(c.model_name()) +
           "\": the 6-dof board over CAN is issue 13)";
  if (c.can_interface.empty() || c.can_interface.size() > 15) return "can.interface: must be an interface name of 1 to 15 characters";
  if (c.heartbeat_timeout_ms <= c.heartbeat_producer_ms)
    return "servo.heartbeat_timeout_ms: must exceed servo.heartbeat_producer_ms (" + std::to_string(c.heartbeat_producer_ms) + ")";
  if (1000.0 / c.control_rate_hz != std::floor(1000.0 / c.control_rate_hz))
    return "board.control_rate: must give a whole number of milliseconds per period (CiA 402 interpolation period 0x60C2)";
  if (static_cast<int>(c.joints.size()) != c.joint_count())
    return "joint: model \"" + std::string(c.model_name()) + "\" needs " + std::to_string(c.joint_count()) +
           " [[joint]] tables (got " + std::to_string(c.joints.size()) + ")";
  std::set<int> nodes;
  for (std::size_t i = 0; i < c.joints.size(); ++i) {
    const JointConfig& j = c.joints[i];
    const std::string sec = "joint[" + std::to_string(i) + "]";
    if (j.prismatic && !(j.screw_lead_m > 0)) return sec + ".screw_lead: missing (a prismatic joint needs its screw lead)";
    if (j.direction == 0) return sec + ".direction: must be 1 or -1";
    if (!(j.min < j.max)) return sec + ".min: must be below " + sec + ".max (" + fmt(j.max) + ")";
    if (!nodes.insert(j.node).second) return sec + ".node: node id " + std::to_string(j.node) + " is used by another joint";
    // The joint's range must fit in the amplifier's 32-bit position.
    const double reach = std::fmax(std::fabs(j.min), std::fabs(j.max)) * std::fabs(j.counts_per_unit()) +
                         std::fabs(static_cast<double>(j.zero_counts));
    if (reach > 2147483647.0) return sec + ".max: the range exceeds the 32-bit encoder position at this scaling";
  }
  if (c.lpf_cutoff_hz >= c.control_rate_hz / 2)
    return "ntrfc.lpf_cutoff_hz: must be below half the control rate (" + fmt(c.control_rate_hz / 2) + " Hz)";
  if (!c.ft_calibration_from_bus) {
    for (double v : c.ft_matrix)
      if (std::isnan(v)) return "ft.matrix: missing (ft.calibration = \"config\" needs the 36 elements)";
  }
  // Identifier clashes between the devices on one bus.
  const std::uint32_t ft_lo = static_cast<std::uint32_t>(c.ft_base_id) << 4, ft_hi = ft_lo + 0xF;
  auto clashes = [&](std::uint32_t id) { return id >= ft_lo && id <= ft_hi; };
  const std::uint32_t master_frames = c.master_station_control ? 4 : 3;
  for (std::uint32_t k = 0; k < master_frames; ++k)
    if (clashes(c.master_base_id + k))
      return "master.base_id: its frames (" + hex(c.master_base_id) + "..+" + std::to_string(master_frames - 1) +
             ") overlap the F/T sensor's identifiers";
  for (const auto& j : c.joints)
    for (std::uint32_t base : {0x080u, 0x180u, 0x200u, 0x580u, 0x600u, 0x700u})
      if (clashes(base + j.node) || (base + j.node >= c.master_base_id && base + j.node < c.master_base_id + master_frames))
        return "ft.base_id: an identifier of the F/T sensor or the master link is also a CANopen identifier of node " +
               std::to_string(j.node);
  return "";
}

Schema<BoardConfig> make_schema() {
  using C = BoardConfig;
  Schema<C> s("board config");
  auto axes = [](const C& c) { return c.cart_axes(); };
  auto joints = [](const C& c) { return c.joint_count(); };
  s.choice("board", "model", &C::model, board_models(), "the arm the board runs, from the registry (firmware/include/ntrfc/arms.hpp); the Linux board runs 1p so far").required = true;
  s.number("board", "control_rate", &C::control_rate_hz, "Hz", Range::closed(10, 10000),
           "control rate; a whole number of ms per period (the amplifiers' interpolation period)")
      .required = true;
  s.number("board", "duration", &C::duration_s, "s", Range::closed(0, 1e6), "stop after this long running; 0: until SIGINT/SIGTERM")
      .required = true;
  s.integer("board", "rt_priority", &C::rt_priority, 1, 99, "", "SCHED_FIFO priority of the control loop").required = true;
  s.flag("board", "lock_memory", &C::lock_memory, "mlockall before the loop").required = true;
  s.text("can", "interface", &C::can_interface, "SocketCAN interface (1 to 15 characters)").required = true;
  s.integer("can", "rcvbuf_bytes", &C::rcvbuf_bytes, 0, 64 << 20, "B", "socket receive buffer (SO_RCVBUFFORCE); 0: the kernel's")
      .required = true;
  s.integer("servo", "heartbeat_producer_ms", &C::heartbeat_producer_ms, 1, 10000, "ms", "written to each drive's 0x1017").required = true;
  s.integer("servo", "heartbeat_timeout_ms", &C::heartbeat_timeout_ms, 1, 60000, "ms", "a drive silent this long: fault").required = true;
  s.integer("servo", "response_timeout_ms", &C::response_timeout_ms, 1, 60000, "ms", "boot-up, each SDO, each enable step")
      .required = true;
  s.integer("servo", "velocity_window", &C::velocity_window, 1, 16, "samples", "positions apart in the velocity estimate").required = true;
  s.per_axis("ntrfc", "k_F", &C::k_F, axes, "m/(N s) or rad/(N m s)", Range::closed(-1e3, 0), "FMA gain per Cartesian axis (< 0)")
      .required = true;
  s.per_axis("ntrfc", "rate_scale", &C::rate_scale, axes, "", Range::closed(0, 1e3), "operator rate scale per axis").required = true;
  s.per_axis("ntrfc", "deadband", &C::deadband, axes, "N or N m", Range::closed(0, 1e4), "F/T deadband half-width per axis").required = true;
  s.number("ntrfc", "lpf_cutoff_hz", &C::lpf_cutoff_hz, "Hz", Range::closed(0, 1e4), "FMA low-pass corner; 0: off").required = true;
  s.per_axis("servo_pd", "kP", &C::kP, joints, "N/m or N m/rad", Range::closed(0, 1e9), "the firmware's PD per joint (effort-mode boards)")
      .required = true;
  s.per_axis("servo_pd", "kD", &C::kD, joints, "N s/m or N m s/rad", Range::closed(0, 1e9), "the firmware's PD per joint").required = true;
  s.integer("ft", "base_id", &C::ft_base_id, 0, 0x7F, "", "ATI Net CAN base id: identifiers base<<4 .. +15").required = true;
  s.integer("ft", "axis", &C::ft_axis, 0, 5, "", "the sensor axis a 1-axis model reads (0..5: Fx..Tz)").required = true;
  s.choice_at("ft", "calibration", {"bus", "config"}, [](C& c, int i) { c.ft_calibration_from_bus = i == 0; },
              [](const C& c) { return c.ft_calibration_from_bus ? 0 : 1; },
              "read the calibration from the sensor at bring-up, or take ft.matrix and the counts")
      .required = true;
  s.array("ft", "matrix", &C::ft_matrix, "", Range::closed(-1e9, 1e9), "calibration matrix, row-major (ft.calibration = \"config\")")
      .broadcast = true;
  s.integer("ft", "counts_per_force", &C::ft_counts_per_force, 1, 0xFFFFFFFFLL, "counts/N", "ft.calibration = \"config\"");
  s.integer("ft", "counts_per_torque", &C::ft_counts_per_torque, 1, 0xFFFFFFFFLL, "counts/(N m)", "ft.calibration = \"config\"");
  s.integer("ft", "stale_ticks", &C::ft_stale_ticks, 1, 1000, "ticks", "no new reading for longer: stale").required = true;
  s.flag("ft", "tare", &C::ft_tare, "take the first reading as the zero").required = true;
  s.integer("master", "base_id", &C::master_base_id, 0, 0x7FC, "", "master link identifiers base .. +2 (+3 with station control)")
      .required = true;
  s.integer("master", "timeout_ms", &C::master_timeout_ms, 1, 10000, "ms", "no command this long: the link is lost (holding)")
      .required = true;
  s.integer("master", "axis", &C::master_axis, 0, 5, "", "the master axis a 1-axis model reads").required = true;
  s.flag("master", "reflect", &C::master_reflect, "send force reflection frames").required = true;
  s.flag("master", "station_control", &C::master_station_control,
         "the station's CONTROL frames carry the emergency stop and reset; a stop waits for the reset");
  s.integer("master", "control_timeout_ms", &C::master_control_timeout_ms, 1, 10000, "ms", "CONTROL frames silent this long: emergency stop");
  s.number("supervisor", "contact_force_max", &C::contact_force_max, "N", Range::closed(1e-3, 1e5), "|F_M| above: protective stop")
      .required = true;
  s.number("supervisor", "following_error_max", &C::following_error_max, "rad or m", Range::closed(1e-6, 10), "|theta_C - theta_A| above: fault")
      .required = true;
  s.number("supervisor", "ft_range", &C::ft_range, "N", Range::closed(1e-3, 1e6), "|F_S| at or beyond: the sensor is saturated").required = true;
  s.integer("supervisor", "ft_frozen_ms", &C::ft_frozen_ms, 1, 60000, "ms", "an axis unchanged this long while moving: frozen")
      .required = true;
  s.integer("supervisor", "overruns_in_row", &C::overruns_in_row, 1, 1000, "", "deadline overruns in a row: fault").required = true;
  s.integer("supervisor", "hold_ramp_ms", &C::hold_ramp_ms, 1, 10000, "ms", "holding: the command ramps to zero within this").required = true;
  s.number("supervisor", "xddot_max", &C::xddot_max, "m/s^2 or rad/s^2", Range::closed(1e-6, 1e6), "rate of change of the summed command")
      .required = true;
  s.number("supervisor", "thetaddot_max", &C::thetaddot_max, "rad/s^2 or m/s^2", Range::closed(1e-6, 1e6), "joint acceleration limit")
      .required = true;
  s.text("log", "pcap", &C::log_pcap, "bus log as a pcap capture (\"\": none)").required = true;
  s.text("log", "candump", &C::log_candump, "bus log as candump lines (\"\": none)").required = true;
  static const Schema<JointConfig> rows = joint_schema();
  s.table_array("joint", &C::joints, rows, "one table per joint, in order");
  s.validate(validate);
  return s;
}

}  // namespace

const Schema<BoardConfig>& board_config_schema() {
  static const Schema<BoardConfig> s = make_schema();
  return s;
}

BoardConfigLoad load_board_config(const std::string& path, const std::vector<std::string>& overrides) {
  return board_config_schema().load_as<BoardConfigLoad>(path, overrides);
}

}  // namespace ntrfc::config
