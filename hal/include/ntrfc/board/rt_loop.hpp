// The board's real-time loop: ticks on absolute deadlines of CLOCK_MONOTONIC
// (clock_nanosleep(TIMER_ABSTIME)), each tick's wake-up latency (deadline -> tick start) and its
// duration logged into buffers sized before the loop, deadline overruns counted, and a resync to
// now when far behind (a debugger, a long preemption) rather than a burst of late ticks.
// ntrfc-board runs it; tools/bench/rt-latency runs it beside cyclictest.
#pragma once

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ntrfc::board {

inline std::int64_t monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

/// Min, percentiles and max of logged durations, in microseconds.
struct LatencySummary {
  std::size_t samples = 0;
  double min_us = 0, p50_us = 0, p99_us = 0, p99_9_us = 0, max_us = 0;
};

/// Durations (ns) kept in a fixed buffer sized before the loop; percentiles at the end.
class LatencyLog {
 public:
  explicit LatencyLog(std::size_t capacity) : v_(capacity) {}
  void add(std::int64_t ns) {
    if (n_ < v_.size()) v_[n_++] = ns;  // the first `capacity` ticks: the buffer is not grown in the loop
  }
  std::size_t size() const { return n_; }
  LatencySummary summary() {
    LatencySummary s;
    if (n_ == 0) return s;
    std::sort(v_.begin(), v_.begin() + static_cast<std::ptrdiff_t>(n_));
    auto at = [&](double q) { return static_cast<double>(v_[std::min(n_ - 1, static_cast<std::size_t>(q * static_cast<double>(n_ - 1) + 0.5))]) * 1e-3; };
    s.samples = n_;
    s.min_us = at(0);
    s.p50_us = at(0.5);
    s.p99_us = at(0.99);
    s.p99_9_us = at(0.999);
    s.max_us = at(1);
    return s;
  }

 private:
  std::vector<std::int64_t> v_;
  std::size_t n_ = 0;
};

class RtLoop {
 public:
  /// `samples`: ticks whose latency and duration are kept (the first ones).
  RtLoop(std::int64_t period_ns, std::size_t samples) : period_ns_(period_ns), wake_(samples), tick_(samples) {}

  /// Runs until done(): each period, `tick(overran)` (timed; `overran`: the last tick missed its
  /// deadline) then `after()` (not timed: work that shares the period but is not the board's, e.g.
  /// a simulator in a benchmark).
  template <class Tick, class After, class Done>
  void run(Tick tick, After after, Done done) {
    std::int64_t deadline = monotonic_ns();
    bool last_overran = false;
    const std::uint64_t max_ticks = 1ULL << 40;  // bounded loop: about 35 years at 1 kHz
    for (std::uint64_t k = 0; k < max_ticks && !done(); ++k) {
      deadline += period_ns_;
      timespec ts{};
      ts.tv_sec = static_cast<time_t>(deadline / 1000000000LL);
      ts.tv_nsec = static_cast<long>(deadline % 1000000000LL);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
      const std::int64_t woke = monotonic_ns();
      max_wake_ns_ = std::max(max_wake_ns_, woke - deadline);
      wake_.add(woke - deadline);
      tick(last_overran);
      const std::int64_t end = monotonic_ns();
      max_tick_ns_ = std::max(max_tick_ns_, end - woke);
      tick_.add(end - woke);
      after();
      const std::int64_t finished = monotonic_ns();
      last_overran = finished > deadline + period_ns_;
      if (last_overran) {
        ++overruns_;
        if (finished > deadline + 10 * period_ns_) {
          deadline = finished;
          ++resyncs_;
        }
      }
    }
  }

  std::uint64_t overruns() const { return overruns_; }
  std::uint64_t resyncs() const { return resyncs_; }
  std::int64_t max_wake_late_ns() const { return max_wake_ns_; }
  std::int64_t max_tick_ns() const { return max_tick_ns_; }
  LatencyLog& wake_log() { return wake_; }
  LatencyLog& tick_log() { return tick_; }

 private:
  std::int64_t period_ns_;
  LatencyLog wake_, tick_;
  std::uint64_t overruns_ = 0, resyncs_ = 0;
  std::int64_t max_wake_ns_ = 0, max_tick_ns_ = 0;
};

}  // namespace ntrfc::board
