// ntrfc-r5-board-1p: the paper's 1P device controlled from the first Cortex-R5F (rpu-cpu[0])
// through the ZynqMP's CAN0: the one board runtime, the CiA 402 master, the ATI driver, the master
// link and the supervisor (CanBoard, the Linux board's composition), on a config baked from
// board/zynqmp-r5/config/board_1p.toml, ticked at 1 kHz on absolute TTC deadlines. The plant core
// (plant_1p.cpp, rpu-cpu[1]) answers on CAN1 of the same QEMU bus.
//
// It waits for the plant core, runs bring-up, enable and the configured duration, stops, repeats
// the NMT stop, and then prints: the ticks, the overruns and the worst wake-up lateness; the time
// to running; the steady force against xdot_C/K_F; the stop; the plant's figures. The exit status
// is the number of failed checks. Built with NTRFC_R5_EXPECT_HEARTBEAT_LOSS (ntrfc-r5-board-1p-hb-loss)
// it checks instead that the drive's lost heartbeat stopped the arm in time.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <new>

#include "board_1p.hpp"
#include "ntrfc/hal/can/zynqmp_can.hpp"
#include "ntrfc/r5/deadline_loop.hpp"
#include "ntrfc/r5/mailbox.hpp"
#include "ntrfc/r5/one_bus.hpp"
#include "ntrfc/r5/runtime.hpp"
#include "ntrfc/r5/self_test.hpp"

namespace {

using ntrfc::r5::check;
using ntrfc::r5::Line;
using Config = ntrfc::config::BakedBoard<1>;
using OneBus = ntrfc::r5::OneBusBoard<ntrfc::board::Controller1P, Config>;
using Phase = ntrfc::board::BoardPhase;

/// Waits until `flag` is set or `timeout_ns` passes on `clock`; the flag's value.
std::uint32_t wait_for(const volatile std::uint32_t& flag, const ntrfc::hal::Clock& clock, std::uint64_t timeout_ns) {
  const std::uint64_t until = clock.now_ns() + timeout_ns;
  for (std::uint64_t spin = 0; flag == 0 && clock.now_ns() < until && spin < 1000000000ull; ++spin) {
  }
  return flag;
}

alignas(OneBus) unsigned char board_storage[sizeof(OneBus)];

}  // namespace

