// ntrfc-lab: the board and its laboratory in one process, on the wall clock, for the operator's
// side: ntrfc-board's 1P board (the one runtime, the CiA 402 master, the F/T driver, the master
// link, the supervisor) against host-sim's 1P laboratory (the plant behind the drive emulator, the
// F/T sensor's emulator) on in-process buses, one tick a control period (clock_nanosleep to
// absolute deadlines), with the board's telemetry ([telemetry]) and, with --station=external, the
// master link over UDP to ntrfc-station.
//
//   ntrfc-lab --board BOARD.toml [--scenario SCENARIO.toml] [--station=scenario|external]
//             [--duration S] [--json] [--section.field=value ...]   (board config fields)
//
// --station=scenario (default): the laboratory's station sends the scenario's rate profile.
// --station=external: the board takes its commands from master.station_address:station_port
// (master.transport = "udp", station control on: ntrfc-station's e-stop and reset act).
// Deadline overruns are counted and reported; the supervisor faults only on 1000 in a row (the
// plant waits for the board's SYNC: a desktop's jitter is no danger to it).
// Runs for --duration seconds (0: until SIGINT/SIGTERM), then stops the board safely. Exit status:
// 0 after a clean stop, 1 after a fault, 2 for bad input.
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ntrfc/board/rt_loop.hpp"
#include "ntrfc/board/telemetry.hpp"
#include "ntrfc/config/cli.hpp"
#include "ntrfc/sim/can_lab_1p.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  using namespace ntrfc;
  std::string board_path, scenario_path = "host-sim/scenarios/1p_paper.toml", station = "scenario";
  double duration_s = 0;
  bool json_out = false;
  config::CommandLine cli("ntrfc-lab", "ntrfc-lab: ntrfc-board's board against the 1P laboratory in one process, in real time");
  auto& program = cli.program();
  program.option("--board", board_path, "the board config (TOML)")
      .option("--scenario", scenario_path, "the 1P scenario: plant, environment, rate profile")
      .option("--station", station, "who sends the rate commands: scenario (the scenario's profile) or external (ntrfc-station)")
      .option("--duration", duration_s, "seconds to run (0: until SIGINT/SIGTERM)")
      .flag("--json", json_out, "print one JSON object at the end")
      .allow_extras()
      .footer("Any board config field: --section.field=value.");
  const int rc0 = cli.parse(argc, argv);
  if (rc0 >= 0) return rc0;
  std::vector<std::string> overrides;
  std::string why = config::take_overrides(program.remaining(), overrides);
  if (why.empty() && board_path.empty()) why = "--board: a board config is needed";
  if (why.empty() && !(duration_s >= 0)) why = "--duration: must be 0 or more";
  if (why.empty() && station != "scenario" && station != "external") why = "--station: \"" + station + "\" is not scenario or external";
  if (!why.empty()) {
    std::fprintf(stderr, "ntrfc-lab: %s (ntrfc-lab --help for usage)\n", why.c_str());
    return 2;
  }
  const bool external = station == "external";
  config::BoardConfigLoad bl = config::load_board_config(board_path, overrides);
  if (!bl.ok) {
    std::fprintf(stderr, "ntrfc-lab: %s\n", bl.error.c_str());
    return 2;
  }
  // The laboratory's time is the drives' SYNC count, not the wall clock: a late tick is late for
  // the operator only. Overruns are counted (the telemetry, the summary); the supervisor faults
  // only on a second of them in a row (a stalled desktop), not on a desktop's ordinary jitter.
  bl.config.overruns_in_row = 1000;
  if (external && (bl.config.master_on_can() || !bl.config.master_station_control)) {
    std::fprintf(stderr, "ntrfc-lab: %s: master.transport: --station=external needs \"udp\" with master.station_control = true\n",
                 bl.config.source.c_str());
    return 2;
  }
  const sim::ScenarioLoad sl = sim::load_scenario_1p(scenario_path, {});
  if (!sl.ok) {
    std::fprintf(stderr, "ntrfc-lab: %s\n", sl.error.c_str());
    return 2;
  }
  if (std::fabs(sl.scenario.control_rate_hz - bl.config.control_rate_hz) > 1e-9 * bl.config.control_rate_hz) {
    std::fprintf(stderr, "ntrfc-lab: %s: run.control_rate: %g Hz, the board runs at %g Hz (%s)\n", scenario_path.c_str(),
                 sl.scenario.control_rate_hz, bl.config.control_rate_hz, bl.config.source.c_str());
    return 2;
  }
  sim::CanLab1P lab(bl.config, sl.scenario, {nullptr, external});
  if (!lab.ok()) {
    std::fprintf(stderr, "ntrfc-lab: %s\n", lab.error.c_str());
    return 2;
  }
  const config::BoardConfig& cfg = lab.cfg;
  board::TelemetrySender telemetry;
  if (const std::string err = board::start_telemetry(telemetry, cfg); !err.empty()) {
    std::fprintf(stderr, "ntrfc-lab: %s\n", err.c_str());
    return 1;
  }
  board::BoardTelemetryPublisher<board::Board1P> publisher(telemetry, cfg);
  if (telemetry.is_open()) lab.board->set_telemetry(&publisher);

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::fprintf(stderr, "ntrfc-lab: %s against %s at %g Hz; commands from %s%s\n", cfg.source.c_str(), scenario_path.c_str(),
               cfg.control_rate_hz, external ? "the station at " : "the scenario",
               external ? (cfg.master_station_address + ":" + std::to_string(cfg.master_station_port)).c_str() : "");
  if (cfg.telemetry_on())
    std::fprintf(stderr, "ntrfc-lab: telemetry to %s:%d, %g records a second\n", cfg.telemetry_address.c_str(), cfg.telemetry_port,
                 cfg.control_rate_hz / cfg.telemetry_decimation());

  const std::int64_t period_ns = static_cast<std::int64_t>(std::llround(cfg.period_s() * 1e9));
  const std::uint64_t run_ticks = duration_s > 0 ? static_cast<std::uint64_t>(std::llround(duration_s * cfg.control_rate_hz)) : 0;
  board::RtLoop loop(period_ns, static_cast<std::size_t>(std::min(3600.0, duration_s > 0 ? duration_s + 1 : 60.0) * cfg.control_rate_hz));
  loop.run(
      [&](bool overran) {
        if (g_stop || (run_ticks && lab.board->ticks() >= run_ticks)) lab.board->request_stop();
        lab.board->tick(overran);
      },
      [&] {
        lab.station->poll();
        lab.clock.advance_ns(static_cast<std::uint64_t>(period_ns));
      },
      [&] { return lab.board->done(); });
  lab.board->set_telemetry(nullptr);
  telemetry.stop();

  const auto& b = *lab.board;
  const double expected = b.k_F() != 0 ? b.xdot_C() / b.k_F() : 0.0;
  const double mean_f = b.mean_F_M(500);
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
  if (json_out) {
    const nlohmann::ordered_json o{{"phase", hal::to_string(b.phase())},
                                   {"fault", b.fault_reason()},
                                   {"ticks", b.ticks()},
                                   {"running_ticks", b.running_ticks()},
                                   {"overruns", loop.overruns()},
                                   {"max_wake_late_us", loop.max_wake_late_ns() * 1e-3},
                                   {"xdot_C", b.xdot_C()},
                                   {"k_F", b.k_F()},
                                   {"F_M_mean_last_500", num(mean_f)},
                                   {"F_expected", expected},
                                   {"contact_force_N", lab.station->plant().contact_force()},
                                   {"supervisor", to_string(b.supervisor().state())},
                                   {"supervisor_reason", to_string(b.supervisor().last_reason())},
                                   {"resets", b.resets()},
                                   {"resets_refused", b.resets_refused()},
                                   {"commands", lab.master_udp ? lab.master_udp->commands() : 0},
                                   {"forged", lab.master_udp ? lab.master_udp->forged() : 0},
                                   {"replayed", lab.master_udp ? lab.master_udp->replayed() : 0},
                                   {"foreign", lab.b_master_net.foreign()},
                                   {"telemetry_sent", telemetry.sent()},
                                   {"telemetry_dropped", telemetry.dropped()}};
    std::printf("%s\n", o.dump().c_str());
  } else {
    std::printf("ntrfc-lab: %s%s%s after %llu ticks (%llu running, %llu overruns)\n", hal::to_string(b.phase()),
                b.fault_reason().empty() ? "" : ": ", b.fault_reason().c_str(), static_cast<unsigned long long>(b.ticks()),
                static_cast<unsigned long long>(b.running_ticks()), static_cast<unsigned long long>(loop.overruns()));
    std::printf("ntrfc-lab: F_M %.4f N over the last 500 steps that ran; xdot_C / K_F = %.4f N; supervisor %s (%s)\n", mean_f, expected,
                to_string(b.supervisor().state()), to_string(b.supervisor().last_reason()));
  }
  return b.phase() == board::BoardPhase::kStopped ? 0 : 1;
}
