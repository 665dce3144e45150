// ntrfc-r5-can-selftest: the ZynqMP CAN driver (hal/can/zynqmp_can.hpp) on both controllers of
// the SoC, joined on one QEMU CAN bus (board/zynqmp-r5/qemu-run): frames each way (standard,
// extended, remote, every length), receive timestamps from the TTC clock, hardware acceptance
// filters and software ones, a burst, the error counters and the bus state; a line each on
// UART0; the exit status is the number of failed checks (semihosting).
#include <cstdint>

#include "ntrfc/hal/can/zynqmp_can.hpp"
#include "ntrfc/r5/runtime.hpp"

namespace {

using ntrfc::hal::CanBusState;
using ntrfc::hal::CanFilter;
using ntrfc::hal::CanFrame;
using ntrfc::hal::ZynqMpCan;
using ntrfc::r5::check;
using ntrfc::r5::Line;
namespace z = ntrfc::hal::zynqmp_can;

CanFrame frame(std::uint32_t id, std::uint8_t len, std::uint8_t seed) {
  CanFrame f;
  f.id = id;
  f.len = len;
  for (int k = 0; k < 8; ++k) f.data[static_cast<unsigned>(k)] = k < len ? static_cast<std::uint8_t>(seed + 17 * k) : 0;
  return f;
}

/// The next frame on `rx` within a bounded number of polls.
bool next(ZynqMpCan& rx, CanFrame& f) {
  for (int i = 0; i < 10000; ++i)
    if (rx.receive(f)) return true;
  return false;
}

}  // namespace

