// A CanBus decorator that records every frame its device sends or receives into a bounded
// lock-free ring (spsc_ring.hpp), for a non-real-time thread to write as pcap or candump: the
// real-time loop touches no file. Frames the ring has no room for are dropped from the log (not
// from the bus) and counted. A sent frame is stamped with the log clock when it is sent; a
// received one keeps its receive timestamp (the kernel's, on SocketCAN). Each entry says which of
// the board's buses the frame was on.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/clock.hpp"
#include "ntrfc/hal/spsc_ring.hpp"

namespace ntrfc::hal {

/// A frame and the index of the board's bus it was on.
struct LoggedFrame {
  CanFrame frame;
  std::uint8_t bus = 0;
};
using FrameLog = SpscRing<LoggedFrame, 16384>;

class LoggingCanBus final : public CanBus {
 public:
  /// `log_clock`: the clock sent frames are stamped with (wall-clock nanoseconds, as the kernel's
  /// receive stamps); `bus`: the index of the board's bus `inner` is on. Every LoggingCanBus of one
  /// log must be used from one thread.
  LoggingCanBus(CanBus& inner, FrameLog& log, const Clock& log_clock, std::uint8_t bus = 0)
      : inner_(inner), log_(log), clock_(log_clock), bus_(bus) {}
  bool send(const CanFrame& frame) override {
    const bool ok = inner_.send(frame);
    if (ok) {
      LoggedFrame l{frame, bus_};
      l.frame.timestamp_ns = clock_.now_ns();
      log_.push(l);
    }
    return ok;
  }
  bool receive(CanFrame& frame) override {
    if (!inner_.receive(frame)) return false;
    LoggedFrame l{frame, bus_};
    if (l.frame.timestamp_ns == 0) l.frame.timestamp_ns = clock_.now_ns();
    log_.push(l);
    return true;
  }
  bool set_filters(const CanFilter* filters, std::size_t count) override { return inner_.set_filters(filters, count); }
  CanBusState state() const override { return inner_.state(); }

 private:
  CanBus& inner_;
  FrameLog& log_;
  const Clock& clock_;
  std::uint8_t bus_;
};

}  // namespace ntrfc::hal
