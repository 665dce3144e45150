// The devices a board's tick reads and commands, in the firmware's types, and their one
// lifecycle.
//
// Each board implements these with its drivers (CiA 402 servo amplifiers, an ATI F/T sensor, the
// master link over CAN); host-sim and the bare-metal self-test implement them with plant models
// (hal/mock, host-sim/devices_6dof.hpp); fault injection wraps any of them (fault_devices.hpp).
// The one board runtime (board_runtime.hpp) sees only these interfaces, so the code that runs in
// simulation is the code that ships.
//
// Lifecycle, the shape of ros2_control's hardware_interface::SystemInterface:
//
//   unconfigured --configure()--> configured: communication up, states readable, no motion
//   configured   --activate()---> active: commands allowed (read/write every tick)
//   active       --deactivate()-> configured (drives disabled)
//   any          --(a fault)----> error --recover()--> configured
//   any          --shutdown()---> communication down (the last call)
//
// The calls act and say what they did: kOk (done), kBusy (under way: call again next tick; a
// CANopen bring-up or an enable sequence takes many ticks) or kError (describe_error() says
// why). A device outside the control loop is kept alive with service() once a tick. Every call
// is bounded and non-allocating.
#pragma once

#include <cstdint>

#include "ntrfc/hal/text.hpp"
#include "ntrfc/supervisor.hpp"
#include "ntrfc/types.hpp"

namespace ntrfc::hal {

/// What one read of a device gave.
enum class DeviceStatus : std::uint8_t {
  kOk = 0,
  kStale,   ///< no new data since the last read
  kFault,   ///< the device reports a fault or the link is down
};

/// What a lifecycle call did.
enum class Result : std::uint8_t {
  kOk = 0,
  kBusy,   ///< under way: call again next tick
  kError,  ///< failed: describe_error() says why
};

constexpr const char* to_string(Result r) {
  return r == Result::kOk ? "ok" : r == Result::kBusy ? "busy" : "error";
}

/// The lifecycle every device shares.
class Device {
 public:
  virtual ~Device() = default;
  /// Communication up, states readable, no motion.
  virtual Result configure() { return Result::kOk; }
  /// Commands allowed from the next write.
  virtual Result activate() { return Result::kOk; }
  /// No more commands: back to configured.
  virtual Result deactivate() { return Result::kOk; }
  /// The error path: clear the device's fault and return to configured.
  virtual Result recover() { return Result::kOk; }
  /// One tick outside the control loop: keep communication alive (receive, transmit, drain).
  virtual void service() {}
  /// Communication down: the last call before exit.
  virtual void shutdown() {}
  /// Why the last call returned kError, appended to `out` (one line, no device name).
  virtual void describe_error(Text& out) const { out.add("failed"); }
};

/// The operator's master device: a Cartesian rate command in {M} (m/s, rad/s) in, force
/// reflection out, and, where the station provides them, the emergency stop and reset requests.
template <class Scalar, int NCart>
class MasterDevice : public Device {
 public:
  virtual DeviceStatus read_rate(Cartesian<Scalar, NCart>& xdot_C) = 0;
  /// Force reflection: the contact wrench in {M} (N, N m) the operator's hand should feel; the
  /// master applies its own scale and the axes it has.
  virtual bool write_reflection(const Cartesian<Scalar, NCart>& F_M) {
    (void)F_M;
    return true;
  }
  /// Station control: the emergency stop as the board must take it this tick (after read_rate()).
  virtual bool estop() const { return false; }
  /// Station control: reset requests received so far (a counter; each new one counts once).
  virtual std::uint32_t reset_requests() const { return 0; }
};

/// A force/torque sensor: the wrench the environment exerts on the arm, in the sensor frame {S}
/// (N, N m).
template <class Scalar, int NCart>
class ForceTorqueSensor : public Device {
 public:
  virtual DeviceStatus read_wrench(Cartesian<Scalar, NCart>& F_S) = 0;
  /// Take the next reading as the zero (a bias on the sensor's side).
  virtual void tare() {}
};

/// The state of the buses a board's devices talk over, for the supervisor.
class BusMonitor {
 public:
  virtual ~BusMonitor() = default;
  /// The worst condition of any bus now.
  virtual BusCondition condition() const = 0;
};

/// The joints' measured state and their command.
template <class Scalar, int NJoint>
struct JointState {
  Joints<Scalar, NJoint> theta_A = Joints<Scalar, NJoint>::Zero();     ///< rad or m
  Joints<Scalar, NJoint> thetadot_A = Joints<Scalar, NJoint>::Zero();  ///< rad/s or m/s
};

template <class Scalar, int NJoint>
struct JointCommand {
  Joints<Scalar, NJoint> theta_C = Joints<Scalar, NJoint>::Zero();     ///< position target
  Joints<Scalar, NJoint> thetadot_C = Joints<Scalar, NJoint>::Zero();  ///< velocity feed-forward
  Joints<Scalar, NJoint> effort = Joints<Scalar, NJoint>::Zero();      ///< N or N m
};

/// How servo amplifiers use a JointCommand: position-mode amplifiers (CiA 402 CSP) track
/// theta_C; in effort mode the firmware's PD servo closes the loop and the amplifier applies the
/// effort.
enum class JointCommandMode : std::uint8_t { kPosition = 0, kEffort };

}  // namespace ntrfc::hal
