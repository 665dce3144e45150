// ntrfc-r5-arm-bringup: the 6-dof board's composition on the R5 (board_arm.toml, baked: six drives,
// the F/T sensor and the master link on CAN0 at 333 Hz) with nobody on the bus: the self-test of
// the arm's controller and supervisor on the baked config, then the board's bring-up, which must
// stop on the missing boot-ups within the response timeout. The corner run is board_arm.cpp's.
#include <cstdint>
#include <new>

#include "board_arm.hpp"
#include "ntrfc/hal/can/zynqmp_can.hpp"
#include "ntrfc/r5/deadline_loop.hpp"
#include "ntrfc/r5/one_bus.hpp"
#include "ntrfc/r5/runtime.hpp"
#include "ntrfc/r5/self_test.hpp"

namespace {

using ntrfc::r5::check;
using ntrfc::r5::Line;
using Config = ntrfc::config::BakedBoard<6>;
using OneBus = ntrfc::r5::OneBusBoard<ntrfc::board::ControllerArm, Config>;
using Phase = ntrfc::board::BoardPhase;

alignas(OneBus) unsigned char board_storage[sizeof(OneBus)];

}  // namespace

int main() {
  Line().s("ntrfc-r5 arm: Cortex-R5F MPIDR ").x(ntrfc::r5::mpidr()).s(", the Merlin's six drives on CAN0").out();
  ntrfc::r5::TtcClock clock(0);
  clock.start();
  ntrfc::hal::ZynqMpCan can0(ntrfc::hal::zynqmp_can::kCan0Base, &clock);
  check(can0.start(4, 0x1C), "CAN0 leaves configuration mode (1 Mbit/s timing)");
  const Config cfg = ntrfc::baked::board_arm();
  check(ntrfc::r5::controller_self_test<ntrfc::board::ControllerArm>(cfg), "self-test: the arm's controller and supervisor on the baked config");
  OneBus* one_bus = new (board_storage) OneBus(can0, cfg, clock);  // placement: static storage, no heap
  check(one_bus->attached(), "the six amplifiers, the sensor and the master link share CAN0");
  OneBus::Board& b = one_bus->board();
  // Nobody answers: the NMT reset goes out, no boot-up comes back.
  const std::uint64_t allowed = static_cast<std::uint64_t>(cfg.ticks(cfg.response_timeout_ms) + 3);
  ntrfc::r5::DeadlineLoop loop(clock, static_cast<std::uint64_t>(1e9 * cfg.period_s()));
  loop.run([&](bool overran) { b.tick(overran); }, [&] { return b.phase() == Phase::kFault; }, 10 * allowed);
  Line().s("ntrfc-r5 arm: ").s(b.phase() == Phase::kFault ? b.fault_reason_text() : "no fault").s(" after ").u(loop.ticks()).s(" ticks").out();
  check(b.phase() == Phase::kFault && loop.ticks() <= allowed, "no drive on the bus: a fault within the response timeout");
  check(can0.sent() > 0 && can0.send_failures() == 0, "the board's frames went out");
  Line().s("ntrfc-r5 arm: ").s(ntrfc::r5::failures() ? "FAILED" : "passed").out();
  return ntrfc::r5::failures();
}
