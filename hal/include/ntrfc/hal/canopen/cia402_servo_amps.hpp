// ServoAmplifiers over CiA 402 drives in cyclic synchronous position mode, on one bus or several:
// one Cia402Master per bus (each with its SYNC), every one of them advanced from the one tick.
// A stop is every bus's: quick_stop() reaches the drives on all of them, and a fault on one bus
// (a lost heartbeat, an EMCY, bus-off) is the amplifiers' fault, which the supervisor answers with
// the quick stop of all.
//
// In the control loop: read_state() consumes the TPDO1s that answered the last SYNC (positions
// in encoder counts -> rad through each joint's counts_per_rad and zero_counts), write_command()
// sets the targets and sends RPDO1s + SYNC, so a target computed in this tick is taken by the
// drives at this tick's SYNC. Joint velocities are the difference of positions velocity_window
// samples apart over the time between them (TPDO1 carries no velocity; 0x606C would need a
// second PDO): a count of quantisation gives 1 / (counts_per_rad * window * period) rad/s of
// error, at a latency of half the window.
// Position mode only: a command's effort is ignored (CSP amplifiers close their own loops).
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "ntrfc/hal/canopen/cia402_master.hpp"
#include "ntrfc/hal/servo_amps.hpp"

namespace ntrfc::hal {

/// One joint's drive and the bus it is on.
struct Cia402Joint {
  CanBus* bus = nullptr;
  Cia402DriveConfig drive;
};

template <class Scalar, int N, int kMaxBuses = 4>
class Cia402ServoAmps final : public ServoAmplifiers<Scalar, N> {
 public:
  static constexpr int kMaxVelocityWindow = 16;
  /// TPDO1s from every drive before configure() is done: its actual position is known.
  static constexpr std::uint64_t kTpdosBeforeConfigured = 3;

  /// Every joint on one bus.
  Cia402ServoAmps(CanBus& bus, const std::array<Cia402DriveConfig, N>& drives, const Cia402MasterConfig& cfg,
                  const Clock& clock, int velocity_window = 8)
      : Cia402ServoAmps(on_one_bus(bus, drives), cfg, clock, velocity_window) {}

  /// Each joint on its bus (at most kMaxBuses of them). velocity_window: samples between the two
  /// positions of the velocity estimate (1..16).
  Cia402ServoAmps(const std::array<Cia402Joint, N>& joints, const Cia402MasterConfig& cfg, const Clock& clock, int velocity_window = 8)
      : period_s_(static_cast<double>(cfg.period_ms) * 1e-3),
        window_(velocity_window < 1 ? 1 : velocity_window > kMaxVelocityWindow ? kMaxVelocityWindow : velocity_window) {
    std::array<CanBus*, kMaxBuses> buses{};
    std::array<std::array<Cia402DriveConfig, N>, kMaxBuses> drives{};
    std::array<int, kMaxBuses> counts{};
    for (int j = 0; j < N; ++j) {
      const Cia402Joint& jt = joints[static_cast<std::size_t>(j)];
      int b = 0;
      while (b < n_buses_ && buses[static_cast<std::size_t>(b)] != jt.bus) ++b;
      if (b == n_buses_) {
        if (n_buses_ == kMaxBuses || jt.bus == nullptr) {
          bad_layout_ = true;  // configure() refuses
          continue;
        }
        buses[static_cast<std::size_t>(n_buses_++)] = jt.bus;
      }
      const std::size_t bb = static_cast<std::size_t>(b);
      where_[static_cast<std::size_t>(j)] = {b, counts[bb]};
      drives[bb][static_cast<std::size_t>(counts[bb]++)] = jt.drive;
    }
    for (int b = 0; b < n_buses_; ++b) {
      const std::size_t bb = static_cast<std::size_t>(b);
      masters_[bb].emplace(*buses[bb], drives[bb], cfg, clock, counts[bb]);
    }
  }

