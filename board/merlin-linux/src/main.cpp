// ntrfc-board: the NTRFC controller on an embedded Linux board with SocketCAN.
//
//   ntrfc-board CONFIG [--json] [--section.field=value ...]
//
// Loads the board config, opens one raw CAN socket per device (servo amplifiers, F/T sensor,
// master link; each filtered to its identifiers) and one more for the bus log, brings the bus up
// (NMT, SDO configuration, F/T calibration, enable with target = actual) and runs the control
// loop at board.control_rate with SCHED_FIFO, mlockall and clock_nanosleep(TIMER_ABSTIME); it
// says so, and goes on, when it lacks the privileges. Deadline overruns are counted. SIGINT or
// SIGTERM (or board.duration) shut down safely: quick stop, disable, NMT stop.
// Exit status: 0 after a clean stop, 1 after a fault or a runtime failure, 2 for bad input.
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ntrfc/board/can_board.hpp"
#include "ntrfc/board/bus_logger.hpp"
#include "ntrfc/config/bus_load.hpp"
#include "ntrfc/hal/can/logging_bus.hpp"
#include "ntrfc/config/cli.hpp"
#include "ntrfc/hal/can/log.hpp"
#include "ntrfc/hal/can/socketcan.hpp"
#include "ntrfc/hal/clock.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

/// A POSIX clock as the HAL's clock (hal/clock.hpp).
template <clockid_t kId>
class PosixClock final : public ntrfc::hal::Clock {
 public:
  std::uint64_t now_ns() const override {
    timespec t{};
    clock_gettime(kId, &t);
    return static_cast<std::uint64_t>(t.tv_sec) * 1000000000ULL + static_cast<std::uint64_t>(t.tv_nsec);
  }
};

/// The board's clock: CLOCK_MONOTONIC, the clock clock_nanosleep sleeps on.
const PosixClock<CLOCK_MONOTONIC> g_clock;
/// Wall-clock time for the bus log's stamps (the kernel stamps received frames the same way).
const PosixClock<CLOCK_REALTIME> g_wall_clock;
std::int64_t now_ns() { return static_cast<std::int64_t>(g_clock.now_ns()); }

nlohmann::ordered_json bus_loads_json(const std::vector<ntrfc::config::BusLoad>& loads) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const auto& l : loads) {
    nlohmann::ordered_json terms = nlohmann::ordered_json::array();
    for (const auto& t : l.terms) terms.push_back({{"what", t.what}, {"bits", t.bits}});
    a.push_back({{"bus", l.name}, {"interface", l.interface}, {"bitrate", l.bitrate_bps}, {"bits_per_period", l.bits},
                 {"load", l.load}, {"terms", terms}});
  }
  return a;
}

