// A CiA 402 drive on a CAN bus, for host-sim and tests: NMT, an object dictionary for the
// objects the master configures (expedited SDO; anything else is aborted with 0x06020000,
// "object does not exist"), heartbeat producer, the 402 state machine (cia402.hpp's table), CSP:
// on each SYNC the last RPDO1 is applied and TPDO1 (statusword, position actual) is sent.
// By default the position follows the target exactly while operation is enabled (an ideal
// position loop); with set_ideal_tracking(false) a plant model owns the position (it reads
// target_counts() and operation_enabled() and calls set_position_counts()). Faults: a momentary
// fault (EMCY, fault reaction, fault until a reset edge) or a persistent one (a reset does not
// clear it while the cause is there); leaving fault sends EMCY 0x0000. poll() once per millisecond.
#pragma once

#include <cstdint>
#include <map>
#include <utility>

#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/canopen/cia301.hpp"
#include "ntrfc/hal/canopen/cia402.hpp"

namespace ntrfc::sim {

namespace cia301 = hal::cia301;
namespace cia402 = hal::cia402;

class Cia402DriveEmulator {
 public:
  Cia402DriveEmulator(hal::CanBus& bus, std::uint8_t node) : bus_(bus), node_(node) {
    for (auto key : {std::pair<std::uint16_t, std::uint8_t>{0x1017, 0}, {0x6060, 0}, {0x60C2, 1}, {0x60C2, 2},
                     {0x1400, 1}, {0x1600, 0}, {0x1600, 1}, {0x1600, 2}, {0x1800, 1}, {0x1800, 2},
                     {0x1A00, 0}, {0x1A00, 1}, {0x1A00, 2}})
      od_[key] = 0;
  }

  void poll() {
    hal::CanFrame f;
    while (bus_.receive(f)) handle(f);
    const std::uint32_t hb = od_[{0x1017, 0}];
    if (hb > 0 && !silent_ && nmt_ != cia301::NmtState::kBootUp && ++since_heartbeat_ >= hb) {
      since_heartbeat_ = 0;
      bus_.send(cia301::heartbeat(node_, nmt_));
    }
  }

  std::uint8_t node() const { return node_; }
  cia402::State state() const { return state_; }
  cia301::NmtState nmt_state() const { return nmt_; }
  std::int32_t position_counts() const { return position_; }
  void set_position_counts(std::int32_t p) { position_ = p; }
  std::int32_t target_counts() const { return target_; }
  bool operation_enabled() const { return state_ == cia402::State::kOperationEnabled; }
  void set_ideal_tracking(bool on) { ideal_ = on; }
  /// SYNCs taken while operational (the drive's clock: one per control period).
  std::uint64_t syncs() const { return syncs_; }
  std::uint32_t object(std::uint16_t index, std::uint8_t sub) { return od_[{index, sub}]; }
  /// Stop sending heartbeats (a dead drive or a broken cable).
  void set_silent(bool s) { silent_ = s; }
  /// Refuse SDO writes to this object (abort 0x06090030, value range exceeded).
  void reject(std::uint16_t index) { rejected_ = index; }
  /// A drive fault: EMCY now, fault reaction at the next SYNC. A persistent fault stays until
  /// clear_fault_cause().
  void inject_fault(std::uint16_t emcy_code, bool persistent = false) {
    fault_event_ = true;
    cause_ = persistent;
    send_emcy(emcy_code, 0x01);
  }
  void clear_fault_cause() { cause_ = false; }

