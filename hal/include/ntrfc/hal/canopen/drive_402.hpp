// The master's view of one CiA 402 drive (CiA 402 §6.3): what its TPDO1 reported (statusword,
// actual position) and what it is told (controlword, target), and the controlword that moves it
// one step along the device control state machine towards operation enabled, or out of fault.
#pragma once

#include <cstdint>

#include "ntrfc/hal/canopen/cia301.hpp"
#include "ntrfc/hal/canopen/cia402.hpp"

namespace ntrfc::hal::canopen {

struct Drive402 {
  std::uint16_t statusword = 0;
  std::uint16_t controlword = 0;
  std::int32_t position_counts = 0;
  std::int32_t target_counts = 0;
  std::uint64_t tpdos = 0;           ///< TPDO1s received
  std::uint64_t tpdos_at_reset = 0;  ///< ... when the fault reset started

  cia402::State state() const { return cia402::decode_statusword(statusword); }
  bool enabled() const { return state() == cia402::State::kOperationEnabled; }

  void on_tpdo(const cia301::Tpdo1& t) {
    statusword = t.statusword;
    position_counts = t.position_counts;
    ++tpdos;
  }
  /// The next command towards operation enabled.
  void step_to_enable() { controlword = cia402::next_command_to_enable(state(), controlword); }
  /// The fault reset (a rising edge of 0x80 from disable voltage), then disable voltage. True once
  /// the drive reports switch on disabled on a TPDO sent after the reset began.
  bool step_to_reset() {
    const cia402::State s = state();
    controlword = s == cia402::State::kFault ? cia402::next_command_to_enable(s, controlword)
                                             : static_cast<std::uint16_t>(cia402::Command::kDisableVoltage);
    return tpdos > tpdos_at_reset + 1 && s == cia402::State::kSwitchOnDisabled;
  }
  void begin_reset() {
    tpdos_at_reset = tpdos;
    controlword = static_cast<std::uint16_t>(cia402::Command::kDisableVoltage);
  }
};

}  // namespace ntrfc::hal::canopen