  // The device lifecycle. Each call that takes ticks polls the bus once (receive, then transmit)
  // and says where it stands: configure() starts the bring-up (NMT reset communication, boot-up,
  // the SDO configuration, NMT start) and is done once every drive has sent a few TPDO1s (the
  // actual positions are known); activate() runs the enable sequence with target = actual.
  Result configure() override {
    if (bad_layout_) return Result::kError;
    bool all = true;
    for (int b = 0; b < n_buses_; ++b) {
      Cia402Master<N>& m = master(b);
      if (m.phase() == ServoPhase::kIdle) m.start();
      m.poll();
      if (m.phase() == ServoPhase::kFault) return Result::kError;
      if (m.phase() != ServoPhase::kConfigured) all = false;
    }
    if (!all) return Result::kBusy;
    for (int j = 0; j < N; ++j)
      if (tpdos(j) < kTpdosBeforeConfigured) return Result::kBusy;
    return Result::kOk;
  }
  Result activate() override {
    bool all = true;
    for (int b = 0; b < n_buses_; ++b) {
      Cia402Master<N>& m = master(b);
      if (m.phase() == ServoPhase::kConfigured) m.enable();
      m.poll();
      if (m.phase() == ServoPhase::kFault) return Result::kError;
      all = all && m.phase() == ServoPhase::kEnabled;
    }
    return all ? Result::kOk : Result::kBusy;
  }
  Result deactivate() override {
    for (int b = 0; b < n_buses_; ++b) master(b).disable();
    return Result::kOk;
  }
  /// Fault reset (controlword 0x80 on a rising edge) on the buses whose master is in fault, the
  /// others held (quick stop) meanwhile. Called while the loop keeps reading and writing (which
  /// carries the reset out): it starts the reset and reports, without polling.
  Result recover() override {
    bool busy = false;
    for (int b = 0; b < n_buses_; ++b) {
      Cia402Master<N>& m = master(b);
      switch (m.phase()) {
        case ServoPhase::kFault:
          if (!m.fault_reset()) return Result::kError;
          busy = true;
          break;
        case ServoPhase::kResetting: busy = true; break;
        case ServoPhase::kConfigured: break;
        default: return Result::kError;
      }
    }
    return busy ? Result::kBusy : Result::kOk;
  }
  void service() override {
    for (int b = 0; b < n_buses_; ++b) master(b).poll();
  }
  /// Disable, then stop communication (NMT stop), on every bus.
  void shutdown() override {
    for (int b = 0; b < n_buses_; ++b) master(b).shutdown();
  }
  /// After shutdown(): each bus's NMT stop once more (Cia402Master::repeat_nmt_stop).
  void repeat_nmt_stop() {
    for (int b = 0; b < n_buses_; ++b) master(b).repeat_nmt_stop();
  }

  DeviceStatus read_state(JointState<Scalar, N>& state) override {
    for (int b = 0; b < n_buses_; ++b) master(b).receive();
    ++tick_;
    bool all_fresh = true;
    for (int i = 0; i < N; ++i) {
      Sample& s = samples_[static_cast<std::size_t>(i)];
      const std::uint64_t n = tpdos(i);
      if (n != s.tpdos) {
        s.theta = position_rad(i);
        s.tpdos = n;
        // The history holds (time, position) of the last kMaxVelocityWindow samples.
        const int head = s.filled % kMaxVelocityWindow;
        s.history[static_cast<std::size_t>(head)] = {tick_, s.theta};
        ++s.filled;
        const int back = s.filled > window_ ? window_ : s.filled - 1;
        if (back > 0) {
          const auto& old = s.history[static_cast<std::size_t>((head - back + kMaxVelocityWindow) % kMaxVelocityWindow)];
          s.thetadot = (s.theta - old.theta) / (static_cast<double>(tick_ - old.tick) * period_s_);
        }
      } else {
        all_fresh = false;
      }
      state.theta_A(i) = static_cast<Scalar>(s.theta);
      state.thetadot_A(i) = static_cast<Scalar>(s.thetadot);
    }
    if (phase() == ServoPhase::kFault) return DeviceStatus::kFault;
    return all_fresh ? DeviceStatus::kOk : DeviceStatus::kStale;
  }

  /// The targets, then each bus's RPDO1s and SYNC.
  DeviceStatus write_command(const JointCommand<Scalar, N>& command) override {
    const bool enabled = phase() == ServoPhase::kEnabled;
    if (enabled) {
      std::array<std::array<double, N>, kMaxBuses> theta{};
      for (int j = 0; j < N; ++j) {
        const Where w = where_[static_cast<std::size_t>(j)];
        theta[static_cast<std::size_t>(w.bus)][static_cast<std::size_t>(w.slot)] = static_cast<double>(command.theta_C(j));
      }
      for (int b = 0; b < n_buses_; ++b) master(b).set_targets(theta[static_cast<std::size_t>(b)]);
    }
    for (int b = 0; b < n_buses_; ++b) master(b).transmit();
    return enabled ? DeviceStatus::kOk : DeviceStatus::kFault;
  }

