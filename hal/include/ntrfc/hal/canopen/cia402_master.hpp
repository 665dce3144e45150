// The CANopen master for the CiA 402 drives of one bus (up to N: the first `count` of the array) in
// cyclic synchronous position (CSP) mode, composed of
// one module per CANopen service, each advanced with the time from the board's clock:
//
//   NMT                 reset communication, start, stop (cia301.hpp's frames)
//   SDO client          the configuration writes, one in flight (sdo_client.hpp)
//   heartbeat consumer  boot-up and heartbeats, lost nodes (heartbeat_consumer.hpp)
//   EMCY consumer       a drive's emergency (emcy_consumer.hpp)
//   PDO / SYNC          RPDO1 + TPDO1 mapping and the cyclic frames (csp_pdo.hpp)
//   the 402 machine     per drive: enable, quick stop, fault reset (drive_402.hpp)
//
// Phases: bring-up (NMT reset communication, boot-up, SDO configuration, NMT start) -> configured
// -> the enable sequence -> enabled (one RPDO1 per drive then SYNC every control tick; TPDO1,
// heartbeats and EMCY watched). Timeouts are in microseconds of the clock, not in ticks.
// Non-blocking: receive() and transmit() once per tick. Static memory; bounded work per call.
#pragma once

#include <array>
#include <cstdint>

#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/canopen/cia301.hpp"
#include "ntrfc/hal/canopen/cia402.hpp"
#include "ntrfc/hal/canopen/csp_pdo.hpp"
#include "ntrfc/hal/canopen/drive_402.hpp"
#include "ntrfc/hal/canopen/emcy_consumer.hpp"
#include "ntrfc/hal/canopen/heartbeat_consumer.hpp"
#include "ntrfc/hal/canopen/sdo_client.hpp"
#include "ntrfc/hal/clock.hpp"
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
  std::uint32_t heartbeat_timeout_us = 200000;
  std::uint32_t response_timeout_us = 100000;  ///< boot-up, each SDO, each enable step
};

using MasterPhase = ServoPhase;
using MasterFault = ServoFault;

template <int N>
class Cia402Master {
 public:
  using SdoWrite = canopen::SdoWrite;
  static constexpr int kConfigWrites = canopen::kCspConfigWrites;

  /// `count`: the drives of the array this master runs (1..N).
  Cia402Master(CanBus& bus, const std::array<Cia402DriveConfig, N>& drives, const Cia402MasterConfig& cfg, const Clock& clock,
               int count = N)
      : bus_(bus),
        drives_(drives),
        cfg_(cfg),
        clock_(clock),
        count_(count < 1 ? 1 : count > N ? N : count),
        heartbeats_(nodes_of(drives), count_),
        sdo_(bus),
        nodes_(nodes_of(drives)) {}

  int count() const { return count_; }
  CanBus& bus() { return bus_; }

  /// Starts the bring-up; poll() carries it on. Ends in kConfigured or kFault.
  void start() {
    phase_ = MasterPhase::kWaitBootUp;
    fault_ = MasterFault::kNone;
    for (int i = 0; i < count_; ++i) st_[static_cast<std::size_t>(i)] = canopen::Drive402{};
    heartbeats_.forget_boot_ups();
    since_us_ = now_us();
    bus_.send(cia301::nmt(cia301::NmtCommand::kResetCommunication, 0));
  }

  /// Starts the enable sequence (from kConfigured): each drive's target is set to its actual
  /// position first, so enabling moves nothing. Ends in kEnabled or kFault.
  bool enable() {
    if (phase_ != MasterPhase::kConfigured) return false;
    for (int i = 0; i < count_; ++i) st_[static_cast<std::size_t>(i)].target_counts = st_[static_cast<std::size_t>(i)].position_counts;
    phase_ = MasterPhase::kEnabling;
    since_us_ = now_us();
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
    since_us_ = now_us();
    for (int i = 0; i < count_; ++i) st_[static_cast<std::size_t>(i)].begin_reset();
    return true;
  }

  /// Per-tick target positions (rad), used from the next poll() while enabled.
  void set_targets(const std::array<double, N>& theta_rad) {
    for (int i = 0; i < count_; ++i) st_[static_cast<std::size_t>(i)].target_counts = to_counts(i, theta_rad[static_cast<std::size_t>(i)]);
  }

  /// One tick: receive() then transmit().
  void poll() {
    receive();
    transmit();
  }

