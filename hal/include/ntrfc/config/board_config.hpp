// The Linux controller board's configuration (TOML, board/merlin-linux/config/*.toml): the CAN
// interface, the servo amplifiers' node ids and encoder scaling, the controller's gains and
// limits, the F/T sensor and the master link, real-time settings and bus logging. SI units.
// Declared once as a schema (board_config_schema(): every field's type, unit, range, default and
// doc), read once at start-up; the control loop sees plain values. Shared by the board and by
// host-sim's station, which answers on the bus the board's config describes.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ntrfc/arms.hpp"
#include "ntrfc/config/schema.hpp"

namespace ntrfc::config {

struct JointConfig {
  std::string name;
  std::uint8_t node = 1;            ///< CANopen node id of the joint's amplifier (1..127)
  bool prismatic = false;           ///< "prismatic" joints are in m, "revolute" in rad
  double encoder_counts_per_rev = 4096;  ///< motor encoder counts per motor revolution
  double gear_ratio = 1;            ///< motor revolutions per joint revolution (or per screw turn)
  double screw_lead_m = 0;          ///< prismatic: joint travel per screw turn, m
  int direction = 1;                ///< -1 when the encoder counts against the joint's + direction
  std::int32_t zero_counts = 0;     ///< encoder reading at joint position 0
  double min = 0, max = 0;          ///< position limits (rad or m)
  double max_rate = 0;              ///< rate limit (rad/s or m/s)

  /// Encoder counts per joint unit (rad or m), signed by direction.
  double counts_per_unit() const;
};

struct BoardConfig {
  std::string source;  ///< the file it came from, for messages

  // [board]
  int model = 0;                  ///< index into arms() (firmware/include/ntrfc/arms.hpp): "1p", the paper's device
  double control_rate_hz = 1000;
  double duration_s = 0;          ///< 0: run until SIGINT/SIGTERM
  int rt_priority = 80;           ///< SCHED_FIFO priority (1..99)
  bool lock_memory = true;        ///< mlockall

  // [can]
  std::string can_interface = "can0";
  int rcvbuf_bytes = 0;           ///< 0: the kernel's default receive buffer

  // [servo]
  int heartbeat_producer_ms = 50;
  int heartbeat_timeout_ms = 200;
  int response_timeout_ms = 100;
  int velocity_window = 8;

  std::vector<JointConfig> joints;

  // [ntrfc], one value per Cartesian axis of the model
  std::vector<double> k_F, rate_scale, deadband;
  double lpf_cutoff_hz = 0;       ///< the FMA low-pass corner (0: off)
  // [servo_pd], one value per joint: the firmware's PD (effort mode; CSP amps close their own loops)
  std::vector<double> kP, kD;

  // [ft]
  std::uint8_t ft_base_id = 1;
  int ft_axis = 0;                  ///< the sensor axis a 1-axis model reads (0..5: Fx..Tz)
  bool ft_calibration_from_bus = true;
  std::array<double, 36> ft_matrix;  ///< row-major, when not read from the bus (NaN: not given)
  std::uint32_t ft_counts_per_force = 1, ft_counts_per_torque = 1;
  int ft_stale_ticks = 2;
  bool ft_tare = true;              ///< take the first reading as the zero

  // [master]
  std::uint32_t master_base_id = 0x300;
  int master_timeout_ms = 20;
  int master_axis = 0;              ///< the master axis a 1-axis model reads
  bool master_reflect = true;       ///< send force reflection frames
  /// The station's CONTROL frames (base+3) carry the emergency stop and the reset request; a
  /// supervisor stop then waits for a reset instead of shutting down. Optional, default off.
  bool master_station_control = false;
  int master_control_timeout_ms = 100;  ///< CONTROL frames silent this long: emergency stop

  // [supervisor] (firmware/include/ntrfc/supervisor.hpp)
  double contact_force_max = 30;      ///< N: protective stop above
  double following_error_max = 0.02; ///< |theta_C - theta_A| (rad or m)
  double ft_range = 100;              ///< |F_S| at or beyond: the sensor is saturated (N)
  int ft_frozen_ms = 500;
  int overruns_in_row = 3;
  int hold_ramp_ms = 100;             ///< master lost: command to zero within this
  double xddot_max = 5;               ///< rate-of-change limit on the summed command (m/s^2 or rad/s^2)
  double thetaddot_max = 10;          ///< joint acceleration limit (rad/s^2 or m/s^2)

  // [log]
  std::string log_pcap, log_candump;

  BoardConfig();
  const char* model_name() const;
  /// The arm the board drives.
  const ArmDescription& arm() const;
  int joint_count() const { return arm().dof; }
  int cart_axes() const { return joint_count() == 1 ? 1 : 6; }
  double period_s() const { return 1.0 / control_rate_hz; }
  int ticks(double ms) const;
};

/// The names board.model takes: every arm of the registry.
const std::vector<std::string>& board_models();

struct BoardConfigLoad {
  bool ok = false;
  std::string error;  ///< one line: "FILE: field: reason"
  BoardConfig config;
  BoardConfig& value() { return config; }
};

/// The schema: every field, with its unit, range, default and doc (ntrfc-board --help-config).
const Schema<BoardConfig>& board_config_schema();

/// Reads and validates `path`; `overrides` are "section.field=value" or "joint[i].field=value".
BoardConfigLoad load_board_config(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace ntrfc::config
