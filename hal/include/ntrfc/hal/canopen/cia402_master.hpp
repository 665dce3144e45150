// The CANopen master for N CiA 402 drives in cyclic synchronous position (CSP) mode: bring-up
// (NMT reset communication, boot-up, SDO configuration, NMT start), the enable sequence, one
// RPDO1 per drive then SYNC every control tick, and the monitoring of TPDO1, heartbeats and EMCY.
// Non-blocking: poll() is called once per tick and advances whatever is in progress. Static
// memory; bounded work per call (each queued frame handled once; at most one SDO in flight).
#pragma once

#include <array>
#include <cstdint>

#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/canopen/cia301.hpp"
#include "ntrfc/hal/canopen/cia402.hpp"
#include "ntrfc/hal/servo_amps.hpp"

namespace ntrfc::hal {

struct Cia402DriveConfig {
  std::uint8_t node = 1;
  /// Encoder counts per joint radian (or metre): encoder counts per motor turn x gear ratio / 2 pi.
  /// Negative when the encoder counts against the joint's positive direction.
  double counts_per_rad = 1.0;
  std::int32_t zero_counts = 0;  ///< the encoder reading at joint angle 0
};

struct Cia402MasterConfig {
  std::uint8_t period_ms = 1;                 ///< interpolation period 0x60C2 (1..255 ms)
  std::uint16_t heartbeat_producer_ms = 50;   ///< written to each drive's 0x1017
  std::uint16_t heartbeat_timeout_ticks = 200;
  std::uint16_t response_timeout_ticks = 100;  ///< boot-up, each SDO, each enable step
};

using MasterPhase = ServoPhase;
using MasterFault = ServoFault;

template <int N>
class Cia402Master {
 public:
  /// The SDO writes of the configuration, per drive, in order.
  struct SdoWrite {
    std::uint16_t index;
    std::uint8_t subindex;
    std::uint32_t value;
    std::uint8_t size;
  };
  static constexpr int kConfigWrites = 17;

  Cia402Master(CanBus& bus, const std::array<Cia402DriveConfig, N>& drives, const Cia402MasterConfig& cfg)
      : bus_(bus), drives_(drives), cfg_(cfg) {}

  /// Starts the bring-up; poll() carries it on. Ends in kConfigured or kFault.
  void start() {
    phase_ = MasterPhase::kWaitBootUp;
    fault_ = MasterFault::kNone;
    for (auto& d : st_) d = DriveStatus{};
    wait_ = 0;
    bus_.send(cia301::nmt(cia301::NmtCommand::kResetCommunication, 0));
  }

  /// Starts the enable sequence (from kConfigured): each drive's target is set to its actual
  /// position first, so enabling moves nothing. Ends in kEnabled or kFault.
  bool enable() {
    if (phase_ != MasterPhase::kConfigured) return false;
    for (int i = 0; i < N; ++i) st_[i].target_counts = st_[i].position_counts;
    phase_ = MasterPhase::kEnabling;
    wait_ = 0;
    return true;
  }

  /// Quick stop to every drive (CiA 402: decelerate and hold), now and on every following tick;
  /// the master goes to kConfigured (communication up, no motion) until enable() or disable().
  void quick_stop() { hold(cia402::Command::kQuickStop); }
  /// Disable voltage to every drive (they coast or brake, as the drive is set up); the master
  /// goes to kConfigured.
  void disable() { hold(cia402::Command::kDisableVoltage); }
  /// Disable voltage to every drive and NMT stop.
  void shutdown() {
    command_all(static_cast<std::uint16_t>(cia402::Command::kDisableVoltage));
    bus_.send(cia301::nmt(cia301::NmtCommand::kStop, 0));
    phase_ = MasterPhase::kIdle;
  }

  /// From kFault: clears the master's fault and resets the drives' faults (controlword 0x80 on a
  /// rising edge). Ends in kConfigured once every drive reports switch on disabled on fresh
  /// TPDOs, or in kFault again (kResetTimeout, or the cause, if it is still there).
  bool fault_reset() {
    if (phase_ != MasterPhase::kFault || bus_.state() == CanBusState::kBusOff) return false;
    phase_ = MasterPhase::kResetting;
    fault_ = MasterFault::kNone;
    fault_drive_ = -1;
    wait_ = 0;
    for (auto& d : st_) {
      d.tpdos_at_reset = d.tpdos;
      d.controlword = static_cast<std::uint16_t>(cia402::Command::kDisableVoltage);
    }
    return true;
  }

