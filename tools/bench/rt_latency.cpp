// ntrfc-rt-latency: the board's real-time loop (board/merlin-linux's RtLoop, as ntrfc-board runs
// it: SCHED_FIFO, mlockall, clock_nanosleep on absolute deadlines) ticking the 6-dof board
// (BoardArm) against Station6 on in-process buses, for tools/bench/rt-latency, which runs
// cyclictest beside it. This machine has no CAN in its kernel, so the buses are in-process: the
// latency is the operating system's (what cyclictest measures too) and the tick is the board's
// own work without the socket calls. The station (the MuJoCo physics) runs after each tick, in the
// same period but outside the timed part.
//
//   ntrfc-rt-latency [--seconds S] [--priority P] [--layout CONFIG] [--scenario SCENARIO]
//
// Prints one JSON object: the wake-up latency and the tick duration (min, p50, p99, p99.9, max,
// microseconds), overruns, and whether SCHED_FIFO and mlockall took.
#include <sched.h>
#include <sys/mman.h>

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "ntrfc/board/latency_json.hpp"
#include "ntrfc/board/rt_loop.hpp"
#include "ntrfc/config/cli.hpp"
#include "ntrfc/sim/can_lab_6dof.hpp"

int main(int argc, char** argv) {
  using namespace ntrfc;
  double seconds = 30;
  int priority = 80;
  std::string layout_path = std::string(NTRFC_SOURCE_DIR) + "/board/merlin-linux/config/merlin_3bus.toml";
  std::string scenario_path = std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/6dof_corner.toml";
  config::CommandLine cli("ntrfc-rt-latency", "ntrfc-rt-latency: the board's real-time loop on the 6-dof board against Station6 in-process");
  cli.program()
      .option("--seconds", seconds, "how long to run (s)")
      .option("--priority", priority, "SCHED_FIFO priority (1..99)")
      .option("--layout", layout_path, "the board config (bus layout)")
      .option("--scenario", scenario_path, "the 6-dof scenario (physics, operator)");
  const int rc0 = cli.parse(argc, argv);
  if (rc0 >= 0) return rc0;
  if (!(seconds > 0 && seconds <= 3600) || priority < 1 || priority > 99) {
    std::fprintf(stderr, "ntrfc-rt-latency: --seconds must be in (0, 3600] and --priority in 1..99\n");
    return 2;
  }
  const auto bl = config::load_board_config(layout_path);
  if (!bl.ok) {
    std::fprintf(stderr, "ntrfc-rt-latency: %s\n", bl.error.c_str());
    return 2;
  }
  // The board's overrun watchdog (3 in a row: a fault) is set out of reach here, so that the
  // measurement goes on through a late tick; the overruns are counted and reported.
  const auto sl = sim::load_scenario_6dof(scenario_path, {"run.duration=3600", "supervisor.overruns_in_row=60000"});
  if (!sl.ok) {
    std::fprintf(stderr, "ntrfc-rt-latency: %s\n", sl.error.c_str());
    return 2;
  }
  sim::CanLab6 lab(sl.scenario, bl.config);  // bring-up and enabling happen here, before real time
  if (!lab.error().empty()) {
    std::fprintf(stderr, "ntrfc-rt-latency: %s\n", lab.error().c_str());
    return 1;
  }
  const bool locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  sched_param sp{};
  sp.sched_priority = priority;
  const bool fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
  const std::int64_t period_ns = static_cast<std::int64_t>(1e9 / lab.config().control_rate_hz + 0.5);
  const std::uint64_t ticks = static_cast<std::uint64_t>(seconds * lab.config().control_rate_hz);
  board::RtLoop loop(period_ns, static_cast<std::size_t>(ticks));
  std::uint64_t k = 0;
  loop.run([&](bool overran) { lab.tick_board(overran); }, [&] { lab.tick_station(); }, [&] { return k++ >= ticks; });
  const nlohmann::ordered_json o{{"period_us", period_ns * 1e-3},
                                 {"priority", priority},
                                 {"sched_fifo", fifo},
                                 {"mlockall", locked},
                                 {"ticks", ticks},
                                 {"overruns", loop.overruns()},
                                 {"board_phase", hal::to_string(lab.board().phase())},
                                 {"wake_latency_us", board::latency_json(loop.wake_log().summary())},
                                 {"tick_us", board::latency_json(loop.tick_log().summary())}};
  std::printf("%s\n", o.dump().c_str());
  return 0;
}
