// The servo amplifiers as the board sees them: the device lifecycle (devices.hpp), the joints'
// state and targets, the quick stop, and their phase and fault.
//
// Phases: kIdle -> configure() -> kWaitBootUp -> kConfiguring -> kConfigured (communication up,
// drives not enabled: no motion) -> activate() -> kEnabling -> kEnabled (targets are followed).
// quick_stop() and deactivate() return to kConfigured; any fault goes to kFault, where the
// drives are held in quick stop; leaving kFault takes recover() (-> kResetting -> kConfigured)
// and then activate() again, never a timeout.
#pragma once

#include <cstdint>

#include "ntrfc/hal/devices.hpp"

namespace ntrfc::hal {

enum class ServoPhase : std::uint8_t {
  kIdle = 0,
  kWaitBootUp,
  kConfiguring,
  kConfigured,  ///< communication up, drives not enabled: no motion
  kEnabling,
  kEnabled,     ///< commands allowed
  kFault,
  kResetting,   ///< fault reset in progress
};

enum class ServoFault : std::uint8_t {
  kNone = 0,
  kBootUpTimeout,
  kSdoTimeout,
  kSdoAbort,
  kEnableTimeout,
  kHeartbeatLost,
  kEmcy,
  kUnexpectedState,  ///< a drive left operation enabled on its own
  kBusOff,
  kResetTimeout,     ///< a drive stayed in fault after recover()
  kFollowingError,   ///< a drive's own following-error limit
  kDeviceRefused,    ///< bring-up: not the drive expected (device type, identity, modes, mode read back)
  kHomingFailed,     ///< bring-up: homing timed out or the drive reported a homing error
  kBadDriveConfig,   ///< bring-up: a drive's extra SDO write is malformed (size not 1, 2 or 4)
};

constexpr const char* to_string(ServoPhase p) {
  switch (p) {
    case ServoPhase::kIdle: return "idle";
    case ServoPhase::kWaitBootUp: return "wait-boot-up";
    case ServoPhase::kConfiguring: return "configuring";
    case ServoPhase::kConfigured: return "configured";
    case ServoPhase::kEnabling: return "enabling";
    case ServoPhase::kEnabled: return "enabled";
    case ServoPhase::kFault: return "fault";
    case ServoPhase::kResetting: return "resetting";
  }
  return "?";
}

constexpr const char* to_string(ServoFault f) {
  switch (f) {
    case ServoFault::kNone: return "none";
    case ServoFault::kBootUpTimeout: return "boot-up timeout";
    case ServoFault::kSdoTimeout: return "SDO timeout";
    case ServoFault::kSdoAbort: return "SDO abort";
    case ServoFault::kEnableTimeout: return "enable timeout";
    case ServoFault::kHeartbeatLost: return "heartbeat lost";
    case ServoFault::kEmcy: return "EMCY";
    case ServoFault::kUnexpectedState: return "unexpected CiA 402 state";
    case ServoFault::kBusOff: return "bus off";
    case ServoFault::kResetTimeout: return "fault reset timeout";
    case ServoFault::kFollowingError: return "following error";
    case ServoFault::kDeviceRefused: return "drive refused";
    case ServoFault::kHomingFailed: return "homing failed";
    case ServoFault::kBadDriveConfig: return "bad drive config";
  }
  return "?";
}

/// The servo amplifiers of every joint: the joints' actual state in, targets out, the device
/// lifecycle (configure = bring-up: communication up, actual positions known, drives not
/// enabled; activate = enable with target = actual; deactivate = disable; recover = fault reset)
/// and the quick stop. CiA 402 drives (canopen/cia402_servo_amps.hpp), the simulated amplifiers of
/// host-sim and hal/mock implement it; fault_devices.hpp wraps any of them.
///
/// In the control loop read_state() receives and write_command() transmits (a CiA 402 board: the
/// TPDOs that answered the last SYNC in, RPDOs and SYNC out). quick_stop() tells every drive to
/// stop and hold now; the drives stay stopped (and write_command() only keeps them told: no
/// target is followed) until activate() or deactivate(). Outside the loop, service() does both
/// halves.
template <class Scalar, int N>
class ServoAmplifiers : public Device {
 public:
  virtual DeviceStatus read_state(JointState<Scalar, N>& state) = 0;
  virtual DeviceStatus write_command(const JointCommand<Scalar, N>& command) = 0;
  virtual void quick_stop() = 0;
  virtual ServoPhase phase() const = 0;
  virtual ServoFault fault() const = 0;
  /// The joint whose drive caused fault(), or -1.
  virtual int fault_joint() const = 0;
  /// Position-mode amplifiers take theta_C; effort-mode ones the firmware's effort.
  virtual JointCommandMode mode() const { return JointCommandMode::kPosition; }

  /// The amplifiers' condition as the supervisor takes it.
  virtual ServoCondition condition() const {
    if (phase() != ServoPhase::kFault) return phase() == ServoPhase::kEnabled ? ServoCondition::kOk : ServoCondition::kNotEnabled;
    switch (fault()) {
      case ServoFault::kHeartbeatLost: return ServoCondition::kHeartbeatLost;
      case ServoFault::kEmcy: return ServoCondition::kEmcy;
      case ServoFault::kUnexpectedState: return ServoCondition::kUnexpectedState;
      case ServoFault::kBusOff: return ServoCondition::kBusOff;
      default: return ServoCondition::kOtherFault;
    }
  }

  void describe_error(Text& out) const override {
    out.add(to_string(fault()));
    if (fault_joint() >= 0) out.add(" (joint ").num(fault_joint()).add(")");
  }
};

}  // namespace ntrfc::hal
