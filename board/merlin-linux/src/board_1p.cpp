#include "ntrfc/board/board_1p.hpp"

#include <cmath>

namespace ntrfc::board {

const char* to_string(BoardPhase p) {
  switch (p) {
    case BoardPhase::kBringUp: return "bring-up";
    case BoardPhase::kEnabling: return "enabling";
    case BoardPhase::kRunning: return "running";
    case BoardPhase::kStopping: return "stopping";
    case BoardPhase::kStopped: return "stopped";
    case BoardPhase::kFault: return "fault";
  }
  return "?";
}

namespace {

constexpr std::uint32_t kStdMask = 0x7FFu | hal::CanFrame::kExtendedFlag | hal::CanFrame::kRtrFlag;

void add(DeviceFilters& d, std::uint32_t id, std::uint32_t mask = kStdMask) {
  if (d.n < d.f.size()) d.f[d.n++] = {id, mask};
}

std::array<hal::Cia402DriveConfig, 1> drives_of(const BoardConfig& c) {
  return {hal::Cia402DriveConfig{c.joints[0].node, c.joints[0].counts_per_unit(), c.joints[0].zero_counts}};
}

hal::Cia402MasterConfig master_config_of(const BoardConfig& c) {
  hal::Cia402MasterConfig m;
  m.period_ms = static_cast<std::uint8_t>(std::lround(1000.0 / c.control_rate_hz));
  m.heartbeat_producer_ms = static_cast<std::uint16_t>(c.heartbeat_producer_ms);
  m.heartbeat_timeout_ticks = static_cast<std::uint16_t>(c.ticks(c.heartbeat_timeout_ms));
  m.response_timeout_ticks = static_cast<std::uint16_t>(c.ticks(c.response_timeout_ms));
  return m;
}

hal::ati::Calibration calibration_of(const BoardConfig& c) {
  hal::ati::Calibration cal;
  cal.matrix = c.ft_matrix;
  cal.counts_per_force = c.ft_counts_per_force;
  cal.counts_per_torque = c.ft_counts_per_torque;
  return cal;
}

Board1P::Controller::Params params_of(const BoardConfig& c) {
  Board1P::Controller::Params p;
  p.dt_s = c.period_s();
  p.law.K_F(0) = c.k_F[0];
  p.law.rate_scale(0) = c.rate_scale[0];
  p.fma.deadband_S(0) = c.deadband[0];
  p.fma.lpf_cutoff_hz = c.lpf_cutoff_hz;
  p.servo.kP(0) = c.kP[0];
  p.servo.kD(0) = c.kD[0];
  p.theta_min(0) = c.joints[0].min;
  p.theta_max(0) = c.joints[0].max;
  p.thetadot_max(0) = c.joints[0].max_rate;
  return p;
}

}  // namespace

DeviceFilters amp_filters(const BoardConfig& c) {
  DeviceFilters d;
  for (const auto& j : c.joints)
    for (std::uint32_t base : {hal::cia301::kEmcyBase, hal::cia301::kTpdo1Base, hal::cia301::kSdoTxBase, hal::cia301::kHeartbeatBase})
      add(d, base + j.node);
  return d;
}

DeviceFilters ft_filters(const BoardConfig& c) {
  DeviceFilters d;
  add(d, static_cast<std::uint32_t>(c.ft_base_id) << 4, kStdMask & ~0xFu);
  return d;
}

DeviceFilters master_filters(const BoardConfig& c) {
  DeviceFilters d;
  add(d, c.master_base_id);
  add(d, c.master_base_id + 1);
  return d;
}

Board1P::Board1P(const BoardConfig& config, Buses buses)
    : config_(config),
      buses_(buses),
      amps_(buses.amps, drives_of(config), master_config_of(config), config.velocity_window),
      ft6_(buses.ft, config.ft_base_id, calibration_of(config), static_cast<std::uint16_t>(config.ft_stale_ticks)),
      ft_(ft6_, config.ft_axis),
      cal_reader_(buses.ft, config.ft_base_id, static_cast<std::uint16_t>(config.ticks(config.response_timeout_ms))),
      master6_(buses.master, config.master_base_id, static_cast<std::uint16_t>(config.ticks(config.master_timeout_ms))),
      master_(master6_, config.master_axis),
      tick_(controller_, master_, ft_, amps_) {
  if (controller_.configure(params_of(config_)) != ConfigStatus::kOk) {
    fail("controller refused the configuration (ntrfc/servo_pd/joint limits)");
    return;
  }
  amps_.bring_up();
  if (config_.ft_calibration_from_bus) cal_reader_.start();
  else calibrated_ = true;
}

void Board1P::fail(const std::string& why) {
  if (phase_ != BoardPhase::kFault) fault_reason_ = why;
  phase_ = BoardPhase::kFault;
  phase_ticks_ = 0;
}

void Board1P::tick() {
  ++ticks_;
  ++phase_ticks_;
  switch (phase_) {
    case BoardPhase::kBringUp: bring_up(); break;
    case BoardPhase::kEnabling: enabling(); break;
    case BoardPhase::kRunning: running(); break;
    case BoardPhase::kStopping: stopping(); break;
    case BoardPhase::kStopped: break;
    case BoardPhase::kFault:
      // The amplifiers hold their quick stop; after a short hold, disable and NMT stop.
      if (!shut_down_) {
        amps_.service();
        if (phase_ticks_ > config_.ticks(50)) {
          amps_.shutdown();
          shut_down_ = true;
        }
      }
      break;
  }
}

void Board1P::drain_master() {
  // Keep the master link's queue short and its timeout current while the loop is not running.
  Cartesian<Scalar, 6> xdot;
  master6_.read_rate(xdot);
}

void Board1P::bring_up() {
  amps_.service();
  drain_master();
  if (!calibrated_) {
    using R = hal::ati::AtiCalibrationReader::Result;
    const R r = cal_reader_.poll();
    if (r == R::kDone) {
      ft6_.set_calibration(cal_reader_.calibration());
      calibrated_ = true;
    } else if (r != R::kBusy) {
      return fail(std::string("F/T sensor: calibration read-out ") + (r == R::kTimeout ? "timed out" : "gave a bad calibration") +
                  " at step " + std::to_string(cal_reader_.step()));
    }
  }
  if (amps_.phase() == hal::ServoPhase::kFault)
    return fail(std::string("servo amplifiers: ") + hal::to_string(amps_.fault()) + " (joint " + std::to_string(amps_.fault_joint()) + ")");
  if (stop_requested_) {
    amps_.shutdown();
    phase_ = BoardPhase::kStopped;
    return;
  }
  // Configured, calibrated, and a few cycles of TPDOs so that the actual position is known.
  if (amps_.phase() == hal::ServoPhase::kConfigured && calibrated_ && amps_.master().tpdo_count(0) >= 3) {
    if (config_.ft_tare) ft6_.tare();
    amps_.enable();
    phase_ = BoardPhase::kEnabling;
    phase_ticks_ = 0;
  }
}

void Board1P::enabling() {
  if (amps_.phase() == hal::ServoPhase::kEnabled) {
    // Arm the controller at the measured position (read_state consumes this period's TPDO),
    // then keep the drives on their actual position until the first step.
    if (!tick_.start()) return fail("control tick refused to start (a device did not configure or the joints did not read)");
    hal::JointCommand<Scalar, 1> hold;
    hold.theta_C = controller_.theta_C();
    amps_.write_command(hold);
    phase_ = BoardPhase::kRunning;
    phase_ticks_ = 0;
    return;
  }
  amps_.service();
  drain_master();
  if (amps_.phase() == hal::ServoPhase::kFault)
    fail(std::string("servo amplifiers: ") + hal::to_string(amps_.fault()) + " while enabling");
}

void Board1P::running() {
  const auto& out = tick_.tick();
  ++running_ticks_;
  if (out.status != StepStatus::kRunning) {
    ++held_steps_;  // an input was stale or invalid: the step held theta_C and measured nothing
  } else {
    f_ring_[valid_steps_ % f_ring_.size()] = out.F_M(0);
    ++valid_steps_;
  }
  xdot_C_ = out.xdot_M(0) + out.xdot_F(0);  // s xdot_C: the operator's part of the sum
  if (config_.master_reflect) {
    Cartesian<Scalar, 6> F = Cartesian<Scalar, 6>::Zero();
    F(config_.master_axis < 3 ? config_.master_axis : 0) = out.F_M(0);
    master6_.write_reflection(F);
  }
  if (amps_.phase() == hal::ServoPhase::kFault)
    return fail(std::string("servo amplifiers: ") + hal::to_string(amps_.fault()) + " (joint " + std::to_string(amps_.fault_joint()) + ")");
  const bool time_up = config_.duration_s > 0 && static_cast<double>(running_ticks_) * config_.period_s() >= config_.duration_s;
  if (stop_requested_ || time_up) {
    amps_.quick_stop();
    phase_ = BoardPhase::kStopping;
    phase_ticks_ = 0;
  }
}

void Board1P::stopping() {
  amps_.service();
  if (phase_ticks_ >= config_.ticks(20)) {
    tick_.stop();  // deactivate: disable voltage
    amps_.shutdown();
    phase_ = BoardPhase::kStopped;
  }
}

double Board1P::mean_F_M(int window) const {
  const std::uint64_t n = valid_steps_ < static_cast<std::uint64_t>(window) ? valid_steps_ : static_cast<std::uint64_t>(window);
  if (window <= 0 || n == 0 || n > f_ring_.size()) return NAN;
  double sum = 0;
  for (std::uint64_t k = 1; k <= n; ++k) sum += f_ring_[(valid_steps_ - k) % f_ring_.size()];
  return sum / static_cast<double>(n);
}

}  // namespace ntrfc::board
