// The Linux board's runtime for the 1P model: one prismatic joint on a CiA 402 amplifier in
// CSP mode, one axis of an ATI F/T sensor, one axis of the master link. Platform-independent:
// it sees three CanBus endpoints (one SocketCAN socket each on the board, VirtualCanBus
// endpoints in tests), so the same object runs against hardware, against the emulators over
// vcan, and in-process.
//
// tick() is called once per control period, in every phase:
//   kBringUp      NMT reset, boot-up, SDO configuration; the F/T calibration read (if "bus")
//   kEnabling     enable sequence with target = actual
//   kRunning      read master, F/T, joints -> the supervisor (watchdogs, limits, the gated
//                 command) -> NTRFC step -> targets + SYNC; force reflection to the master.
//                 Holding (master link lost, CAN error-passive) keeps running with the command
//                 ramped to zero; a supervisor fault is a controlled stop: theta_C held, quick
//                 stop to the amplifiers, then kFault
//   kStopping     quick stop held for a few ticks, then disable and NMT stop
//   kStopped      done (clean)
//   kFault        the amplifiers' fault (or the bring-up's): quick stop held, then shut down.
//                 With station control (master.station_control) a supervisor stop (a fault or
//                 the emergency stop) holds the quick stop instead and waits for the operator's
//                 reset: the supervisor refuses it while the cause is present; accepted, the
//                 drives' faults are reset and the board goes through kEnabling again (armed
//                 at the measured position: no jump)
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "ntrfc/board/board_config.hpp"
#include "ntrfc/controller.hpp"
#include "ntrfc/hal/ati/ati_calibration_reader.hpp"
#include "ntrfc/hal/ati/ati_ft_sensor.hpp"
#include "ntrfc/hal/axis_select.hpp"
#include "ntrfc/hal/canopen/cia402_servo_amps.hpp"
#include "ntrfc/hal/control_tick.hpp"
#include "ntrfc/hal/master_link.hpp"
#include "ntrfc/identity_kinematics.hpp"
#include "ntrfc/supervisor.hpp"

namespace ntrfc::board {

enum class BoardPhase : std::uint8_t { kBringUp, kEnabling, kRunning, kStopping, kStopped, kFault };
const char* to_string(BoardPhase p);

/// CAN filters for each device's socket (standard data frames only).
struct DeviceFilters {
  std::array<hal::CanFilter, 8> f{};
  std::size_t n = 0;
};
DeviceFilters amp_filters(const BoardConfig& c);
DeviceFilters ft_filters(const BoardConfig& c);
DeviceFilters master_filters(const BoardConfig& c);

class Board1P {
 public:
  using Scalar = double;
  using Controller = NtrfcController<Scalar, IdentityKinematics<Scalar, 1>>;
  using Sup = Supervisor<Scalar, 1, 1>;

  struct Buses {
    hal::CanBus& amps;
    hal::CanBus& ft;
    hal::CanBus& master;
  };

  /// `config` must have loaded (load_board_config) with model "1p".
  Board1P(const BoardConfig& config, Buses buses);

  /// One control period.
  void tick();
  /// Ask for a safe shutdown (SIGINT/SIGTERM, or the end of the configured duration).
  void request_stop() { stop_requested_ = true; }
  /// The board's loop reports that the last tick missed its deadline.
  void set_overran(bool overran) { overran_ = overran; }

  BoardPhase phase() const { return phase_; }
  bool done() const { return phase_ == BoardPhase::kStopped || (phase_ == BoardPhase::kFault && shut_down_); }
  /// Why the board is in kFault, or "".
  const std::string& fault_reason() const { return fault_reason_; }

  // Telemetry.
  std::uint64_t ticks() const { return ticks_; }
  std::uint64_t running_ticks() const { return running_ticks_; }
  const Controller::Outputs& last() const { return out_; }
  const Sup& supervisor() const { return sup_; }
  /// The tick (since construction) at which the supervisor stopped the arm, or 0.
  std::uint64_t stop_tick() const { return stop_tick_; }
  double xdot_C() const { return xdot_C_; }
  double k_F() const { return config_.k_F[0]; }
  /// Mean F_M over the last `window` steps that ran (not held; a ring of 1000), N.
  double mean_F_M(int window) const;
  std::uint64_t held_steps() const { return held_steps_; }
  const hal::Cia402ServoAmps<Scalar, 1>& amps() const { return amps_; }
  /// Station control: resets accepted and refused (the cause was still present).
  std::uint32_t resets() const { return resets_; }
  std::uint32_t resets_refused() const { return resets_refused_; }

 private:
  void fail(const std::string& why);
  void drain_master();
  void bring_up();
  void enabling();
  void running();
  hal::DeviceStatus step_supervised();
  void fault_wait();
  void stopping();

  BoardConfig config_;
  Buses buses_;
  hal::Cia402ServoAmps<Scalar, 1> amps_;
  hal::AtiForceTorqueSensor<Scalar> ft6_;
  hal::ForceTorqueAxis<Scalar> ft_;
  hal::ati::AtiCalibrationReader cal_reader_;
  hal::master_link::MasterLinkDevice<Scalar> master6_;
  hal::MasterAxis<Scalar> master_;
  Controller controller_;
  hal::ControlTick<Controller, Scalar> tick_;  // start-up (configure, arm at the measured position)
  Sup sup_;
  Controller::Outputs out_{};

  BoardPhase phase_ = BoardPhase::kBringUp;
  bool calibrated_ = false, stop_requested_ = false, shut_down_ = false, overran_ = false;
  bool resettable_ = false, reset_pending_ = false;
  std::uint32_t resets_seen_ = 0, resets_ = 0, resets_refused_ = 0;
  std::uint64_t stop_tick_ = 0;
  int phase_ticks_ = 0;
  std::string fault_reason_;
  std::uint64_t ticks_ = 0, running_ticks_ = 0, held_steps_ = 0, valid_steps_ = 0;
  double xdot_C_ = 0;
  std::array<double, 1000> f_ring_{};
};

}  // namespace ntrfc::board
