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

  /// velocity_window: samples between the two positions of the velocity estimate (1..16).
  Cia402ServoAmps(CanBus& bus, const std::array<Cia402DriveConfig, N>& drives, const Cia402MasterConfig& cfg,
                  int velocity_window = 8)
      : master_(bus, drives, cfg),
        period_s_(static_cast<double>(cfg.period_ms) * 1e-3),
        window_(velocity_window < 1 ? 1 : velocity_window > kMaxVelocityWindow ? kMaxVelocityWindow : velocity_window) {}

  // Lifecycle of the control tick: communication must be up (configure) and the drives enabled
  // (activate) before the loop runs; deactivate() disables them.
  bool configure() override {
    const ServoPhase p = master_.phase();
    return p == ServoPhase::kConfigured || p == ServoPhase::kEnabling || p == ServoPhase::kEnabled;
  }
  bool activate() override { return master_.phase() == ServoPhase::kEnabled; }
  void deactivate() override { master_.disable(); }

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

  void bring_up() override { master_.start(); }
  void service() override { master_.poll(); }
  bool enable() override { return master_.enable(); }
  void disable() override { master_.disable(); }
  void quick_stop() override { master_.quick_stop(); }
  bool fault_reset() override { return master_.fault_reset(); }
  void shutdown() override { master_.shutdown(); }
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
