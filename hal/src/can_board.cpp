#include "ntrfc/board/can_board.hpp"

#include <cmath>

namespace ntrfc::board {

namespace {

constexpr std::uint32_t kStdMask = 0x7FFu | hal::CanFrame::kExtendedFlag | hal::CanFrame::kRtrFlag;

void add(DeviceFilters& d, std::uint32_t id, std::uint32_t mask = kStdMask) {
  if (d.n < d.f.size()) d.f[d.n++] = {id, mask};
}

}  // namespace

hal::Cia402MasterConfig cia402_master_config(const BoardConfig& c) {
  hal::Cia402MasterConfig m;
  m.period_ms = static_cast<std::uint8_t>(std::lround(1000.0 / c.control_rate_hz));
  m.heartbeat_producer_ms = static_cast<std::uint16_t>(c.heartbeat_producer_ms);
  m.heartbeat_timeout_us = static_cast<std::uint32_t>(c.heartbeat_timeout_ms) * 1000u;
  m.response_timeout_us = static_cast<std::uint32_t>(c.response_timeout_ms) * 1000u;
  return m;
}

hal::ati::Calibration ft_calibration(const BoardConfig& c) {
  hal::ati::Calibration cal;
  for (std::size_t i = 0; i < 36; ++i) cal.matrix[i / 6][i % 6] = static_cast<float>(c.ft_matrix[i]);
  cal.counts_per_force = c.ft_counts_per_force;
  cal.counts_per_torque = c.ft_counts_per_torque;
  return cal;
}

hal::RuntimeOptions runtime_options(const BoardConfig& c) {
  hal::RuntimeOptions o;
  o.reflect = c.master_reflect;
  o.wait_for_reset = c.master_station_control;
  o.device_tare = c.ft_tare && c.ft_tare_ticks == 0;
  o.controller_tare_ticks = static_cast<std::uint16_t>(c.ft_tare ? c.ft_tare_ticks : 0);
  o.stop_hold_ticks = static_cast<std::uint32_t>(c.ticks(20));
  o.fault_hold_ticks = static_cast<std::uint32_t>(c.ticks(50));
  o.run_ticks = c.duration_s > 0 ? static_cast<std::uint64_t>(std::ceil(c.duration_s * c.control_rate_hz - 1e-9)) : 0;
  return o;
}

DeviceFilters amp_filters(const BoardConfig& c, int bus) {
  DeviceFilters d;
  for (int j = 0; j < static_cast<int>(c.joints.size()); ++j) {
    if (c.joint_bus(j) != bus) continue;
    for (std::uint32_t base : {hal::cia301::kEmcyBase, hal::cia301::kTpdo1Base, hal::cia301::kSdoTxBase, hal::cia301::kHeartbeatBase})
      add(d, base + c.joints[static_cast<std::size_t>(j)].node);
  }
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

template class CanBoard<Controller1P>;
template class CanBoard<ControllerArm>;
template class CanBoard<ControllerArm7>;

}  // namespace ntrfc::board
