// SocketCanBus on a real kernel CAN stack: vcan0 and vcan1 inside the test VM (tools/vm/run; the
// ctest test socketcan_vm). Needs interfaces vcan0 and vcan1, up, and CAP_NET_ADMIN (the VM runs
// it as root). One PASS/FAIL line per check, then "N passed, M failed"; exit status 1 on any
// failure.
//
//   socketcan_vm_probe [IFACE [IFACE2]]    default vcan0 vcan1
#include "ntrfc/hal/can/socketcan.hpp"

#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace {

using ntrfc::hal::CanBusState;
using ntrfc::hal::CanFilter;
using ntrfc::hal::CanFrame;
using ntrfc::hal::SocketCanBus;

constexpr std::uint32_t kEff = CanFrame::kExtendedFlag;
constexpr std::uint32_t kRtr = CanFrame::kRtrFlag;

int passed = 0, failed = 0;

void check(bool ok, const std::string& name, const std::string& detail = "") {
  if (ok) ++passed; else ++failed;
  std::printf("%s %s%s%s\n", ok ? "PASS" : "FAIL", name.c_str(), detail.empty() ? "" : ": ", detail.c_str());
  std::fflush(stdout);
}

void info(const std::string& text) {
  std::printf("INFO %s\n", text.c_str());
  std::fflush(stdout);
}

std::uint64_t realtime_ns() {  // SO_TIMESTAMPNS stamps with the kernel's CLOCK_REALTIME
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// candump notation: 123#0102, 12345678#, 123#R4.
std::string text(const CanFrame& f) {
  char buf[64];
  int n = std::snprintf(buf, sizeof buf, f.extended() ? "%08X#" : "%03X#", static_cast<unsigned>(f.identifier()));
  if (f.rtr()) {
    std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "R%u", static_cast<unsigned>(f.len));
  } else {
    for (std::uint8_t i = 0; i < f.len && i < 8; ++i)
      n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "%02X", static_cast<unsigned>(f.data[i]));
  }
  return buf;
}

CanFrame frame(std::uint32_t id, std::uint8_t len, std::uint8_t seed) {
  CanFrame f;
  f.id = id;
  f.len = len;
  if (!f.rtr()) {
    for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(seed + 37 * i);
  }
  return f;
}

/// What a receiver must see of a sent frame: identifier, flags, DLC, and the data of a data frame.
bool same(const CanFrame& sent, const CanFrame& got) {
  if (sent.rtr()) return got.id == sent.id && got.len == sent.len;
  return got == sent;
}

bool receive_within(SocketCanBus& bus, CanFrame& f, int timeout_ms) {
  if (bus.receive(f)) return true;
  return bus.wait_readable(timeout_ms) && bus.receive(f);
}

/// Every frame that arrives until the bus has been quiet for quiet_ms.
std::vector<CanFrame> drain(SocketCanBus& bus, int quiet_ms) {
  std::vector<CanFrame> got;
  CanFrame f;
  while (receive_within(bus, f, quiet_ms)) got.push_back(f);
  return got;
}

/// send() with a bounded retry: a full queue (EAGAIN, ENOBUFS) is the caller's to handle.
bool send_retrying(SocketCanBus& bus, const CanFrame& f, std::uint64_t& retries) {
  for (int i = 0; i < 1000; ++i) {
    if (bus.send(f)) return true;
    ++retries;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

bool set_link_up(const std::string& iface, bool up) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, iface.c_str(), IFNAMSIZ - 1);
  bool ok = ::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
  if (ok) {
    ifr.ifr_flags = static_cast<short>(up ? (ifr.ifr_flags | IFF_UP) : (ifr.ifr_flags & ~IFF_UP));
    ok = ::ioctl(fd, SIOCSIFFLAGS, &ifr) == 0;
  }
  ::close(fd);
  return ok;
}

/// The test set: standard and extended identifiers (the edges included), data frames of DLC 0..8,
/// remote frames of DLC 0..8.
std::vector<CanFrame> test_frames() {
  std::vector<CanFrame> v;
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
    v.push_back(frame(0x100u + dlc, dlc, static_cast<std::uint8_t>(0x11 * dlc)));
    v.push_back(frame(kEff | (0x1ABCDE00u + dlc), dlc, static_cast<std::uint8_t>(0x5A + dlc)));
    v.push_back(frame(kRtr | (0x200u + dlc), dlc, 0));
    v.push_back(frame(kEff | kRtr | (0x0ABCDE00u + dlc), dlc, 0));
  }
  v.push_back(frame(0x000, 8, 0xF0));
  v.push_back(frame(0x7FF, 8, 0x0F));
  v.push_back(frame(kEff | 0x00000000u, 1, 0xAA));
  v.push_back(frame(kEff | 0x1FFFFFFFu, 8, 0x55));
  return v;
}

