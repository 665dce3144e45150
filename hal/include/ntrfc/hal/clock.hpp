// The board's clock: monotonic nanoseconds since an arbitrary origin. The Linux board reads
// CLOCK_MONOTONIC (never CLOCK_REALTIME, which jumps when the time is set; CAN frame timestamps
// from the kernel are wall-clock and are for logs only); a Cortex-M board counts SysTick; the
// simulation advances its own.
#pragma once

#include <cstdint>

namespace ntrfc::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::uint64_t now_ns() const = 0;
};

/// A clock that is set: simulations and tests.
class ManualClock final : public Clock {
 public:
  std::uint64_t now_ns() const override { return t_ns_; }
  void set_ns(std::uint64_t t) { t_ns_ = t; }
  void advance_ns(std::uint64_t dt) { t_ns_ += dt; }

 private:
  std::uint64_t t_ns_ = 0;
};

}  // namespace ntrfc::hal