  /// Per-tick target positions (rad), used from the next poll() while enabled.
  void set_targets(const std::array<double, N>& theta_rad) {
    for (int i = 0; i < N; ++i) st_[i].target_counts = to_counts(i, theta_rad[i]);
  }

  /// One tick: receive() then transmit().
  void poll() {
    receive();
    transmit();
  }

  /// First half of a tick: consume the received frames (TPDO1s answering the last SYNC,
  /// heartbeats, EMCY, SDO replies) and check the heartbeats and the bus.
  void receive() {
    ++tick_;
    CanFrame f;
    for (int guard = 0; guard < kMaxFramesPerPoll && bus_.receive(f); ++guard) handle(f);
    if (bus_.state() == CanBusState::kBusOff && phase_ != MasterPhase::kIdle) fail(MasterFault::kBusOff);
    // Heartbeat consumer: every drive, once configured.
    if (phase_ == MasterPhase::kConfigured || phase_ == MasterPhase::kEnabling || phase_ == MasterPhase::kEnabled ||
        phase_ == MasterPhase::kResetting) {
      for (int i = 0; i < N; ++i) {
        if (tick_ - st_[i].last_heartbeat_tick > cfg_.heartbeat_timeout_ticks) {
          fail(MasterFault::kHeartbeatLost, i);
          break;
        }
      }
    }
  }

  /// Second half: advance the bring-up, enable or reset, then send the RPDO1s and SYNC (the
  /// drives take the targets set since the last tick at this SYNC).
  void transmit() {
    switch (phase_) {
      case MasterPhase::kWaitBootUp: {
        bool all = true;
        for (const auto& d : st_) all = all && d.booted;
        if (all) {
          phase_ = MasterPhase::kConfiguring;
          cur_drive_ = 0;
          cur_write_ = 0;
          send_config_write();
        } else if (++wait_ > cfg_.response_timeout_ticks) {
          fail(MasterFault::kBootUpTimeout);
        }
        break;
      }
      case MasterPhase::kConfiguring:
        if (++wait_ > cfg_.response_timeout_ticks) fail(MasterFault::kSdoTimeout, cur_drive_);
        break;
      case MasterPhase::kConfigured:
        cyclic(held_controlword_);
        break;
      case MasterPhase::kEnabled:
        cyclic(static_cast<std::uint16_t>(cia402::Command::kEnableOperation));
        break;
      case MasterPhase::kFault:  // keep the drives told: quick stop, target = actual, SYNC
        cyclic(static_cast<std::uint16_t>(cia402::Command::kQuickStop));
        break;
      case MasterPhase::kResetting: {
        bool all = true;
        for (int i = 0; i < N; ++i) {
          const cia402::State s = cia402::decode_statusword(st_[i].statusword);
          const bool fresh = st_[i].tpdos > st_[i].tpdos_at_reset + 1;
          if (!fresh || s != cia402::State::kSwitchOnDisabled) all = false;
          st_[i].controlword = s == cia402::State::kFault ? cia402::next_command_to_enable(s, st_[i].controlword)
                                                          : static_cast<std::uint16_t>(cia402::Command::kDisableVoltage);
        }
        if (all) {
          phase_ = MasterPhase::kConfigured;
          held_controlword_ = static_cast<std::uint16_t>(cia402::Command::kDisableVoltage);
        } else if (++wait_ > cfg_.response_timeout_ticks) {
          fail(MasterFault::kResetTimeout);
        }
        cyclic_per_drive();
        break;
      }
      case MasterPhase::kEnabling: {
        bool all = true;
        for (int i = 0; i < N; ++i) {
          const cia402::State s = cia402::decode_statusword(st_[i].statusword);
          if (s != cia402::State::kOperationEnabled) all = false;
          st_[i].controlword = cia402::next_command_to_enable(s, st_[i].controlword);
        }
        if (all) {
          phase_ = MasterPhase::kEnabled;
        } else if (++wait_ > cfg_.response_timeout_ticks) {
          fail(MasterFault::kEnableTimeout);
        }
        cyclic_per_drive();
        break;
      }
      default:
        break;
    }
  }

