// The CiA 402 drive state machine as tables: the statusword patterns that identify a state, the
// controlword commands, the drive's transitions (for the emulators) and the master's next command
// on the way to operation enabled (for the driver). Sources: CiA 402-2 (the device profile for
// drives and motion control), the tables of docs/protocols.md.
#pragma once

#include <cstdint>

namespace ntrfc::hal::cia402 {

enum class State : std::uint8_t {
  kNotReadyToSwitchOn = 0,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,
};

/// Statusword (object 0x6041): a state is identified by (statusword & mask) == value.
struct StatusPattern {
  State state;
  std::uint16_t mask, value;
};
inline constexpr StatusPattern kStatusPatterns[] = {
    {State::kNotReadyToSwitchOn, 0x4F, 0x00}, {State::kSwitchOnDisabled, 0x4F, 0x40},
    {State::kReadyToSwitchOn, 0x6F, 0x21},    {State::kSwitchedOn, 0x6F, 0x23},
    {State::kOperationEnabled, 0x6F, 0x27},   {State::kQuickStopActive, 0x6F, 0x07},
    {State::kFaultReactionActive, 0x4F, 0x0F}, {State::kFault, 0x4F, 0x08},
};

constexpr State decode_statusword(std::uint16_t sw) {
  for (const StatusPattern& p : kStatusPatterns) {
    if ((sw & p.mask) == p.value) return p.state;
  }
  return State::kUnknown;
}

/// The statusword a drive reports in a state (the pattern's value; other bits zero).
constexpr std::uint16_t statusword_of(State s) {
  for (const StatusPattern& p : kStatusPatterns) {
    if (p.state == s) return p.value;
  }
  return 0;
}

/// Controlword (object 0x6040) commands.
enum class Command : std::uint16_t {
  kDisableVoltage = 0x00,
  kQuickStop = 0x02,
  kShutdown = 0x06,
  kSwitchOn = 0x07,
  kEnableOperation = 0x0F,
  kFaultReset = 0x80,  ///< acts on the rising edge of bit 7
};

/// Which command a controlword encodes (bit 7 aside), CiA 402 Table "device control commands".
enum class Decoded : std::uint8_t { kDisableVoltage, kQuickStop, kShutdown, kSwitchOn, kEnableOperation, kNone };
constexpr Decoded decode_controlword(std::uint16_t cw) {
  if ((cw & 0x02) == 0) return Decoded::kDisableVoltage;          // xxxx xx0x
  if ((cw & 0x06) == 0x02) return Decoded::kQuickStop;            // xxxx x01x
  if ((cw & 0x07) == 0x06) return Decoded::kShutdown;             // xxxx x110
  if ((cw & 0x0F) == 0x07) return Decoded::kSwitchOn;             // xxxx 0111
  if ((cw & 0x0F) == 0x0F) return Decoded::kEnableOperation;      // xxxx 1111
  return Decoded::kNone;
}

/// The drive side: the state after a controlword, given the previous controlword (for the fault
/// reset edge) and whether a fault is present. Transitions numbered as in CiA 402.
constexpr State drive_transition(State s, std::uint16_t cw, std::uint16_t previous_cw, bool fault_present) {
  if (fault_present && s != State::kFault && s != State::kFaultReactionActive) return State::kFaultReactionActive;  // 13
  const bool reset_edge = (cw & 0x80) != 0 && (previous_cw & 0x80) == 0;
  const Decoded c = decode_controlword(cw);
  switch (s) {
    case State::kNotReadyToSwitchOn: return State::kSwitchOnDisabled;  // 1 (after self-test)
    case State::kSwitchOnDisabled:
      return c == Decoded::kShutdown ? State::kReadyToSwitchOn : s;  // 2
    case State::kReadyToSwitchOn:
      if (c == Decoded::kSwitchOn || c == Decoded::kEnableOperation) return State::kSwitchedOn;  // 3
      if (c == Decoded::kDisableVoltage || c == Decoded::kQuickStop) return State::kSwitchOnDisabled;  // 7
      return s;
    case State::kSwitchedOn:
      if (c == Decoded::kEnableOperation) return State::kOperationEnabled;  // 4
      if (c == Decoded::kShutdown) return State::kReadyToSwitchOn;          // 6
      if (c == Decoded::kDisableVoltage || c == Decoded::kQuickStop) return State::kSwitchOnDisabled;  // 10
      return s;
    case State::kOperationEnabled:
      if (c == Decoded::kSwitchOn) return State::kSwitchedOn;                // 5
      if (c == Decoded::kShutdown) return State::kReadyToSwitchOn;           // 8
      if (c == Decoded::kDisableVoltage) return State::kSwitchOnDisabled;    // 9
      if (c == Decoded::kQuickStop) return State::kQuickStopActive;          // 11
      return s;
    case State::kQuickStopActive:
      if (c == Decoded::kDisableVoltage) return State::kSwitchOnDisabled;    // 12
      if (c == Decoded::kEnableOperation) return State::kOperationEnabled;   // 16
      return s;
    case State::kFaultReactionActive: return State::kFault;                  // 14 (reaction done)
    case State::kFault:
      return reset_edge && !fault_present ? State::kSwitchOnDisabled : s;    // 15
    default: return s;
  }
}

/// The master side: the controlword that moves a drive from `s` one step towards operation
/// enabled. From fault, a reset needs a rising edge: send kDisableVoltage, then kFaultReset.
constexpr std::uint16_t next_command_to_enable(State s, std::uint16_t previous_cw) {
  switch (s) {
    case State::kFault:
      return (previous_cw & 0x80) ? static_cast<std::uint16_t>(Command::kDisableVoltage)
                                  : static_cast<std::uint16_t>(Command::kFaultReset);
    case State::kNotReadyToSwitchOn:
    case State::kSwitchOnDisabled: return static_cast<std::uint16_t>(Command::kShutdown);
    case State::kReadyToSwitchOn: return static_cast<std::uint16_t>(Command::kSwitchOn);
    case State::kSwitchedOn:
    case State::kOperationEnabled: return static_cast<std::uint16_t>(Command::kEnableOperation);
    case State::kQuickStopActive: return static_cast<std::uint16_t>(Command::kDisableVoltage);
    default: return static_cast<std::uint16_t>(Command::kDisableVoltage);
  }
}

}  // namespace ntrfc::hal::cia402
