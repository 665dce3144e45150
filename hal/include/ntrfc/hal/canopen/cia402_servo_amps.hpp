// ServoAmplifiers over CiA 402 drives in cyclic synchronous position mode (Cia402Master).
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

#include "ntrfc/hal/canopen/cia402_master.hpp"
#include "ntrfc/hal/servo_amps.hpp"

namespace ntrfc::hal {

template <class Scalar, int N>
class Cia402ServoAmps final : public ServoAmplifiers<Scalar, N> {
 public:
  static constexpr int kMaxVelocityWindow = 16;
  /// TPDO1s from every drive before configure() is done: its actual position is known.
  static constexpr std::uint64_t kTpdosBeforeConfigured = 3;

  /// velocity_window: samples between the two positions of the velocity estimate (1..16).
  Cia402ServoAmps(CanBus& bus, const std::array<Cia402DriveConfig, N>& drives, const Cia402MasterConfig& cfg,
                  const Clock& clock, int velocity_window = 8)
      : master_(bus, drives, cfg, clock),
        period_s_(static_cast<double>(cfg.period_ms) * 1e-3),
        window_(velocity_window < 1 ? 1 : velocity_window > kMaxVelocityWindow ? kMaxVelocityWindow : velocity_window) {}

  // The device lifecycle. Each call that takes ticks polls the bus once (receive, then transmit)
  // and says where it stands: configure() starts the bring-up (NMT reset communication, boot-up,
  // the SDO configuration, NMT start) and is done once every drive has sent a few TPDO1s (the
  // actual positions are known); activate() runs the enable sequence with target = actual.
  Result configure() override {
    if (master_.phase() == ServoPhase::kIdle) master_.start();
    master_.poll();
    if (master_.phase() == ServoPhase::kFault) return Result::kError;
    if (master_.phase() != ServoPhase::kConfigured) return Result::kBusy;
    for (int i = 0; i < N; ++i)
      if (master_.tpdo_count(i) < kTpdosBeforeConfigured) return Result::kBusy;
    return Result::kOk;
  }
  Result activate() override {
    if (master_.phase() == ServoPhase::kConfigured) master_.enable();
    master_.poll();
    if (master_.phase() == ServoPhase::kFault) return Result::kError;
    return master_.phase() == ServoPhase::kEnabled ? Result::kOk : Result::kBusy;
  }
  Result deactivate() override {
    master_.disable();
    return Result::kOk;
  }
  /// Fault reset (controlword 0x80 on a rising edge). Called while the loop keeps reading and
  /// writing (which carries the reset out): it starts the reset and reports, without polling.
  Result recover() override {
    switch (master_.phase()) {
      case ServoPhase::kFault: return master_.fault_reset() ? Result::kBusy : Result::kError;
      case ServoPhase::kResetting: return Result::kBusy;
      case ServoPhase::kConfigured: return Result::kOk;
      default: return Result::kError;
    }
  }
  void service() override { master_.poll(); }
  /// Disable, then stop communication (NMT stop).
  void shutdown() override { master_.shutdown(); }

  DeviceStatus read_state(JointState<Scalar, N>& state) override {
    master_.receive();
    ++tick_;
    bool all_fresh = true;
    for (int i = 0; i < N; ++i) {
      Sample& s = samples_[static_cast<std::size_t>(i)];
      const std::uint64_t n = master_.tpdo_count(i);
      if (n != s.tpdos) {
        s.theta = master_.position_rad(i);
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
    if (master_.phase() == ServoPhase::kFault) return DeviceStatus::kFault;
    return all_fresh ? DeviceStatus::kOk : DeviceStatus::kStale;
  }

  DeviceStatus write_command(const JointCommand<Scalar, N>& command) override {
    const bool enabled = master_.phase() == ServoPhase::kEnabled;
    if (enabled) {
      std::array<double, N> theta{};
      for (int i = 0; i < N; ++i) theta[static_cast<std::size_t>(i)] = static_cast<double>(command.theta_C(i));
      master_.set_targets(theta);
    }
    master_.transmit();
    return enabled ? DeviceStatus::kOk : DeviceStatus::kFault;
  }

  void quick_stop() override { master_.quick_stop(); }
  ServoPhase phase() const override { return master_.phase(); }
  ServoFault fault() const override { return master_.fault(); }
  int fault_joint() const override { return master_.fault_drive(); }

  const Cia402Master<N>& master() const { return master_; }

 private:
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
  Cia402Master<N> master_;
  double period_s_;
  int window_;
  std::uint64_t tick_ = 0;
  std::array<Sample, N> samples_{};
};

}  // namespace ntrfc::hal