  MasterPhase phase() const { return phase_; }
  MasterFault fault() const { return fault_; }
  int fault_drive() const { return fault_drive_; }
  std::uint32_t sdo_abort_code() const { return abort_code_; }
  std::uint16_t emcy_code() const { return emcy_code_; }
  std::uint16_t statusword(int i) const { return st_[i].statusword; }
  double position_rad(int i) const {
    // In double: the difference of two int32 readings can exceed 32 bits (encoder near a limit).
    return (static_cast<double>(st_[i].position_counts) - static_cast<double>(drives_[i].zero_counts)) /
           drives_[i].counts_per_rad;
  }
  std::int32_t target_counts(int i) const { return st_[i].target_counts; }
  /// TPDO1s received from drive i so far.
  std::uint64_t tpdo_count(int i) const { return st_[i].tpdos; }

  /// The configuration writes for drive i (CSP, interpolation period, PDO mapping and
  /// communication with transmission type 1, heartbeat producer).
  int config_writes(int i, std::array<SdoWrite, kConfigWrites>& w) const {
    const std::uint32_t node = drives_[i].node;
    int n = 0;
    w[n++] = {0x1017, 0, cfg_.heartbeat_producer_ms, 2};     // heartbeat producer time
    w[n++] = {0x6060, 0, 8, 1};                              // modes of operation: CSP
    w[n++] = {0x60C2, 1, cfg_.period_ms, 1};                 // interpolation period value
    w[n++] = {0x60C2, 2, static_cast<std::uint8_t>(-3), 1};  // ... in 10^-3 s
    w[n++] = {0x1400, 1, 0x80000200u + node, 4};             // RPDO1 off while mapping
    w[n++] = {0x1600, 0, 0, 1};
    w[n++] = {0x1600, 1, 0x60400010u, 4};                    // controlword, 16 bit
    w[n++] = {0x1600, 2, 0x607A0020u, 4};                    // target position, 32 bit
    w[n++] = {0x1600, 0, 2, 1};
    w[n++] = {0x1400, 1, 0x00000200u + node, 4};             // RPDO1 on
    w[n++] = {0x1800, 1, 0x80000180u + node, 4};             // TPDO1 off while mapping
    w[n++] = {0x1A00, 0, 0, 1};
    w[n++] = {0x1A00, 1, 0x60410010u, 4};                    // statusword
    w[n++] = {0x1A00, 2, 0x60640020u, 4};                    // position actual
    w[n++] = {0x1A00, 0, 2, 1};
    w[n++] = {0x1800, 2, 1, 1};                              // transmission type 1: every SYNC
    w[n++] = {0x1800, 1, 0x00000180u + node, 4};             // TPDO1 on
    return n;
  }

 private:
  static constexpr int kMaxFramesPerPoll = 64 * (N > 0 ? N : 1);

  struct DriveStatus {
    bool booted = false;
    std::uint16_t statusword = 0;
    std::uint16_t controlword = 0;
    std::int32_t position_counts = 0;
    std::int32_t target_counts = 0;
    std::uint64_t last_heartbeat_tick = 0;
    std::uint64_t tpdos = 0;
    std::uint64_t tpdos_at_reset = 0;
  };

  int drive_of(std::uint8_t node) const {
    for (int i = 0; i < N; ++i)
      if (drives_[i].node == node) return i;
    return -1;
  }

  std::int32_t to_counts(int i, double rad) const {
    const double c = rad * drives_[i].counts_per_rad + static_cast<double>(drives_[i].zero_counts);
    if (!(c > -2147483647.0 && c < 2147483647.0)) return st_[i].position_counts;  // NaN or out of range: hold
    return static_cast<std::int32_t>(c < 0 ? c - 0.5 : c + 0.5);
  }

  void fail(MasterFault why, int drive = -1) {
    if (phase_ == MasterPhase::kFault) return;
    phase_ = MasterPhase::kFault;
    fault_ = why;
    fault_drive_ = drive;
    command_all(static_cast<std::uint16_t>(cia402::Command::kQuickStop));
  }