int main() {
  Line().s("ntrfc-r5 board: Cortex-R5F MPIDR ").x(ntrfc::r5::mpidr()).s(", the 1P device through CAN0 at 1 kHz").out();
  ntrfc::r5::TtcClock clock(0);
  clock.start();
  ntrfc::hal::ZynqMpCan can0(ntrfc::hal::zynqmp_can::kCan0Base, &clock);
  check(can0.start(4, 0x1C), "CAN0 leaves configuration mode (1 Mbit/s timing)");
  volatile ntrfc::r5::Mailbox& mb = ntrfc::r5::mailbox();
  check(wait_for(mb.plant_ready, clock, 5000000000ull) != 0, "the plant core is up on CAN1");

  const Config cfg = ntrfc::baked::board_1p();
  check(ntrfc::r5::controller_self_test<ntrfc::board::Controller1P>(cfg), "self-test: the controller and the supervisor on the baked config");
  OneBus* one_bus = new (board_storage) OneBus(can0, cfg, clock);  // placement: static storage, no heap
  check(one_bus->attached(), "the amplifiers, the sensor and the master link share CAN0");
  OneBus::Board& b = one_bus->board();

  const std::uint64_t run_ticks = ntrfc::board::runtime_options(cfg).run_ticks;
  std::uint64_t running_at = 0, stopped_at_ns = 0;  // the tick the supervisor left kEnabled
  double steady_F = NAN, steady_expected = NAN;
  ntrfc::r5::DeadlineLoop loop(clock, static_cast<std::uint64_t>(std::llround(1e9 * cfg.period_s())));
  loop.run(
      [&](bool overran) {
        b.tick(overran);
        if (running_at == 0 && b.phase() == Phase::kRunning) running_at = b.ticks();
        if (stopped_at_ns == 0 && b.supervisor().state() != ntrfc::SupervisorState::kEnabled && running_at != 0) stopped_at_ns = clock.now_ns();
        if (b.running_ticks() + 1 == run_ticks && b.phase() == Phase::kRunning) {  // the last running tick: the steady state
          steady_F = b.mean_F_M(1000);
          steady_expected = b.xdot_C() / cfg.k_F[0];
        }
      },
      [&] { return b.done(); }, run_ticks + 5000);
  for (int k = 0; k < 5; ++k) b.repeat_shutdown();  // a lost frame must not leave the drive operational
  mb.board_done = 1;
  ntrfc::r5::publish();
  const std::uint32_t capture = wait_for(mb.capture_done, clock, 10000000000ull);

  Line()
      .s("ntrfc-r5 board: ticks ")
      .u(loop.ticks())
      .s(" (running ")
      .u(b.running_ticks())
      .s("), overruns ")
      .u(loop.overruns())
      .s(" (periods skipped ")
      .u(loop.skipped())
      .s(")")
      .s(", wake-up lateness mean ")
      .f(1e-3 * static_cast<double>(loop.mean_late_ns()), 1)
      .s(" us worst ")
      .f(1e-3 * static_cast<double>(loop.max_late_ns()), 1)
      .s(" us (")
      .u(loop.late_over_1ms())
      .s(" over 1 ms), worst tick ")
      .f(1e-3 * static_cast<double>(loop.max_tick_ns()), 1)
      .s(" us")
      .out();
  Line().s("ntrfc-r5 board: running after ").u(running_at).s(" ticks (bring-up and enable)").out();
  Line()
      .s("ntrfc-r5 board: steady F_M ")
      .f(steady_F, 5)
      .s(" N against xdot_C/K_F ")
      .f(steady_expected, 5)
      .s(" N: error ")
      .f(100.0 * std::fabs(steady_F - steady_expected) / std::fabs(steady_expected), 4)
      .s("%")
      .out();
  Line()
      .s("ntrfc-r5 plant: SYNCs ")
      .u(mb.plant_syncs)
      .s(", commands ")
      .u(mb.plant_commands)
      .s(", reflections ")
      .u(mb.plant_reflections)
      .s(", contact force ")
      .f(1e-6 * static_cast<double>(mb.contact_force_uN), 4)
      .s(" N, capture ")
      .u(mb.capture_frames)
      .s(" frames (lost ")
      .u(mb.capture_lost)
      .s("), longest pause between its polls ")
      .f(1e-3 * static_cast<double>(mb.plant_max_gap_ns), 1)
      .s(" us (")
      .u(mb.plant_gaps_over_1ms)
      .s(" over 1 ms)")
      .out();
  Line().s("ntrfc-r5 CAN0: sent ").u(can0.sent()).s(", received ").u(can0.received()).s(", refused ").u(can0.send_failures())
      .s(", RX overflows ").u(can0.rx_overflows()).s(", client drops ").u(one_bus->dropped()).out();

  check(running_at > 0 && running_at < 200, "bring-up and enable within 200 ms");
#if NTRFC_R5_EXPECT_HEARTBEAT_LOSS
  // The fault variant: the plant core stopped the drive's heartbeats in contact.
  Line().s("ntrfc-r5 board: stopped on \"").s(b.fault_reason_text()).s("\" after ").u(b.running_ticks()).s(" running ticks; the drive took the quick stop ")
      .i(mb.quick_stop_after_expiry_us).s(" us after the heartbeat timeout expired").out();
  check(b.phase() == Phase::kFault, "the board is in fault");
  check(std::strstr(b.fault_reason_text(), "heartbeat") != nullptr, "the reason names the heartbeat");
  // The board's own clock: the last heartbeat it received, the consumer's timeout, the tick the
  // supervisor stopped the arm (and sent the quick stop with that tick's RPDO1).
  const double expiry_ns = 1e3 * static_cast<double>(b.amps().last_heartbeat_us(0)) + 1e6 * cfg.heartbeat_timeout_ms;
  const double periods = (static_cast<double>(stopped_at_ns) - expiry_ns) / (1e9 * cfg.period_s());
  Line().s("ntrfc-r5 board: stopped ").f(periods, 2).s(" periods after the heartbeat timeout expired (board clock)").out();
  check(stopped_at_ns > 0 && periods >= 0 && periods <= 2.0, "the quick stop within two periods of the heartbeat timeout");
  check(mb.heartbeat_lost == 1 && mb.quick_stop_after_expiry_us >= 0, "the drive took the quick stop");
#else
  check(b.phase() == Phase::kStopped, b.phase() == Phase::kFault ? b.fault_reason_text() : "a clean stop after the configured duration");
  check(b.running_ticks() == run_ticks, "every running tick of the configured duration");
  check(std::fabs(steady_F - steady_expected) <= 0.01 * std::fabs(steady_expected), "steady F_M within 1% of xdot_C/K_F");
  check(std::fabs(steady_expected - (0.1 / cfg.k_F[0])) < 1e-3, "xdot_C is the scenario's 0.1 m/s");
  Line().s("ntrfc-r5 board: held steps ").u(b.held_steps()).s(" (a joint or sensor reading not fresh: the emulator's stalls)").out();
  check(b.held_steps() * 5 <= run_ticks, "at most a fifth of the steps held (a broken link holds them all)");
  check(mb.board_stopped == 1, "the drive saw the NMT stop");
#endif
  check(capture == 1 && mb.capture_lost == 0, "the plant core wrote the capture whole");
  check(can0.rx_overflows() == 0 && one_bus->dropped() == 0 && mb.plant_dropped == 0, "no frame lost on either core");
  Line().s("ntrfc-r5 board: ").s(ntrfc::r5::failures() ? "FAILED" : "passed").out();
  return ntrfc::r5::failures();
}
