// The servo amplifiers as the board sees them: the joint actuators of the control tick plus the
// amplifiers' own lifecycle (bring-up, enable, disable, quick stop, fault reset) and their
// status. CiA 402 drives over CANopen implement it (canopen/cia402_servo_amps.hpp); so can any
// other amplifier family.
//
// Phases: kIdle -> bring_up() -> kWaitBootUp -> kConfiguring -> kConfigured (communication up,
// drives not enabled: no motion) -> enable() -> kEnabling -> kEnabled (targets are followed).
// quick_stop() and disable() return to kConfigured; any fault goes to kFault, where the drives
// are held in quick stop; leaving kFault takes fault_reset() (-> kResetting -> kConfigured) and
// then enable() again, never a timeout.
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
  kResetTimeout,     ///< a drive stayed in fault after fault_reset()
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
  }
  return "?";
}

template <class Scalar, int N>
class ServoAmplifiers : public JointActuators<Scalar, N> {
 public:
  /// Starts the bring-up; service() carries it on.
  virtual void bring_up() = 0;
  /// One tick outside the control loop (bring-up, enabling, resetting, holding): receive and
  /// transmit. Inside the loop read_state() receives and write_command() transmits.
  virtual void service() = 0;
  /// From kConfigured: targets are set to the actual positions, then the drives are enabled.
  virtual bool enable() = 0;
  virtual void disable() = 0;
  virtual void quick_stop() = 0;
  virtual bool fault_reset() = 0;
  /// Disable, then stop communication (NMT stop): the last thing before exit.
  virtual void shutdown() = 0;
  virtual ServoPhase phase() const = 0;
  virtual ServoFault fault() const = 0;
  /// The joint whose drive caused fault(), or -1.
  virtual int fault_joint() const = 0;
};

}  // namespace ntrfc::hal