  /// First half of a tick: consume the received frames (TPDO1s answering the last SYNC,
  /// heartbeats, EMCY, SDO replies) and check the heartbeats and the bus.
  void receive() {
    const std::uint64_t now = now_us();
    CanFrame f;
    for (int guard = 0; guard < kMaxFramesPerPoll && bus_.receive(f); ++guard) handle(f, now);
    if (bus_.state() == CanBusState::kBusOff && phase_ != MasterPhase::kIdle) fail(MasterFault::kBusOff);
    // Heartbeat consumer: every drive, once configured.
    if (phase_ == MasterPhase::kConfigured || phase_ == MasterPhase::kEnabling || phase_ == MasterPhase::kEnabled ||
        phase_ == MasterPhase::kResetting) {
      const int lost = heartbeats_.lost(now, cfg_.heartbeat_timeout_us);
      if (lost >= 0) fail(MasterFault::kHeartbeatLost, lost);
    }
  }

  /// Second half: advance the bring-up, enable or reset, then send the RPDO1s and SYNC (the
  /// drives take the targets set since the last tick at this SYNC).
  void transmit() {
    const std::uint64_t now = now_us();
    const bool timed_out = now - since_us_ > cfg_.response_timeout_us;
    switch (phase_) {
      case MasterPhase::kWaitBootUp:
        if (heartbeats_.all_booted()) {
          phase_ = MasterPhase::kConfiguring;
          cur_drive_ = 0;
          cur_write_ = 0;
          send_config_write(now);
        } else if (timed_out) {
          fail(MasterFault::kBootUpTimeout);
        }
        break;
      case MasterPhase::kConfiguring:
        configuring(now);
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
        for (int i = 0; i < count_; ++i) all = st_[static_cast<std::size_t>(i)].step_to_reset() && all;
        if (all) {
          phase_ = MasterPhase::kConfigured;
          held_controlword_ = static_cast<std::uint16_t>(cia402::Command::kDisableVoltage);
        } else if (timed_out) {
          fail(MasterFault::kResetTimeout);
        }
        cyclic_per_drive();
        break;
      }
      case MasterPhase::kEnabling: {
        bool all = true;
        for (int i = 0; i < count_; ++i) {
          canopen::Drive402& d = st_[static_cast<std::size_t>(i)];
          all = all && d.enabled();
          d.step_to_enable();
        }
        if (all) {
          phase_ = MasterPhase::kEnabled;
        } else if (timed_out) {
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
  std::uint32_t sdo_abort_code() const { return sdo_.abort_code(); }
  std::uint16_t emcy_code() const { return emcy_code_; }
  std::uint16_t statusword(int i) const { return st_[static_cast<std::size_t>(i)].statusword; }
  double position_rad(int i) const {
    // In double: the difference of two int32 readings can exceed 32 bits (encoder near a limit).
    const std::size_t k = static_cast<std::size_t>(i);
    return (static_cast<double>(st_[k].position_counts) - static_cast<double>(drives_[k].zero_counts)) / drives_[k].counts_per_rad;
  }
  std::int32_t target_counts(int i) const { return st_[static_cast<std::size_t>(i)].target_counts; }
  /// TPDO1s received from drive i so far.
  std::uint64_t tpdo_count(int i) const { return st_[static_cast<std::size_t>(i)].tpdos; }

  /// The configuration writes for drive i (CSP, interpolation period, PDO mapping and
  /// communication with transmission type 1, heartbeat producer).
  int config_writes(int i, std::array<SdoWrite, kConfigWrites>& w) const {
    return canopen::csp_config_writes(drives_[static_cast<std::size_t>(i)].node, cfg_.heartbeat_producer_ms, cfg_.period_ms, w);
  }

 private:
  static constexpr int kMaxFramesPerPoll = 64 * (N > 0 ? N : 1);

  static std::array<std::uint8_t, N> nodes_of(const std::array<Cia402DriveConfig, N>& d) {
    std::array<std::uint8_t, N> n{};
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) n[i] = d[i].node;
    return n;
  }
  std::uint64_t now_us() const { return clock_.now_ns() / 1000; }

  std::int32_t to_counts(int i, double rad) const {
    const std::size_t k = static_cast<std::size_t>(i);
    const double c = rad * drives_[k].counts_per_rad + static_cast<double>(drives_[k].zero_counts);
    if (!(c > -2147483647.0 && c < 2147483647.0)) return st_[k].position_counts;  // NaN or out of range: hold
    return static_cast<std::int32_t>(c < 0 ? c - 0.5 : c + 0.5);
  }

  void fail(MasterFault why, int drive = -1) {
    if (phase_ == MasterPhase::kFault) return;
    phase_ = MasterPhase::kFault;
    fault_ = why;
    fault_drive_ = drive;
    command_all(static_cast<std::uint16_t>(cia402::Command::kQuickStop));
  }

  void handle(const CanFrame& f, std::uint64_t now) {
    if (heartbeats_.on_frame(f, now)) return;
    cia301::Tpdo1 t{};
    if (cia301::parse_tpdo1(f, t)) {
      const int i = heartbeats_.index_of(t.node);
      if (i < 0) return;
      st_[static_cast<std::size_t>(i)].on_tpdo(t);
      if (phase_ == MasterPhase::kEnabled && !st_[static_cast<std::size_t>(i)].enabled()) fail(MasterFault::kUnexpectedState, i);
      return;
    }
    if (phase_ == MasterPhase::kConfiguring && sdo_.on_frame(f)) return;
    canopen::EmcyFault e;
    if (canopen::emcy_fault(f, e)) {
      const int i = heartbeats_.index_of(e.node);
      if (i < 0) return;
      emcy_code_ = e.code;
      fail(MasterFault::kEmcy, i);
    }
  }

  void send_config_write(std::uint64_t now) {
    std::array<SdoWrite, kConfigWrites> w;
    config_writes(cur_drive_, w);
    const SdoWrite& s = w[static_cast<std::size_t>(cur_write_)];
    sdo_.download(drives_[static_cast<std::size_t>(cur_drive_)].node, s.index, s.subindex, s.value, s.size, now);
  }

  void configuring(std::uint64_t now) {
    switch (sdo_.poll(now, cfg_.response_timeout_us)) {
      case canopen::SdoClient::Status::kAborted: return fail(MasterFault::kSdoAbort, cur_drive_);
      case canopen::SdoClient::Status::kTimedOut: return fail(MasterFault::kSdoTimeout, cur_drive_);
      case canopen::SdoClient::Status::kDone: break;
      default: return;
    }
    std::array<SdoWrite, kConfigWrites> w;
    if (++cur_write_ == config_writes(cur_drive_, w)) {
      cur_write_ = 0;
      if (++cur_drive_ == count_) {
        bus_.send(cia301::nmt(cia301::NmtCommand::kStart, 0));
        phase_ = MasterPhase::kConfigured;
        held_controlword_ = static_cast<std::uint16_t>(cia402::Command::kDisableVoltage);
        for (int i = 0; i < count_; ++i) st_[static_cast<std::size_t>(i)].controlword = static_cast<std::uint16_t>(cia402::Command::kDisableVoltage);
        heartbeats_.watch_from(now);  // heartbeats are watched from here on
        return;
      }
    }
    send_config_write(now);
  }

  void hold(cia402::Command cw) {
    if (phase_ == MasterPhase::kEnabled || phase_ == MasterPhase::kEnabling || phase_ == MasterPhase::kConfigured) {
      phase_ = MasterPhase::kConfigured;
      held_controlword_ = static_cast<std::uint16_t>(cw);
    }
    command_all(static_cast<std::uint16_t>(cw));
  }

  void cyclic(std::uint16_t cw) {
    for (int i = 0; i < count_; ++i) st_[static_cast<std::size_t>(i)].controlword = cw;
    cyclic_per_drive();
  }

  void cyclic_per_drive() {
    std::array<std::uint16_t, N> cws{};
    std::array<std::int32_t, N> targets{};
    for (std::size_t i = 0; i < static_cast<std::size_t>(count_); ++i) {
      // Until enabled, hold the target on the actual position so that enabling moves nothing.
      if (phase_ != MasterPhase::kEnabled) st_[i].target_counts = st_[i].position_counts;
      cws[i] = st_[i].controlword;
      targets[i] = st_[i].target_counts;
    }
    canopen::send_cyclic<N>(bus_, nodes_, cws, targets, count_);
  }

  void command_all(std::uint16_t cw) {
    std::array<std::uint16_t, N> cws{};
    std::array<std::int32_t, N> targets{};
    for (std::size_t i = 0; i < static_cast<std::size_t>(count_); ++i) {
      st_[i].controlword = cw;
      cws[i] = cw;
      targets[i] = st_[i].position_counts;
    }
    canopen::send_cyclic<N>(bus_, nodes_, cws, targets, count_);
  }

  CanBus& bus_;
  std::array<Cia402DriveConfig, N> drives_;
  Cia402MasterConfig cfg_;
  const Clock& clock_;
  int count_;
  canopen::HeartbeatConsumer<N> heartbeats_;
  canopen::SdoClient sdo_;
  std::array<std::uint8_t, N> nodes_;
  std::array<canopen::Drive402, N> st_{};
  MasterPhase phase_ = MasterPhase::kIdle;
  MasterFault fault_ = MasterFault::kNone;
  int fault_drive_ = -1;
  std::uint16_t emcy_code_ = 0;
  std::uint64_t since_us_ = 0;  ///< when the phase's current wait began
  std::uint16_t held_controlword_ = static_cast<std::uint16_t>(cia402::Command::kDisableVoltage);
  int cur_drive_ = 0, cur_write_ = 0;
};

}  // namespace ntrfc::hal