  void handle(const CanFrame& f) {
    std::uint8_t node = 0;
    cia301::NmtState nmt{};
    cia301::Tpdo1 t{};
    cia301::SdoResponse r{};
    cia301::Emcy e{};
    if (cia301::parse_heartbeat(f, node, nmt)) {
      const int i = drive_of(node);
      if (i < 0) return;
      st_[i].last_heartbeat_tick = tick_;
      if (nmt == cia301::NmtState::kBootUp) st_[i].booted = true;
    } else if (cia301::parse_tpdo1(f, t)) {
      const int i = drive_of(t.node);
      if (i < 0) return;
      st_[i].statusword = t.statusword;
      st_[i].position_counts = t.position_counts;
      ++st_[i].tpdos;
      if (phase_ == MasterPhase::kEnabled &&
          cia402::decode_statusword(t.statusword) != cia402::State::kOperationEnabled)
        fail(MasterFault::kUnexpectedState, i);
    } else if (cia301::parse_sdo_response(f, r)) {
      on_sdo_response(r);
    } else if (cia301::parse_emcy(f, e)) {
      const int i = drive_of(e.node);
      if (i < 0) return;
      if (e.error_code != 0) {  // 0x0000: error reset / no error
        emcy_code_ = e.error_code;
        fail(MasterFault::kEmcy, i);
      }
    }
  }

  void send_config_write() {
    std::array<SdoWrite, kConfigWrites> w;
    config_writes(cur_drive_, w);
    const SdoWrite& s = w[static_cast<size_t>(cur_write_)];
    wait_ = 0;
    bus_.send(cia301::sdo_download(drives_[cur_drive_].node, s.index, s.subindex, s.value, s.size));
  }

  void on_sdo_response(const cia301::SdoResponse& r) {
    if (phase_ != MasterPhase::kConfiguring) return;
    std::array<SdoWrite, kConfigWrites> w;
    const int n = config_writes(cur_drive_, w);
    const SdoWrite& s = w[static_cast<size_t>(cur_write_)];
    if (r.node != drives_[cur_drive_].node || r.index != s.index || r.subindex != s.subindex) return;
    if (r.kind == cia301::SdoReply::kAbort) {
      abort_code_ = r.value;
      fail(MasterFault::kSdoAbort, cur_drive_);
      return;
    }
    if (r.kind != cia301::SdoReply::kDownloadOk) return;
    if (++cur_write_ == n) {
      cur_write_ = 0;
      if (++cur_drive_ == N) {
        bus_.send(cia301::nmt(cia301::NmtCommand::kStart, 0));
        phase_ = MasterPhase::kConfigured;
        held_controlword_ = static_cast<std::uint16_t>(cia402::Command::kDisableVoltage);
        for (auto& d : st_) {
          d.controlword = static_cast<std::uint16_t>(cia402::Command::kDisableVoltage);
          d.last_heartbeat_tick = tick_;  // heartbeats are watched from here on
        }
        return;
      }
    }
    send_config_write();
  }

  void hold(cia402::Command cw) {
    if (phase_ == MasterPhase::kEnabled || phase_ == MasterPhase::kEnabling || phase_ == MasterPhase::kConfigured) {
      phase_ = MasterPhase::kConfigured;
      held_controlword_ = static_cast<std::uint16_t>(cw);
    }
    command_all(static_cast<std::uint16_t>(cw));
  }

  void cyclic(std::uint16_t cw) {
    for (auto& d : st_) d.controlword = cw;
    cyclic_per_drive();
  }

  void cyclic_per_drive() {
    for (int i = 0; i < N; ++i) {
      // Until enabled, hold the target on the actual position so that enabling moves nothing.
      if (phase_ != MasterPhase::kEnabled) st_[i].target_counts = st_[i].position_counts;
      bus_.send(cia301::rpdo1_csp(drives_[i].node, st_[i].controlword, st_[i].target_counts));
    }
    bus_.send(cia301::sync_frame());
  }

  void command_all(std::uint16_t cw) {
    for (int i = 0; i < N; ++i) {
      st_[i].controlword = cw;
      bus_.send(cia301::rpdo1_csp(drives_[i].node, cw, st_[i].position_counts));
    }
    bus_.send(cia301::sync_frame());
  }

  CanBus& bus_;
  std::array<Cia402DriveConfig, N> drives_;
  Cia402MasterConfig cfg_;
  std::array<DriveStatus, N> st_{};
  MasterPhase phase_ = MasterPhase::kIdle;
  MasterFault fault_ = MasterFault::kNone;
  int fault_drive_ = -1;
  std::uint32_t abort_code_ = 0;
  std::uint16_t emcy_code_ = 0;
  std::uint64_t tick_ = 0;
  std::uint16_t wait_ = 0;
  std::uint16_t held_controlword_ = static_cast<std::uint16_t>(cia402::Command::kDisableVoltage);
  int cur_drive_ = 0, cur_write_ = 0;
};

}  // namespace ntrfc::hal