int main() {
  Line().s("ntrfc-r5: Cortex-R5F MIDR ").x(ntrfc::r5::midr()).s(" MPIDR ").x(ntrfc::r5::mpidr()).s(": the ZynqMP CAN driver").out();
  ntrfc::r5::TtcClock clock;
  clock.start();
  ZynqMpCan can0(z::kCan0Base, &clock), can1(z::kCan1Base, &clock);
  check(can0.start(4, 0x1C) && can1.start(4, 0x1C), "both controllers leave configuration mode (1 Mbit/s timing)");
  check(can0.state() == CanBusState::kErrorActive && can1.state() == CanBusState::kErrorActive && can0.tx_errors() == 0 &&
            can1.rx_errors() == 0,
        "both error active, error counters 0");

  // Every kind of frame, each way.
  const CanFrame kinds[] = {frame(0x123, 8, 1), frame(0x7FF, 1, 2), frame(0x000, 0, 3), frame(0x080 | CanFrame::kRtrFlag, 0, 4),
                            frame(CanFrame::kExtendedFlag | 0x1ABCDEF0, 3, 5),
                            frame(CanFrame::kExtendedFlag | CanFrame::kRtrFlag | 0x00000001, 0, 6),
                            frame(CanFrame::kExtendedFlag | 0x1FFFFFFF, 8, 7), frame(0x581, 5, 8)};
  bool each_way = true, stamped = true;
  std::uint64_t last_ns = 0;
  for (int dir = 0; dir < 2; ++dir) {
    ZynqMpCan& tx = dir ? can1 : can0;
    ZynqMpCan& rx = dir ? can0 : can1;
    for (const CanFrame& k : kinds) {
      CanFrame got;
      const bool ok = tx.send(k) && next(rx, got) && got == k && got.rtr() == k.rtr() && got.extended() == k.extended();
      if (!ok) Line().s("  frame id ").x(k.id).s(" len ").u(k.len).s(dir ? " can1->can0" : " can0->can1").s(" did not arrive intact").out();
      each_way = each_way && ok;
      stamped = stamped && got.timestamp_ns >= last_ns;
      last_ns = got.timestamp_ns;
    }
  }
  check(each_way, "standard, extended and remote frames of every length arrive intact, both ways");
  check(stamped && last_ns > 0, "receive timestamps from the TTC clock, non-decreasing");

  // Hardware acceptance filters: the SDO replies of node 1 and the extended id 0x1ABCDEF0.
  const CanFilter hw[] = {{0x581, 0x7FF | CanFrame::kExtendedFlag | CanFrame::kRtrFlag},
                          {CanFrame::kExtendedFlag | 0x1ABCDEF0, CanFrame::kExtendedMask | CanFrame::kExtendedFlag}};
  check(can1.set_filters(hw, 2) && can1.hardware_filters(), "two filters go to the acceptance filters");
  const std::uint64_t filtered0 = can1.filtered();
  can0.send(frame(0x582, 8, 9));
  can0.send(frame(0x581 | CanFrame::kRtrFlag, 0, 10));
  can0.send(frame(CanFrame::kExtendedFlag | 0x581, 8, 11));  // extended 0x581: not the standard filter
  can0.send(frame(0x581, 8, 12));
  can0.send(frame(CanFrame::kExtendedFlag | 0x1ABCDEF0, 2, 13));
  CanFrame a, b, c;
  const bool got2 = next(can1, a) && next(can1, b) && !next(can1, c);
  check(got2 && a == frame(0x581, 8, 12) && b == frame(CanFrame::kExtendedFlag | 0x1ABCDEF0, 2, 13) && can1.filtered() == filtered0,
        "the controller keeps only the two filtered frames (none reach the software filter)");
  // Six filters: software.
  CanFilter six[6];
  for (int k = 0; k < 6; ++k) six[k] = {static_cast<std::uint32_t>(0x180 + k), 0x7FF | CanFrame::kExtendedFlag};
  check(can1.set_filters(six, 6) && !can1.hardware_filters(), "six filters are software filters");
  can0.send(frame(0x183, 1, 14));
  can0.send(frame(0x190, 1, 15));
  can0.send(frame(0x185, 1, 16));
  const bool soft = next(can1, a) && next(can1, b) && !next(can1, c) && a.identifier() == 0x183 && b.identifier() == 0x185;
  check(soft && can1.filtered() == filtered0 + 1, "the software filters keep 0x183 and 0x185 and count 0x190");
  can1.set_filters(nullptr, 0);

  // A burst of 40 frames before the receiver polls: all of them, in order.
  for (int k = 0; k < 40; ++k) can0.send(frame(static_cast<std::uint32_t>(0x200 + k), 8, static_cast<std::uint8_t>(k)));
  int in_order = 0;
  for (int k = 0; k < 40; ++k)
    if (next(can1, a) && a == frame(static_cast<std::uint32_t>(0x200 + k), 8, static_cast<std::uint8_t>(k))) ++in_order;
  check(in_order == 40 && can1.rx_overflows() == 0, "a burst of 40 frames arrives whole and in order");

  // The cost of a frame: 2000 sent and received, timed on the TTC.
  const std::uint64_t t0 = clock.now_ns();
  int round = 0;
  for (int k = 0; k < 2000; ++k)
    if (can0.send(frame(0x300, 8, static_cast<std::uint8_t>(k))) && next(can1, a)) ++round;
  const std::uint64_t t1 = clock.now_ns();
  check(round == 2000, "2000 frames can0 -> can1, each received before the next is sent");
  Line().s("ntrfc-r5: one frame sent and received in ").f(static_cast<double>(t1 - t0) / 2000.0 * 1e-3, 2).s(" us (wall clock under QEMU)").out();
  check(can0.state() == CanBusState::kErrorActive && can0.send_failures() == 0 && can1.rx_overflows() == 0,
        "still error active; no send refused, no receive overflow");
  Line().s("ntrfc-r5: ").u(can0.sent() + can1.sent()).s(" frames sent, ").u(can0.received() + can1.received()).s(" received; ")
      .i(ntrfc::r5::failures()).s(" failed").out();
  return ntrfc::r5::failures();
}
