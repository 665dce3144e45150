// ntrfc-sim: the 1P laboratory on a real CAN interface, for ntrfc-board to run against.
//
//   ntrfc-sim --board BOARD.toml --scenario SCENARIO.toml [--can IFACE] [--idle-timeout S] [--json]
//
// The amplifier, the F/T sensor and the operator's station (Station1P) answer on the interfaces of
// the buses the board config puts them on (--can IFACE: all of them on IFACE), each on its own
// filtered socket. The plant advances one
// control period per SYNC. Exits 0 once the board has shut the drive down (NMT stop), 1 if no
// frame arrives for --idle-timeout seconds (default 10), 2 for bad input.
#include <poll.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "ntrfc/config/board_config.hpp"
#include "ntrfc/config/cli.hpp"
#include "ntrfc/hal/can/socketcan.hpp"
#include "ntrfc/hal/canopen/cia301.hpp"
#include "ntrfc/sim/scenario_1p.hpp"
#include "ntrfc/sim/station_1p.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  using namespace ntrfc;
  using json = nlohmann::ordered_json;
  std::string board_path, scenario_path, iface;
  double idle_timeout_s = 10;
  bool json_out = false, help_config = false;
  config::CommandLine cli("ntrfc-sim", "ntrfc-sim: the 1P laboratory on a real CAN interface, for ntrfc-board to run against");
  cli.program()
      .option("--board", board_path, "the board's config (TOML): its bus layout and scaling")
      .option("--scenario", scenario_path, "the 1P scenario (TOML): the physics and the operator")
      .option("--can", iface, "one interface for every bus (default: each [[bus]]'s interface)")
      .option("--idle-timeout", idle_timeout_s, "exit 1 after this long without a frame (s)")
      .flag("--json", json_out, "print one JSON object at the end")
      .flag("--help-config", help_config, "every field of the board config and of the 1P scenario");
  const int rc0 = cli.parse(argc, argv);
  if (rc0 >= 0) return rc0;
  if (help_config) {
    std::printf("%s\n%s", config::board_config_schema().help().c_str(), sim::scenario_1p_schema().help().c_str());
    return 0;
  }
  if (!(idle_timeout_s > 0) || !std::isfinite(idle_timeout_s)) {
    std::fprintf(stderr, "ntrfc-sim: --idle-timeout: must be a number of seconds > 0 (got %g)\n", idle_timeout_s);
    return 2;
  }
  if (board_path.empty() || scenario_path.empty()) {
    std::fprintf(stderr, "ntrfc-sim: --board and --scenario are needed (ntrfc-sim --help for usage)\n");
    return 2;
  }
  const config::BoardConfigLoad bl = config::load_board_config(board_path);
  if (!bl.ok) {
    std::fprintf(stderr, "ntrfc-sim: %s\n", bl.error.c_str());
    return 2;
  }
  const sim::ScenarioLoad sl = sim::load_scenario_1p(scenario_path, {});
  if (!sl.ok) {
    std::fprintf(stderr, "ntrfc-sim: %s\n", sl.error.c_str());
    return 2;
  }
  const config::BoardConfig& cfg = bl.config;
  auto iface_of = [&](int bus) { return iface.empty() ? cfg.buses[static_cast<std::size_t>(bus)].interface : iface; };

  hal::SocketCanBus drive_bus, ft_bus, master_bus;
  hal::SocketCanBus* buses[] = {&drive_bus, &ft_bus, &master_bus};
  const std::uint8_t node = cfg.joints[0].node;
  constexpr std::uint32_t kStd = 0x7FFu | hal::CanFrame::kExtendedFlag | hal::CanFrame::kRtrFlag;
  const hal::CanFilter drive_f[] = {{hal::cia301::kNmt, kStd}, {hal::cia301::kSync, kStd},
                                    {hal::cia301::kRpdo1Base + node, kStd}, {hal::cia301::kSdoRxBase + node, kStd}};
  const hal::CanFilter ft_f[] = {{static_cast<std::uint32_t>(cfg.ft_base_id) << 4, kStd & ~0xFu}};
  const hal::CanFilter master_f[] = {{cfg.master_base_id + 2, kStd}};
  const int bus_of[] = {cfg.joint_bus(0), cfg.ft_bus_index(), cfg.master_bus_index()};
  for (int i = 0; i < 3; ++i) {
    const std::string err = buses[i]->open(iface_of(bus_of[i]), 1 << 20);
    if (!err.empty()) {
      std::fprintf(stderr, "ntrfc-sim: %s\n", err.c_str());
      return 1;
    }
  }
  drive_bus.set_filters(drive_f, 4);
  ft_bus.set_filters(ft_f, 1);
  master_bus.set_filters(master_f, 1);

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  sim::Station1P station(cfg, sl.scenario, {drive_bus, ft_bus, master_bus});
  std::fprintf(stderr, "ntrfc-sim: 1P laboratory (%s): drive node %u on %s, F/T base 0x%02X on %s, master 0x%03X on %s\n",
               scenario_path.c_str(), node, iface_of(bus_of[0]).c_str(), cfg.ft_base_id, iface_of(bus_of[1]).c_str(),
               cfg.master_base_id, iface_of(bus_of[2]).c_str());
  pollfd fds[3];
  for (int i = 0; i < 3; ++i) fds[i] = {buses[i]->fd(), POLLIN, 0};
  int idle_ms = 0;
  const int idle_limit_ms = static_cast<int>(idle_timeout_s * 1000);
  int rc = 0;
  while (!g_stop) {
    const int n = ::poll(fds, 3, 50);
    if (n > 0) idle_ms = 0;
    else if ((idle_ms += 50) >= idle_limit_ms) {
      std::fprintf(stderr, "ntrfc-sim: no frame for %.1f s\n", idle_timeout_s);
      rc = 1;
      break;
    }
    station.poll();
    if (station.board_stopped()) break;
  }
  const auto& p = station.plant();
  if (json_out) {
    const json o{{"t_s", station.t_s()},
                 {"L_A", p.L_A()},
                 {"contact_force", p.contact_force()},
                 {"peak_contact_force", station.peak_contact_force_N()},
                 {"commands_sent", station.commands_sent()},
                 {"reflections", station.reflections()},
                 {"last_reflection", station.last_reflection_N()},
                 {"board_stopped", station.board_stopped()}};
    std::printf("%s\n", o.dump().c_str());
  } else {
    std::printf("ntrfc-sim: t = %.3f s, L_A = %.6f m, contact force %.4f N (peak %.4f N), %llu commands, %llu reflections\n",
                station.t_s(), p.L_A(), p.contact_force(), station.peak_contact_force_N(),
                static_cast<unsigned long long>(station.commands_sent()), static_cast<unsigned long long>(station.reflections()));
  }
  return rc;
}
