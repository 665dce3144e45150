// ntrfc-r5-board-arm: the Merlin's 6-dof board on the first Cortex-R5F (rpu-cpu[0]) through the
// ZynqMP's CAN0: the Linux board's CanBoard<ControllerArm> (the six amplifiers' CiA 402 master, the
// ATI driver, the master link, the supervisor and the one runtime) on board_arm.toml baked (the
// Merlin on one bus at 333.33 Hz, issue 9's rate for one bus), ticked on absolute TTC deadlines.
// The plant core (plant_arm.cpp, rpu-cpu[1]) answers on CAN1: six drives that follow their
// targets, the arm's kinematics and a corner of springs.
//
// It waits for the plant core, self-tests, runs bring-up, enable and the configured duration, stops,
// and prints the loop's and the plant's figures and the steady forces in the tool frame against
// the operator's v/K_F on each axis. Built with NTRFC_R5_EXPECT_HEARTBEAT_LOSS
// (ntrfc-r5-board-arm-hb-loss) it checks instead that one drive's lost heartbeat stopped the arm in
// time. The exit status is the number of failed checks.
#include <cmath>
#include <cstdint>
#include <new>

#include "board_arm.hpp"
#include "ntrfc/hal/can/zynqmp_can.hpp"
#include "ntrfc/r5/board_run.hpp"
#include "ntrfc/r5/deadline_loop.hpp"
#include "ntrfc/r5/mailbox.hpp"
#include "ntrfc/r5/one_bus.hpp"
#include "ntrfc/r5/runtime.hpp"
#include "ntrfc/r5/self_test.hpp"

#ifndef NTRFC_R5_HEARTBEAT_LOSS_JOINT
#define NTRFC_R5_HEARTBEAT_LOSS_JOINT 0
#endif

namespace {

using ntrfc::r5::check;
using ntrfc::r5::Line;
constexpr int kJoints = 6;
using Config = ntrfc::config::BakedBoard<kJoints>;
using OneBus = ntrfc::r5::OneBusBoard<ntrfc::board::ControllerArm, Config>;
using Phase = ntrfc::board::BoardPhase;

constexpr int kSteadyWindow = 300;  // ticks (0.9 s) of F_M averaged at the end: the steady state
alignas(OneBus) unsigned char board_storage[sizeof(OneBus)];

}  // namespace

int main() {
  Line().s("ntrfc-r5 arm: Cortex-R5F MPIDR ").x(ntrfc::r5::mpidr()).s(", the Merlin's six drives, the F/T sensor and the master link on CAN0 at 333 Hz").out();
  ntrfc::r5::TtcClock clock(0);
  clock.start();
  ntrfc::hal::ZynqMpCan can0(ntrfc::hal::zynqmp_can::kCan0Base, &clock);
  check(can0.start(4, 0x1C), "CAN0 leaves configuration mode (1 Mbit/s timing)");
  volatile ntrfc::r5::Mailbox& mb = ntrfc::r5::mailbox();
  check(ntrfc::r5::wait_for(mb.plant_ready, clock, 5000000000ull) != 0, "the plant core is up on CAN1");

  const Config cfg = ntrfc::baked::board_arm();
  check(ntrfc::r5::controller_self_test<ntrfc::board::ControllerArm>(cfg), "self-test: the arm's controller and supervisor on the baked config");
  OneBus* one_bus = new (board_storage) OneBus(can0, cfg, clock);  // placement: static storage, no heap
  check(one_bus->attached(), "the six amplifiers, the sensor and the master link share CAN0");
  OneBus::Board& b = one_bus->board();

  const std::uint64_t run_ticks = ntrfc::board::runtime_options(cfg).run_ticks;
  OneBus::Board::Cart steady_F = OneBus::Board::Cart::Constant(NAN), xdot_C = OneBus::Board::Cart::Constant(NAN);
  ntrfc::r5::DeadlineLoop loop(clock, static_cast<std::uint64_t>(std::llround(1e9 * cfg.period_s())));
  const ntrfc::r5::BoardRun run = ntrfc::r5::run_board(b, loop, clock, run_ticks, mb, [&](const OneBus::Board& bd) {
    if (bd.running_ticks() + 1 == run_ticks && bd.phase() == Phase::kRunning) {  // the last running tick: the steady state
      steady_F = bd.mean_F_M_all(kSteadyWindow);
      xdot_C = bd.xdot_C_all();
    }
  });
  ntrfc::r5::print_run("ntrfc-r5 arm", loop, b, run, mb, can0, one_bus->dropped());
  check(run.running_at > 0 && run.running_at < 1000, "bring-up and enable of the six drives within 3 s");
#if NTRFC_R5_EXPECT_HEARTBEAT_LOSS
  // The fault variant: the plant core stopped one drive's heartbeats with the tool in the corner.
  ntrfc::r5::check_heartbeat_stop("ntrfc-r5 arm", b, cfg, NTRFC_R5_HEARTBEAT_LOSS_JOINT, run, mb);
#else
  check(b.phase() == Phase::kStopped, b.phase() == Phase::kFault ? b.fault_reason_text() : "a clean stop after the configured duration");
  check(b.running_ticks() == run_ticks, "every running tick of the configured duration");
  // The operator's rates (the plant core's script) against the board's own xdot_C, and the steady
  // force along each wall against v/K_F: the NTRFC's steady contact, whatever the wall's stiffness.
  double wall_norm = 0;
  for (int i = 0; i < 3; ++i) wall_norm += 1e-12 * static_cast<double>(mb.wall_force_uN[i]) * static_cast<double>(mb.wall_force_uN[i]);
  wall_norm = std::sqrt(wall_norm);
  for (int i = 0; i < 3; ++i) {
    const double v = 1e-6 * static_cast<double>(mb.commanded_um_s[i]);
    const double wall = 1e-6 * static_cast<double>(mb.wall_force_uN[i]);
    const double want = v / cfg.k_F[static_cast<std::size_t>(i)];
    const double err = std::fabs(steady_F(i) - want) / std::fabs(want);
    Line().s("ntrfc-r5 arm: axis ").i(i).s(" steady F_M ").f(steady_F(i), 3).s(" N against v/K_F ").f(want, 3).s(" N: error ").f(100.0 * err, 3)
        .s("%; the board's xdot_C ").f(1e3 * xdot_C(i), 4).s(" mm/s; the walls' force in {M} ").f(wall, 3).s(" N").out();
    check(v != 0.0 && std::fabs(xdot_C(i) - v) <= 0.01 * std::fabs(v), "the board's xdot_C is the operator's rate (within the link's 1e-5 m/s count)");
    check(err <= 0.03, "steady F_M within 3% of v/K_F");
    // What the board measured through the sensor is the walls' force (within 1% of its norm: the
    // FMA's 0.5 N deadband in {S} and the 0.9 s mean are the difference).
    check(std::fabs(steady_F(i) - wall) <= 0.01 * wall_norm, "F_M is the walls' force in the tool frame");
  }
  check(b.held_steps() * 5 <= run_ticks, "at most a fifth of the steps held (a broken link holds them all)");
  check(mb.board_stopped == 1, "every drive saw the NMT stop");
#endif
  ntrfc::r5::check_no_loss(run, mb, can0, one_bus->dropped());
  Line().s("ntrfc-r5 arm: ").s(ntrfc::r5::failures() ? "FAILED" : "passed").out();
  return ntrfc::r5::failures();
}