timespec to_timespec(std::int64_t ns) {
  timespec t{};
  t.tv_sec = static_cast<time_t>(ns / 1000000000LL);
  t.tv_nsec = static_cast<long>(ns % 1000000000LL);
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ntrfc;
  using json = nlohmann::ordered_json;
  std::string config_path;
  bool json_out = false, help_config = false;
  config::CommandLine cli("ntrfc-board", "ntrfc-board: the NTRFC controller on an embedded Linux board with SocketCAN");
  auto& program = cli.program();
  program.option("config", config_path, "the board config (TOML)")
      .flag("--json", json_out, "print one JSON object at the end")
      .flag("--help-config", help_config, "every field of the board config: type, unit, range, default, doc")
      .allow_extras()
      .footer("Any config field: --section.field=value, --joint[i].field=value (--help-config lists them).");
  const int rc0 = cli.parse(argc, argv);
  if (rc0 >= 0) return rc0;
  if (help_config) {
    std::printf("%s", config::board_config_schema().help().c_str());
    return 0;
  }
  std::vector<std::string> overrides;
  std::string why = config::take_overrides(program.remaining(), overrides);
  if (why.empty() && config_path.empty()) why = "a board config is needed";
  if (!why.empty()) {
    std::fprintf(stderr, "ntrfc-board: %s (ntrfc-board --help for usage)\n", why.c_str());
    return 2;
  }

  const config::BoardConfigLoad load = config::load_board_config(config_path, overrides);
  if (!load.ok) {
    std::fprintf(stderr, "ntrfc-board: %s\n", load.error.c_str());
    return 2;
  }
  const config::BoardConfig& cfg = load.config;

  // One socket per device, on its bus's interface, each filtered to its identifiers.
  hal::SocketCanBus amps_bus, ft_bus, master_bus;
  struct Open {
    hal::SocketCanBus* bus;
    int bus_index;
    board::DeviceFilters filters;
    const char* what;
  };
  Open opens[] = {{&amps_bus, cfg.joint_bus(0), board::amp_filters(cfg, cfg.joint_bus(0)), "servo amplifiers"},
                  {&ft_bus, cfg.ft_bus_index(), board::ft_filters(cfg), "F/T sensor"},
                  {&master_bus, cfg.master_bus_index(), board::master_filters(cfg), "master link"}};
  for (auto& o : opens) {
    const config::BusConfig& bus = cfg.buses[static_cast<std::size_t>(o.bus_index)];
    const std::string err = o.bus->open(bus.interface, bus.rcvbuf_bytes);
    if (!err.empty()) {
      std::fprintf(stderr, "ntrfc-board: %s socket: %s\n", o.what, err.c_str());
      return 1;
    }
    o.bus->set_filters(o.filters.f.data(), o.filters.n);
  }
  const std::vector<config::BusLoad> loads = config::bus_loads(cfg);
  for (const config::BusLoad& l : loads) std::fprintf(stderr, "ntrfc-board: bus %s\n", l.summary().c_str());
  // The bus log: every frame the devices send and receive goes into a lock-free ring, which a
  // thread of normal priority writes to the files (started before the loop takes SCHED_FIFO, so
  // that it does not inherit it). The loop touches no file.
  const bool logging = !cfg.log_pcap.empty() || !cfg.log_candump.empty();
  static hal::FrameLog frame_log;
  board::BusLogger logger(frame_log);
  auto log_bus = [&](hal::SocketCanBus& b, int index) {
    return hal::LoggingCanBus(b, frame_log, g_wall_clock, static_cast<std::uint8_t>(index));
  };
  hal::LoggingCanBus amps_log = log_bus(amps_bus, opens[0].bus_index), ft_log = log_bus(ft_bus, opens[1].bus_index),
                     master_log = log_bus(master_bus, opens[2].bus_index);
  if (logging) {
    std::vector<std::string> ifaces, names;
    for (const config::BusConfig& b : cfg.buses) {
      ifaces.push_back(b.interface);
      names.push_back(b.name);
    }
    const std::string err = logger.open(cfg.log_pcap, cfg.log_candump, ifaces, names);
    if (!err.empty()) {
      std::fprintf(stderr, "ntrfc-board: %s\n", err.c_str());
      return 1;
    }
    logger.start();
  }
  hal::CanBus& amps_dev = logging ? static_cast<hal::CanBus&>(amps_log) : amps_bus;
  hal::CanBus& ft_dev = logging ? static_cast<hal::CanBus&>(ft_log) : ft_bus;
  hal::CanBus& master_dev = logging ? static_cast<hal::CanBus&>(master_log) : master_bus;

  // Real-time set-up: each step says what it could not do, and the board goes on.
  if (cfg.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    std::fprintf(stderr, "ntrfc-board: mlockall: %s: memory not locked, page faults can delay ticks\n", std::strerror(errno));
  sched_param sp{};
  sp.sched_priority = cfg.rt_priority;
  const bool fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
  if (!fifo)
    std::fprintf(stderr, "ntrfc-board: SCHED_FIFO priority %d: %s: running at normal priority\n", cfg.rt_priority, std::strerror(errno));

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  board::Board1P b(cfg, {amps_dev, ft_dev, master_dev}, g_clock);
  std::fprintf(stderr, "ntrfc-board: %s on %zu bus%s at %.0f Hz (%s)\n", cfg.source.c_str(), cfg.buses.size(),
               cfg.buses.size() == 1 ? "" : "es", cfg.control_rate_hz, fifo ? "SCHED_FIFO" : "SCHED_OTHER");

  const std::int64_t period_ns = static_cast<std::int64_t>(1e9 / cfg.control_rate_hz + 0.5);
  std::int64_t deadline = now_ns();
  std::uint64_t overruns = 0, resyncs = 0;
  std::int64_t max_wake_late_ns = 0, max_tick_ns = 0;
  bool last_overran = false;
  const std::uint64_t max_ticks = 1ULL << 40;  // bounded loop: about 35 years at 1 kHz
  for (std::uint64_t k = 0; k < max_ticks && !b.done(); ++k) {
    deadline += period_ns;
    const timespec ts = to_timespec(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    const std::int64_t woke = now_ns();
    if (woke - deadline > max_wake_late_ns) max_wake_late_ns = woke - deadline;
    if (g_stop) b.request_stop();
    b.tick(last_overran);
    const std::int64_t end = now_ns();
    if (end - woke > max_tick_ns) max_tick_ns = end - woke;
    last_overran = end > deadline + period_ns;
    if (last_overran) {
      ++overruns;
      // Far behind (stopped in a debugger, a long preemption): start again from now rather than
      // run a burst of late ticks.
      if (end > deadline + 10 * period_ns) {
        deadline = end;
        ++resyncs;
      }
    }
  }
  logger.stop();
  const std::uint64_t logged = logger.written(), log_dropped = frame_log.dropped();

  const double expected = b.xdot_C() / b.k_F();
  const double mean_f = b.mean_F_M(500);
  if (json_out) {
    const json o{{"phase", hal::to_string(b.phase())},
                 {"fault", b.fault_reason()},
                 {"ticks", b.ticks()},
                 {"running_ticks", b.running_ticks()},
                 {"held_steps", b.held_steps()},
                 {"overruns", overruns},
                 {"resyncs", resyncs},
                 {"max_wake_late_us", max_wake_late_ns * 1e-3},
                 {"max_tick_us", max_tick_ns * 1e-3},
                 {"sched_fifo", fifo},
                 {"xdot_C", b.xdot_C()},
                 {"k_F", b.k_F()},
                 {"F_M_mean_last_500", std::isfinite(mean_f) ? json(mean_f) : json(nullptr)},
                 {"F_expected", expected},
                 {"bus_loads", bus_loads_json(loads)},
                 {"frames_logged", logged},
                 {"frames_log_dropped", log_dropped},
                 {"supervisor", to_string(b.supervisor().state())},
                 {"supervisor_reason", to_string(b.supervisor().last_reason())},
                 {"supervisor_transitions", b.supervisor().transitions()}};
    std::printf("%s\n", o.dump().c_str());
  } else {
    std::printf("ntrfc-board: %s%s%s after %llu ticks (%llu running, %llu overruns, worst wake-up %.0f us, worst tick %.0f us)\n",
                hal::to_string(b.phase()), b.fault_reason().empty() ? "" : ": ", b.fault_reason().c_str(),
                static_cast<unsigned long long>(b.ticks()), static_cast<unsigned long long>(b.running_ticks()),
                static_cast<unsigned long long>(overruns), max_wake_late_ns * 1e-3, max_tick_ns * 1e-3);
    std::printf("ntrfc-board: F_M %.4f N over the last 500 steps that ran; xdot_C / K_F = %.4f N\n", mean_f, expected);
    if (logging)
      std::printf("ntrfc-board: bus log: %llu frames written, %llu dropped\n", static_cast<unsigned long long>(logged),
                  static_cast<unsigned long long>(log_dropped));
  }
  return b.phase() == board::BoardPhase::kStopped ? 0 : 1;
}
