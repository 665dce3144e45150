// The R5's control loop: ticks on absolute deadlines of the TTC clock (no interrupts reach the R5
// in QEMU's model, so it spins until each deadline), with each tick's wake-up lateness
// (deadline -> tick start) and duration, the worst of each, and deadline overruns counted. A tick
// that ends after its period is an overrun, and the next deadline is a period from its end: the
// periods it covered are skipped and counted, not caught up in a burst of late ticks (SYNC keeps
// its period for the drives). The Linux board's RtLoop (board/rt_loop.hpp) sleeps on
// CLOCK_MONOTONIC instead, and resyncs only when ten periods behind.
#pragma once

#include <cstdint>

#include "ntrfc/hal/clock.hpp"

namespace ntrfc::r5 {

class DeadlineLoop {
 public:
  DeadlineLoop(const hal::Clock& clock, std::uint64_t period_ns) : clock_(clock), period_ns_(period_ns) {}

  /// Runs until done() or max_ticks: each period `tick(overran)`; `overran`: the last tick
  /// finished after its period.
  template <class Tick, class Done>
  void run(Tick tick, Done done, std::uint64_t max_ticks) {
    std::uint64_t deadline = clock_.now_ns();
    bool overran = false;
    for (std::uint64_t k = 0; k < max_ticks && !done(); ++k) {
      deadline += period_ns_;
      std::uint64_t now = clock_.now_ns();
      for (std::uint64_t spin = 0; now < deadline && spin < kMaxSpin; ++spin) {
        pause(deadline - now > 100000 ? kPauseLoops * 16 : kPauseLoops);  // far from it: look less often
        now = clock_.now_ns();
      }
      const std::uint64_t late = now - deadline;
      if (late > max_late_ns_) max_late_ns_ = late;
      if (late > 1000000) ++late_over_1ms_;
      sum_late_ns_ += late;
      tick(overran);
      ++ticks_;
      const std::uint64_t end = clock_.now_ns();
      if (end - now > max_tick_ns_) max_tick_ns_ = end - now;
      overran = end > deadline + period_ns_;
      if (overran) {
        ++overruns_;
        skipped_ += (end - deadline) / period_ns_ - 1;
        deadline = end - period_ns_;  // the next tick starts at once
      }
    }
  }

  /// A few microseconds without touching a peripheral: under QEMU every register read takes the
  /// emulator's global lock, which the other core's polling needs too.
  static void pause(int loops = kPauseLoops) {
    for (int i = 0; i < loops; ++i) __asm volatile("nop");
  }

  std::uint64_t period_ns() const { return period_ns_; }
  std::uint64_t ticks() const { return ticks_; }
  std::uint64_t overruns() const { return overruns_; }
  /// Periods no tick started in (covered by overrunning ticks).
  std::uint64_t skipped() const { return skipped_; }
  std::uint64_t max_late_ns() const { return max_late_ns_; }
  std::uint64_t late_over_1ms() const { return late_over_1ms_; }
  std::uint64_t mean_late_ns() const { return ticks_ ? sum_late_ns_ / ticks_ : 0; }
  std::uint64_t max_tick_ns() const { return max_tick_ns_; }

 private:
  static constexpr int kPauseLoops = 2000;
  static constexpr std::uint64_t kMaxSpin = 100000000;  ///< a stopped clock must not hang the loop
  const hal::Clock& clock_;
  std::uint64_t period_ns_;
  std::uint64_t ticks_ = 0, overruns_ = 0, skipped_ = 0, late_over_1ms_ = 0;
  std::uint64_t max_late_ns_ = 0, sum_late_ns_ = 0, max_tick_ns_ = 0;
};

}  // namespace ntrfc::r5