/// Sends `frames` from tx with `filters` set on rx; rx must receive exactly the frames that
/// CanFilter::accepts (the semantics VirtualBus implements), in order.
void check_filters(SocketCanBus& tx, SocketCanBus& rx, const std::string& name, const std::vector<CanFilter>& filters,
                   const std::vector<CanFrame>& frames) {
  drain(rx, 20);
  if (!rx.set_filters(filters.data(), filters.size())) {
    check(false, name, "set_filters returned false");
    return;
  }
  std::vector<CanFrame> want;
  std::uint64_t retries = 0;
  for (const CanFrame& f : frames) {
    bool accept = filters.empty();
    for (const CanFilter& k : filters) accept = accept || k.accepts(f);
    if (accept) want.push_back(f);
    if (!send_retrying(tx, f, retries)) {
      check(false, name, "send failed for " + text(f));
      return;
    }
  }
  const std::vector<CanFrame> got = drain(rx, 200);
  std::string detail = std::to_string(got.size()) + " of " + std::to_string(frames.size()) + " frames passed";
  bool ok = got.size() == want.size();
  for (std::size_t i = 0; ok && i < got.size(); ++i) {
    if (!same(want[i], got[i])) {
      ok = false;
      detail = "frame " + std::to_string(i) + ": want " + text(want[i]) + ", got " + text(got[i]);
    }
  }
  if (!ok && got.size() != want.size()) detail += ", want " + std::to_string(want.size());
  check(ok, name, detail);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string iface = argc > 1 ? argv[1] : "vcan0";
  const std::string iface2 = argc > 2 ? argv[2] : "vcan1";

  // --- open ---
  SocketCanBus a, b;
  {
    const std::string ea = a.open(iface), eb = b.open(iface);
    check(ea.empty() && eb.empty() && a.is_open() && b.is_open() && a.state() == CanBusState::kErrorActive &&
              b.state() == CanBusState::kErrorActive,
          "open: two buses on " + iface + ", error-active", ea.empty() ? eb : ea);
    if (!a.is_open() || !b.is_open()) {
      std::printf("%d passed, %d failed\n", passed, failed);
      return 1;
    }
  }

  // --- frames, both kinds of identifier, data and remote, DLC 0..8 ---
  const std::vector<CanFrame> frames = test_frames();
  {
    std::vector<CanFrame> got;
    std::uint64_t retries = 0;
    bool sent_all = true;
    const std::uint64_t t_before = realtime_ns();
    for (const CanFrame& f : frames) {
      sent_all = send_retrying(a, f, retries) && sent_all;
      CanFrame r;
      if (receive_within(b, r, 1000)) got.push_back(r);
    }
    const std::uint64_t t_after = realtime_ns();
    std::string detail = std::to_string(got.size()) + " of " + std::to_string(frames.size()) + " frames";
    bool ok = sent_all && got.size() == frames.size();
    for (std::size_t i = 0; ok && i < got.size(); ++i) {
      if (!same(frames[i], got[i])) {
        ok = false;
        detail = "frame " + std::to_string(i) + ": sent " + text(frames[i]) + ", got " + text(got[i]);
      }
    }
    check(ok, "frames: standard, extended, remote, DLC 0..8 arrive intact and in order", detail);

    bool present = !got.empty(), ordered = true, bracketed = true;
    std::uint64_t prev = 0;
    for (const CanFrame& r : got) {
      present = present && r.timestamp_ns != 0;
      ordered = ordered && r.timestamp_ns >= prev;
      bracketed = bracketed && r.timestamp_ns >= t_before && r.timestamp_ns <= t_after;
      prev = r.timestamp_ns;
    }
    check(present, "timestamps: every received frame carries a kernel timestamp (SO_TIMESTAMPNS)");
    check(ordered, "timestamps: non-decreasing in receive order");
    check(bracketed, "timestamps: between the first send and the last receive (CLOCK_REALTIME)",
          got.empty() ? "" : "span " + std::to_string((got.back().timestamp_ns - got.front().timestamp_ns) / 1000) + " us");

    CanFrame own;
    check(!a.wait_readable(50) && !a.receive(own), "frames: the sending socket does not receive its own frames");

    const CanFrame back = frame(0x321, 3, 0x42);
    CanFrame r;
    check(b.send(back) && receive_within(a, r, 1000) && same(back, r), "frames: the other direction, " + text(back));
  }

  // --- filters (CAN_RAW_FILTER) against CanFilter::accepts ---
  {
    std::vector<CanFrame> mix = frames;
    for (std::uint32_t id : {0x110u, 0x120u, 0x125u, 0x12Fu, 0x130u, 0x300u}) {
      mix.push_back(frame(id, 2, 1));
      mix.push_back(frame(kRtr | id, 0, 0));
      mix.push_back(frame(kEff | id, 2, 2));
    }
    check_filters(a, b, "filters: one standard range (0x120/0x7F0; flags not in the mask)", {{0x120, 0x7F0}}, mix);
    check_filters(a, b, "filters: two filters, OR (0x120/0x7F0|EFF, 1ABCDE05 exact extended)",
                  {{0x120, 0x7F0 | kEff}, {kEff | 0x1ABCDE05u, kEff | CanFrame::kExtendedMask}}, mix);
    check_filters(a, b, "filters: remote frames only (RTR in the mask)", {{kRtr, kRtr}}, mix);
    check_filters(a, b, "filters: count 0 accepts everything again", {}, mix);
    std::vector<CanFilter> too_many(65, CanFilter{0x100, 0x7FF});
    check(!b.set_filters(too_many.data(), too_many.size()), "filters: more than 64 refused");
  }

  // --- wait_readable ---
  {
    drain(b, 20);
    CanFrame f;
    auto t0 = std::chrono::steady_clock::now();
    const bool r0 = b.wait_readable(0);
    const double ms0 = ms_since(t0);
    check(!r0 && ms0 < 50 && !b.receive(f), "wait_readable(0): false at once on an empty socket",
          std::to_string(ms0) + " ms");
    t0 = std::chrono::steady_clock::now();
    const bool r1 = b.wait_readable(200);
    const double ms1 = ms_since(t0);
    check(!r1 && ms1 >= 195 && ms1 < 2000, "wait_readable(200): false after the timeout", std::to_string(ms1) + " ms");
    std::thread sender([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      a.send(frame(0x0AA, 1, 7));
    });
    t0 = std::chrono::steady_clock::now();
    const bool r2 = b.wait_readable(5000);
    const double ms2 = ms_since(t0);
    sender.join();
    check(r2 && ms2 < 2500 && b.receive(f) && f.id == 0x0AA, "wait_readable(5000): true when a frame arrives",
          std::to_string(ms2) + " ms after the wait began (frame sent at 100 ms)");
  }

  // --- burst ---
  {
    constexpr int kBurst = 2000;
    constexpr int kRcvbuf = 4 << 20;
    SocketCanBus big, small;
    const std::string e1 = big.open(iface, kRcvbuf), e2 = small.open(iface);
    check(e1.empty() && e2.empty(), "burst: open with rcvbuf_bytes " + std::to_string(kRcvbuf), e1.empty() ? e2 : e1);
    std::uint64_t retries = 0;
    int sent = 0;
    for (int i = 0; i < kBurst; ++i) {
      CanFrame f = frame(0x400u + static_cast<std::uint32_t>(i % 64), 8, 0);
      const std::uint32_t seq = static_cast<std::uint32_t>(i);
      std::memcpy(f.data.data(), &seq, sizeof seq);
      if (send_retrying(a, f, retries)) ++sent;
    }
    const std::vector<CanFrame> got = drain(big, 300), got_small = drain(small, 300);
    int in_order = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
      std::uint32_t seq;
      std::memcpy(&seq, got[i].data.data(), sizeof seq);
      if (seq == i && got[i].id == 0x400u + (i % 64)) ++in_order;
    }
    check(sent == kBurst && static_cast<int>(got.size()) == kBurst && in_order == kBurst,
          "burst: " + std::to_string(kBurst) + " frames back to back, none lost, in order",
          "sent " + std::to_string(sent) + " (" + std::to_string(retries) + " retries), received " +
              std::to_string(got.size()) + ", in order " + std::to_string(in_order));
    info("the same burst on a socket with the default receive buffer: " + std::to_string(got_small.size()) + " of " +
         std::to_string(kBurst) + " received");
  }

  // --- a second interface, a downed interface ---
  {
    SocketCanBus c;
    const std::string e = c.open(iface2);
    check(e.empty(), "open: " + iface2, e);
    a.send(frame(0x555, 1, 1));
    CanFrame f;
    check(!c.wait_readable(100) && !c.receive(f), "isolation: a frame on " + iface + " is not seen on " + iface2);

    const std::uint64_t failures = c.send_failures();
    const bool down = set_link_up(iface2, false);
    const bool refused = !c.send(frame(0x556, 1, 1));
    const bool up = set_link_up(iface2, true);
    const bool counted = c.send_failures() == failures + 1;
    bool works_again = false;
    for (int i = 0; i < 3 && !works_again; ++i) works_again = c.send(frame(0x557, 1, 1));  // first may report the ENETDOWN
    check(down && refused && counted && up && works_again,
          "send: refused and counted while " + iface2 + " is down, works after it is up again",
          std::string(down ? "" : "could not set link down; ") + (up ? "" : "could not set link up; ") +
              (refused ? "" : "send succeeded while down; ") + (works_again ? "" : "send still fails after up"));
  }

  // --- failed opens ---
  {
    SocketCanBus n;
    const std::string e = n.open("vcan9");
    check(!e.empty() && e.rfind("vcan9: ", 0) == 0 && e.find('\n') == std::string::npos && !n.is_open() &&
              n.state() == CanBusState::kBusOff,
          "open: a nonexistent interface gives one line", e);
    const std::string l = n.open("lo");
    check(!l.empty() && l.rfind("lo: ", 0) == 0 && l.find('\n') == std::string::npos && !n.is_open(),
          "open: a non-CAN interface gives one line", l);
  }

  check(a.error_frames() == 0 && b.error_frames() == 0 && a.state() == CanBusState::kErrorActive &&
            b.state() == CanBusState::kErrorActive && a.send_failures() == 0 && b.send_failures() == 0,
        "counters: no error frames and no send failures on the healthy bus, still error-active",
        "a: " + std::to_string(a.send_failures()) + " send failures, " + std::to_string(a.error_frames()) +
            " error frames");

  std::printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
