// The 1P laboratory behind a CAN bus: the paper's 1P device and its environment (Plant1P), the
// joint's CiA 402 amplifier in CSP mode closing its position loop on the plant, the ATI F/T
// sensor reading the contact force, and the operator's station sending the scripted rate
// profile over the master link. Everything speaks the real frames, on three CanBus endpoints
// (SocketCAN sockets in ntrfc-sim, VirtualCanBus endpoints in tests), so ntrfc-board runs
// against it exactly as against the hardware.
//
// Time is the drive's: each SYNC the amplifier takes advances the plant one control period
// (a drive is slaved to SYNC), whatever the wall clock does. At each SYNC the amplifier
// reports the position sampled at that instant, then applies
//   f_A = kP (theta_C - L_A) + kD (theta_C' - L_A')   (theta_C' from successive targets)
// over the coming period (quick stop: the same loop holding the position where the quick stop
// found the joint, targets ignored; disabled: f_A = 0).
// The F/T sensor answers each request with the contact force at the current plant state; the
// station sends one rate command per station cycle (master.station_rate: by default every SYNC).
#pragma once

#include <cstdint>
#include <optional>

#include "ntrfc/config/board_config.hpp"
#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/sim/ati_ft_emulator.hpp"
#include "ntrfc/sim/cia402_drive_emulator.hpp"
#include "ntrfc/sim/netft_emulator.hpp"
#include "ntrfc/sim/plant_1p.hpp"
#include "ntrfc/sim/scenario_1p.hpp"

namespace ntrfc::sim {

/// The calibration the emulated sensor reports (a cross-coupled, well-conditioned matrix in SI
/// units, 1 gauge count = 1 mN or 0.01 mN m): the board reads it over the bus.
hal::ati::Calibration station_ft_calibration();

class Station1P {
 public:
  struct Buses {
    hal::CanBus& drive;
    hal::CanBus& ft;
    hal::CanBus& master;
    hal::DatagramLink* ft_net = nullptr;  ///< ft.kind = "netft": the sensor's UDP socket (a Net F/T emulator on it)
    hal::DatagramLink* master_net = nullptr;  ///< master.transport = "udp": the station's UDP socket
  };
  /// Bus layout and scaling from the board's config, physics and operator from the scenario.
  Station1P(const config::BoardConfig& board, const Scenario1P& scenario, Buses buses);

  /// Handle everything that has arrived (any number of SYNCs).
  void poll();

  double t_s() const { return static_cast<double>(drive_.syncs()) * dt_s_; }
  const Plant1P& plant() const { return plant_; }
  const Cia402DriveEmulator& drive() const { return drive_; }
  /// The drive has been told NMT stop after running (the board has shut down).
  bool board_stopped() const { return drive_.nmt_state() == hal::cia301::NmtState::kStopped && drive_.syncs() > 0; }
  std::uint64_t commands_sent() const { return seq_count_; }
  std::uint64_t reflections() const { return reflections_; }
  double last_reflection_N() const { return last_reflection_N_; }
  double peak_contact_force_N() const { return peak_force_N_; }

  // Fault injection (tests): the devices misbehave as hardware can.
  Cia402DriveEmulator& drive_emulator() { return drive_; }
  AtiFtEmulator& ft_emulator() { return ft_; }
  /// ft.kind = "netft": the Net F/T emulator, else nullptr.
  NetFtEmulator* netft_emulator() { return netft_ ? &*netft_ : nullptr; }
  /// The operator's station stops sending (cable pulled, station crashed).
  void set_master_silent(bool s) { master_silent_ = s; }
  /// Added to the force the sensor reports (a large value saturates its gauges).
  void set_ft_offset_N(double f) { ft_offset_N_ = f; }
  /// The joint is stuck: the plant does not move whatever the amplifier does.
  void set_brake(bool b) { brake_ = b; }
  /// Station control (board config master.station_control): the emergency-stop button, the
  /// operator's reset request (sent once), and the CONTROL frames falling silent.
  void set_estop(bool pressed) { estop_ = pressed; }
  void request_reset() { reset_pending_ = true; }
  void set_control_silent(bool s) { control_silent_ = s; }

 private:
  void on_sync();
  void send_command();

  config::BoardConfig board_;
  Scenario1P scenario_;
  Buses buses_;
  double dt_s_;
  double counts_per_m_;
  std::int32_t zero_counts_;
  Plant1P plant_;
  Cia402DriveEmulator drive_;
  AtiFtEmulator ft_;
  std::optional<NetFtEmulator> netft_;
  std::uint64_t udp_seq_ = 0;  ///< master.transport = "udp": the last sequence sent
  std::uint64_t syncs_seen_ = 0;
  double prev_target_m_ = 0;
  bool have_prev_target_ = false;
  std::uint8_t seq_ = 0;
  std::uint64_t seq_count_ = 0, reflections_ = 0;
  double last_reflection_N_ = 0, peak_force_N_ = 0;
  bool master_silent_ = false, brake_ = false;
  bool estop_ = false, reset_pending_ = false, control_silent_ = false;
  bool quick_stop_latched_ = false;
  double quick_stop_hold_m_ = 0;
  std::uint8_t control_seq_ = 0;
  double ft_offset_N_ = 0;
};

}  // namespace ntrfc::sim
