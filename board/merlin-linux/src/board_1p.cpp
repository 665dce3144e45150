#include "ntrfc/board/board_1p.hpp"

#include <cmath>

namespace ntrfc::board {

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
  m.heartbeat_timeout_us = static_cast<std::uint32_t>(c.heartbeat_timeout_ms) * 1000u;
  m.response_timeout_us = static_cast<std::uint32_t>(c.response_timeout_ms) * 1000u;
  return m;
}

hal::ati::Calibration calibration_of(const BoardConfig& c) {
  hal::ati::Calibration cal;
  for (std::size_t i = 0; i < 36; ++i) cal.matrix[i / 6][i % 6] = static_cast<float>(c.ft_matrix[i]);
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
  p.thetaddot_max(0) = c.thetaddot_max;
  p.xddot_M_max(0) = c.xddot_max;
  return p;
}

Board1P::Sup::Limits supervisor_limits_of(const BoardConfig& c) {
  Board1P::Sup::Limits l;
  l.dt_s = c.period_s();
  l.hold_ramp_s = c.hold_ramp_ms * 1e-3;
  l.master_timeout_ticks = static_cast<std::uint16_t>(c.ticks(c.master_timeout_ms));
  l.ft_stale_ticks = static_cast<std::uint16_t>(c.ft_stale_ticks);
  l.ft_frozen_ticks = static_cast<std::uint16_t>(c.ticks(c.ft_frozen_ms));
  l.ft_range(0) = c.ft_range;
  l.overruns_in_row = static_cast<std::uint16_t>(c.overruns_in_row);
  l.theta_min(0) = c.joints[0].min;
  l.theta_max(0) = c.joints[0].max;
  l.thetadot_max(0) = c.joints[0].max_rate;
  l.following_error_max(0) = c.following_error_max;
  l.contact_force_max = c.contact_force_max;
  return l;
}

hal::RuntimeOptions runtime_options_of(const BoardConfig& c) {
  hal::RuntimeOptions o;
  o.reflect = c.master_reflect;
  o.wait_for_reset = c.master_station_control;
  o.device_tare = c.ft_tare;
  o.stop_hold_ticks = static_cast<std::uint32_t>(c.ticks(20));
  o.fault_hold_ticks = static_cast<std::uint32_t>(c.ticks(50));
  o.run_ticks = c.duration_s > 0 ? static_cast<std::uint64_t>(std::ceil(c.duration_s * c.control_rate_hz - 1e-9)) : 0;
  return o;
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
  if (c.master_station_control) add(d, c.master_base_id + 3);
  return d;
}

Board1P::Board1P(const BoardConfig& config, Buses buses, const hal::Clock& clock, const hal::FaultSwitches* faults)
    : config_(config),
      amps_(buses.amps, drives_of(config), master_config_of(config), clock, config.velocity_window),
      ft6_(buses.ft, config.ft_base_id, calibration_of(config), static_cast<std::uint16_t>(config.ft_stale_ticks),
           config.ft_calibration_from_bus ? static_cast<std::uint16_t>(config.ticks(config.response_timeout_ms)) : 0),
      ft_(ft6_, config.ft_axis),
      master6_(buses.master, config.master_base_id, static_cast<std::uint16_t>(config.ticks(config.master_timeout_ms)),
               config.master_station_control ? static_cast<std::uint16_t>(config.ticks(config.master_control_timeout_ms)) : 0),
      master_(master6_, config.master_axis),
      faulty_(master_, ft_, amps_, &buses_, faults ? *faults : no_faults_),
      runtime_(controller_,
               faults ? Runtime::Devices{faulty_.master, faulty_.ft, faulty_.amps, &faulty_.bus}
                      : Runtime::Devices{master_, ft_, amps_, &buses_},
               supervisor_limits_of(config), runtime_options_of(config)) {
  buses_.watch(buses.amps);
  if (controller_.configure(params_of(config_)) != ConfigStatus::kOk)
    runtime_.fail("controller refused the configuration (ntrfc/servo_pd/joint limits)");
}

void Board1P::tick(bool overran) {
  runtime_.tick(hal::TickContext{overran});
  const Runtime::Record& r = runtime_.last();
  if (!r.stepped || (r.phase != BoardPhase::kRunning && r.phase != BoardPhase::kStopping)) return;
  if (r.out.status != StepStatus::kRunning) {
    ++held_steps_;  // an input was stale or invalid: the step held theta_C and measured nothing
    return;
  }
  f_ring_[valid_steps_ % f_ring_.size()] = r.out.F_M(0);
  ++valid_steps_;
  xdot_C_ = r.out.xdot_M(0) + r.out.xdot_F(0);  // s xdot_C: the operator's part of the sum (a held step has none)
}

double Board1P::mean_F_M(int window) const {
  const std::uint64_t n = valid_steps_ < static_cast<std::uint64_t>(window) ? valid_steps_ : static_cast<std::uint64_t>(window);
  if (window <= 0 || n == 0 || n > f_ring_.size()) return NAN;
  double sum = 0;
  for (std::uint64_t k = 1; k <= n; ++k) sum += f_ring_[(valid_steps_ - k) % f_ring_.size()];
  return sum / static_cast<double>(n);
}

}  // namespace ntrfc::board
