// The Linux board for the 1P model, as a composition: one prismatic joint on a CiA 402
// amplifier in CSP mode, one axis of an ATI F/T sensor, one axis of the master link, the
// controller, and the one board runtime (hal/board_runtime.hpp) that runs them, phase by phase
// and tick by tick. Platform-independent: it sees three CanBus endpoints (one SocketCAN socket
// each on the board, VirtualCanBus endpoints in tests), so the same object runs against
// hardware, against the emulators over vcan, and in-process.
//
// With station control (master.station_control) a supervisor stop (a fault or the emergency
// stop) holds the quick stop and waits for the operator's reset; otherwise it shuts down.
// Given FaultSwitches, every device is wrapped in its fault decorator (fault injection tests).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "ntrfc/config/board_config.hpp"
#include "ntrfc/controller.hpp"
#include "ntrfc/hal/ati/ati_ft_sensor.hpp"
#include "ntrfc/hal/axis_select.hpp"
#include "ntrfc/hal/board_runtime.hpp"
#include "ntrfc/hal/can/bus_monitor.hpp"
#include "ntrfc/hal/canopen/cia402_servo_amps.hpp"
#include "ntrfc/hal/fault_devices.hpp"
#include "ntrfc/hal/master_link.hpp"
#include "ntrfc/identity_kinematics.hpp"

namespace ntrfc::board {

using BoardPhase = hal::RuntimePhase;
using config::BoardConfig;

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
  using Runtime = hal::BoardRuntime<Controller>;
  using Sup = Runtime::Sup;

  struct Buses {
    hal::CanBus& amps;
    hal::CanBus& ft;
    hal::CanBus& master;
  };

  /// `config` must have loaded (load_board_config) with model "1p"; `clock`: the board's monotonic
  /// time (the CANopen master's timeouts). `faults`: wrap every device in its fault decorator
  /// (tests), or nullptr.
  Board1P(const BoardConfig& config, Buses buses, const hal::Clock& clock, const hal::FaultSwitches* faults = nullptr);

  /// One control period; `overran`: the last one missed its deadline.
  void tick(bool overran = false);
  /// Ask for a safe shutdown (SIGINT/SIGTERM, or the end of the configured duration).
  void request_stop() { runtime_.request_stop(); }

  BoardPhase phase() const { return runtime_.phase(); }
  bool done() const { return runtime_.done(); }
  /// Why the board is in kFault, or "".
  std::string fault_reason() const { return runtime_.fault_reason().c_str(); }

  // Telemetry.
  const Runtime& runtime() const { return runtime_; }
  /// Every tick's record goes to `sink` too (nullptr: none).
  void set_telemetry(Runtime::Sink* sink) { runtime_.set_sink(sink); }
  std::uint64_t ticks() const { return runtime_.ticks(); }
  std::uint64_t running_ticks() const { return runtime_.running_ticks(); }
  const Controller::Outputs& last() const { return runtime_.last().out; }
  const Sup& supervisor() const { return runtime_.supervisor(); }
  /// The tick (since construction) at which the supervisor stopped the arm, or 0.
  std::uint64_t stop_tick() const { return runtime_.stop_tick(); }
  double xdot_C() const { return xdot_C_; }
  double k_F() const { return config_.k_F[0]; }
  /// Mean F_M over the last `window` steps that ran (not held; a ring of 1000), N.
  double mean_F_M(int window) const;
  std::uint64_t held_steps() const { return held_steps_; }
  const hal::Cia402ServoAmps<Scalar, 1>& amps() const { return amps_; }
  /// Station control: resets accepted and refused (the cause was still present).
  std::uint32_t resets() const { return runtime_.resets(); }
  std::uint32_t resets_refused() const { return runtime_.resets_refused(); }

 private:
  BoardConfig config_;
  hal::Cia402ServoAmps<Scalar, 1> amps_;
  hal::AtiForceTorqueSensor<Scalar> ft6_;
  hal::ForceTorqueAxis<Scalar> ft_;
  hal::master_link::MasterLinkDevice<Scalar> master6_;
  hal::MasterAxis<Scalar> master_;
  hal::CanBusMonitor<1> buses_;
  hal::FaultSwitches no_faults_;
  hal::FaultDecorators<Scalar, 1, 1> faulty_;
  Controller controller_;
  Runtime runtime_;

  std::uint64_t held_steps_ = 0, valid_steps_ = 0;
  double xdot_C_ = 0;
  std::array<double, 1000> f_ring_{};
};

}  // namespace ntrfc::board