 private:
  void handle(const hal::CanFrame& f) {
    const std::uint32_t id = f.identifier();
    if (id == cia301::kNmt && f.len == 2 && (f.data[1] == 0 || f.data[1] == node_)) {
      switch (static_cast<cia301::NmtCommand>(f.data[0])) {
        case cia301::NmtCommand::kResetNode:
        case cia301::NmtCommand::kResetCommunication:
          nmt_ = cia301::NmtState::kPreOperational;
          bus_.send(cia301::heartbeat(node_, cia301::NmtState::kBootUp));
          break;
        case cia301::NmtCommand::kStart: nmt_ = cia301::NmtState::kOperational; break;
        case cia301::NmtCommand::kStop: nmt_ = cia301::NmtState::kStopped; break;
        case cia301::NmtCommand::kPreOperational: nmt_ = cia301::NmtState::kPreOperational; break;
      }
    } else if (id == cia301::kSdoRxBase + node_ && f.len == 8) {
      sdo(f);
    } else if (id == cia301::kRpdo1Base + node_ && f.len == 6 && nmt_ == cia301::NmtState::kOperational) {
      controlword_ = static_cast<std::uint16_t>(cia301::get_le(f.data.data(), 2));
      target_ = static_cast<std::int32_t>(cia301::get_le(f.data.data() + 2, 4));
    } else if (id == cia301::kSync && f.len == 0 && nmt_ == cia301::NmtState::kOperational) {
      ++syncs_;
      const cia402::State before = state_;
      state_ = cia402::drive_transition(state_, controlword_, prev_controlword_, fault_event_ || cause_);
      if (state_ == cia402::State::kFaultReactionActive) fault_event_ = false;
      prev_controlword_ = controlword_;
      if (before == cia402::State::kFault && state_ != cia402::State::kFault) send_emcy(0x0000, 0x00);  // error reset
      if (ideal_ && state_ == cia402::State::kOperationEnabled) position_ = target_;
      std::uint8_t d[6];
      cia301::put_le(d, cia402::statusword_of(state_), 2);
      cia301::put_le(d + 2, static_cast<std::uint32_t>(position_), 4);
      bus_.send(hal::CanFrame::standard(cia301::kTpdo1Base + node_, 6, d));
    }
  }

  void send_emcy(std::uint16_t code, std::uint8_t error_register) {
    std::uint8_t d[8] = {static_cast<std::uint8_t>(code), static_cast<std::uint8_t>(code >> 8), error_register, 0, 0, 0, 0, 0};
    bus_.send(hal::CanFrame::standard(cia301::kEmcyBase + node_, 8, d));
  }

  void sdo(const hal::CanFrame& f) {
    const std::uint8_t cmd = f.data[0];
    const std::uint16_t index = static_cast<std::uint16_t>(cia301::get_le(f.data.data() + 1, 2));
    const std::uint8_t sub = f.data[3];
    std::uint8_t d[8] = {0x60, f.data[1], f.data[2], sub, 0, 0, 0, 0};
    const auto it = od_.find({index, sub});
    std::uint32_t abort = 0;
    if (it == od_.end()) abort = 0x06020000u;  // object does not exist
    else if (index == rejected_) abort = 0x06090030u;
    else if (cmd == 0x2F || cmd == 0x2B || cmd == 0x23) it->second = cia301::get_le(f.data.data() + 4, cmd == 0x2F ? 1 : cmd == 0x2B ? 2 : 4);
    else abort = 0x05040001u;  // command specifier not valid
    if (abort) {
      d[0] = 0x80;
      cia301::put_le(d + 4, abort, 4);
    }
    bus_.send(hal::CanFrame::standard(cia301::kSdoTxBase + node_, 8, d));
  }

  hal::CanBus& bus_;
  std::uint8_t node_;
  std::map<std::pair<std::uint16_t, std::uint8_t>, std::uint32_t> od_;
  cia301::NmtState nmt_ = cia301::NmtState::kBootUp;
  cia402::State state_ = cia402::State::kSwitchOnDisabled;
  std::uint16_t controlword_ = 0, prev_controlword_ = 0;
  std::int32_t target_ = 0, position_ = 0;
  std::uint32_t since_heartbeat_ = 0;
  std::uint64_t syncs_ = 0;
  std::uint16_t rejected_ = 0;
  bool silent_ = false, fault_event_ = false, cause_ = false, ideal_ = true;
};

}  // namespace ntrfc::sim
