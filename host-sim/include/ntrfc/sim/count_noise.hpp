// A sensor emulator's count noise: an independent integer in [-counts, counts] each call, from a
// seeded xorshift32 (a real sensor's counts always move; the frozen-sensor watchdog relies on
// it). Deterministic for a seed; 0 counts: none.
#pragma once

#include <cstdint>

namespace ntrfc::sim {

class CountNoise {
 public:
  void set(int counts, std::uint32_t seed) {
    counts_ = counts;
    rng_ = seed ? seed : 1u;
  }
  int next() {
    if (counts_ <= 0) return 0;
    rng_ ^= rng_ << 13;
    rng_ ^= rng_ >> 17;
    rng_ ^= rng_ << 5;
    return static_cast<int>(rng_ % static_cast<std::uint32_t>(2 * counts_ + 1)) - counts_;
  }

 private:
  int counts_ = 0;
  std::uint32_t rng_ = 1;
};

}  // namespace ntrfc::sim