  /// Every bus's drives.
  void quick_stop() override {
    for (int b = 0; b < n_buses_; ++b) master(b).quick_stop();
  }
  /// A fault on any bus is the amplifiers' fault; enabled when every bus is; otherwise the least
  /// advanced bus's phase.
  ServoPhase phase() const override {
    if (n_buses_ == 0) return ServoPhase::kFault;
    ServoPhase least = ServoPhase::kEnabled;
    for (int b = 0; b < n_buses_; ++b) {
      const ServoPhase p = master(b).phase();
      if (p == ServoPhase::kFault) return ServoPhase::kFault;
      if (p != ServoPhase::kEnabled) least = p;
    }
    return least;
  }
  ServoFault fault() const override {
    for (int b = 0; b < n_buses_; ++b)
      if (master(b).phase() == ServoPhase::kFault) return master(b).fault();
    return ServoFault::kNone;
  }
  /// The joint whose drive faulted, or -1.
  int fault_joint() const override {
    for (int b = 0; b < n_buses_; ++b) {
      if (master(b).phase() != ServoPhase::kFault) continue;
      const int slot = master(b).fault_drive();
      for (int j = 0; j < N; ++j)
        if (where_[static_cast<std::size_t>(j)].bus == b && where_[static_cast<std::size_t>(j)].slot == slot) return j;
      return -1;
    }
    return -1;
  }

  /// The fault, its joint, and where the bring-up stopped (node, object, abort code or value
  /// read), e.g. "SDO abort (joint 2): node 3 0x60C2sub1: SDO abort 0x06090030 (value range exceeded)".
  void describe_error(Text& out) const override {
    ServoAmplifiers<Scalar, N>::describe_error(out);
    for (int b = 0; b < n_buses_; ++b) {
      const Cia402Master<N>& m = master(b);
      if (m.phase() != ServoPhase::kFault || m.bring_up_fault().reason == BringUpFault::Reason::kNone) continue;
      out.add(": ");
      m.bring_up_fault().describe(out);
      return;
    }
  }

  /// Joint j's drive's manufacturer device name (0x1008) as read at bring-up ("" until read).
  const char* device_name(int j) const { return master_of(j).device_name(slot_of(j)); }
  const DriveIdentity& identity(int j) const { return master_of(j).identity(slot_of(j)); }
  /// Joint j's drive was homed at bring-up (an incremental encoder).
  bool homed(int j) const { return master_of(j).homed(slot_of(j)); }

  int buses() const { return n_buses_; }
  /// Bus b's master (0 <= b < buses()).
  const Cia402Master<N>& master(int b) const { return *masters_[static_cast<std::size_t>(b)]; }
  /// The master of joint j's bus and the joint's place among its drives.
  const Cia402Master<N>& master_of(int j) const { return master(where_[static_cast<std::size_t>(j)].bus); }
  int slot_of(int j) const { return where_[static_cast<std::size_t>(j)].slot; }
  std::uint16_t statusword(int j) const { return master_of(j).statusword(slot_of(j)); }
  std::uint64_t tpdos(int j) const { return master_of(j).tpdo_count(slot_of(j)); }
  /// When joint j's drive's last heartbeat arrived (us of the board's clock).
  std::uint64_t last_heartbeat_us(int j) const { return master_of(j).last_heartbeat_us(slot_of(j)); }
  double position_rad(int j) const { return master_of(j).position_rad(slot_of(j)); }

 private:
  struct Where {
    int bus = 0, slot = 0;
  };
  static std::array<Cia402Joint, N> on_one_bus(CanBus& bus, const std::array<Cia402DriveConfig, N>& drives) {
    std::array<Cia402Joint, N> j{};
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) j[i] = {&bus, drives[i]};
    return j;
  }
  Cia402Master<N>& master(int b) { return *masters_[static_cast<std::size_t>(b)]; }

  struct Stamped {
    std::uint64_t tick = 0;
    double theta = 0.0;
  };
  struct Sample {
    double theta = 0.0, thetadot = 0.0;
    std::uint64_t tpdos = 0;
    int filled = 0;
    std::array<Stamped, kMaxVelocityWindow> history{};
  };
  std::array<std::optional<Cia402Master<N>>, kMaxBuses> masters_{};
  int n_buses_ = 0;
  bool bad_layout_ = false;
  std::array<Where, N> where_{};
  double period_s_;
  int window_;
  std::uint64_t tick_ = 0;
  std::array<Sample, N> samples_{};
};

}  // namespace ntrfc::hal
