// The board configuration loader: the input, written to a file, through load_board_config (with
// command-line overrides after a line "%%", see fuzz_support.hpp).
//
// Properties: no exception escapes the loader; it returns either a one-line error that begins
// with the file's path (or with the command-line flag at fault), or a configuration the board can
// run: finite numbers, one joint per joint of the model with a node id in 1..127, none shared,
// ordered limits, one gain per axis or joint, a whole number of milliseconds per control period,
// a heartbeat timeout above the producer time, 32-bit encoder positions over the joint's range,
// every device on a bus the config has, no identifier shared by two devices of one bus, and no
// bus above 80% of its worst-case load.
#include <cmath>
#include <set>

#include "fuzz_support.hpp"
#include "ntrfc/config/board_config.hpp"
#include "ntrfc/config/bus_load.hpp"

namespace {

using ntrfc::config::BoardConfig;

void check_config(const BoardConfig& c) {
  FUZZ_CHECK(c.model >= 0 && c.model < static_cast<int>(ntrfc::config::board_models().size()));
  FUZZ_CHECK(static_cast<int>(c.joints.size()) == c.joint_count());
  FUZZ_CHECK(std::isfinite(c.control_rate_hz) && c.control_rate_hz >= 10 && c.control_rate_hz <= 10000);
  FUZZ_CHECK(std::fabs(1000.0 / c.control_rate_hz - std::round(1000.0 / c.control_rate_hz)) <= 1e-6 * 1000.0 / c.control_rate_hz);
  FUZZ_CHECK(std::isfinite(c.duration_s) && c.duration_s >= 0);
  FUZZ_CHECK(c.rt_priority >= 1 && c.rt_priority <= 99);
  FUZZ_CHECK(!c.buses.empty());
  for (const auto& b : c.buses) FUZZ_CHECK(!b.interface.empty() && b.interface.size() <= 15);
  FUZZ_CHECK(c.heartbeat_timeout_ms > c.heartbeat_producer_ms && c.heartbeat_producer_ms >= 1);
  FUZZ_CHECK(c.response_timeout_ms >= 1 && c.ticks(c.response_timeout_ms) >= 1);
  FUZZ_CHECK(static_cast<int>(c.joints.size()) == c.joint_count());
  std::set<std::uint32_t> ids[8];  // per bus
  auto on = [&](int bus) -> std::set<std::uint32_t>& {
    FUZZ_CHECK(bus >= 0 && static_cast<std::size_t>(bus) < c.buses.size());
    return ids[static_cast<std::size_t>(bus) % 8];
  };
  for (int ji = 0; ji < static_cast<int>(c.joints.size()); ++ji) {
    const auto& j = c.joints[static_cast<std::size_t>(ji)];
    FUZZ_CHECK(j.node >= 1 && j.node <= 127);
    FUZZ_CHECK(std::isfinite(j.min) && std::isfinite(j.max) && j.min < j.max);
    FUZZ_CHECK(std::isfinite(j.max_rate) && j.max_rate > 0);
    const double cpu = j.counts_per_unit();
    FUZZ_CHECK(std::isfinite(cpu) && cpu != 0);
    for (double x : {j.min, j.max}) FUZZ_CHECK(std::fabs(x * cpu + j.zero_counts) <= 2147483647.0);
    for (std::uint32_t base : {0x080u, 0x180u, 0x200u, 0x580u, 0x600u, 0x700u})
      FUZZ_CHECK_MSG(on(c.joint_bus(ji)).insert(base + j.node).second, "a CANopen identifier is shared");
  }
  const std::size_t nc = static_cast<std::size_t>(c.cart_axes()), nj = static_cast<std::size_t>(c.joint_count());
  FUZZ_CHECK(c.k_F.size() == nc && c.rate_scale.size() == nc && c.deadband.size() == nc);
  FUZZ_CHECK(c.kP.size() == nj && c.kD.size() == nj);
  for (const auto* v : {&c.k_F, &c.rate_scale, &c.deadband, &c.kP, &c.kD})
    for (double x : *v) FUZZ_CHECK(std::isfinite(x));
  for (double k : c.k_F) FUZZ_CHECK(k <= 0);
  FUZZ_CHECK(std::isfinite(c.lpf_cutoff_hz) && c.lpf_cutoff_hz >= 0 && c.lpf_cutoff_hz < c.control_rate_hz / 2);
  FUZZ_CHECK(c.ft_base_id <= 0x7F && c.ft_axis >= 0 && c.ft_axis <= 5 && c.ft_stale_ticks >= 1);
  FUZZ_CHECK(c.ft_counts_per_force >= 1 && c.ft_counts_per_torque >= 1);
  if (!c.ft_calibration_from_bus)  // the matrix the board uses: finite in the sensor's float
    for (double x : c.ft_matrix) FUZZ_CHECK(std::isfinite(static_cast<float>(x)));
  for (std::uint32_t id = static_cast<std::uint32_t>(c.ft_base_id) << 4, k = 0; k < 16; ++k)
    FUZZ_CHECK_MSG(on(c.ft_bus_index()).insert(id + k).second, "an F/T sensor identifier is shared");
  FUZZ_CHECK(c.master_base_id + 2 <= 0x7FF && c.master_timeout_ms >= 1 && c.master_axis >= 0 && c.master_axis <= 5);
  for (std::uint32_t k = 0; k < 3; ++k)
    FUZZ_CHECK_MSG(on(c.master_bus_index()).insert(c.master_base_id + k).second, "a master link identifier is shared");
  for (const auto& l : ntrfc::config::bus_loads(c)) FUZZ_CHECK_MSG(l.load <= ntrfc::config::kMaxBusLoad, l.summary());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = ntrfc::fuzz::scratch_path(".toml");
  const auto l = ntrfc::fuzz::load_input("load_board_config", data, size, path, ntrfc::config::load_board_config);
  if (l.ok) {
    FUZZ_CHECK(l.error.empty() && l.config.source == path);
    check_config(l.config);
  } else {
    FUZZ_CHECK_MSG(ntrfc::fuzz::loader_error(l.error, path), l.error);
  }
  return 0;
}
