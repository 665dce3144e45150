// A latency summary (rt_loop.hpp) as JSON, for ntrfc-board's --json and tools/bench/rt-latency:
// {"samples", "min", "p50", "p99", "p99_9", "max"} in microseconds; {} when nothing was logged.
#pragma once

#include <nlohmann/json.hpp>

#include "ntrfc/board/rt_loop.hpp"

namespace ntrfc::board {

inline nlohmann::ordered_json latency_json(const LatencySummary& s) {
  if (s.samples == 0) return nlohmann::ordered_json::object();
  return {{"samples", s.samples}, {"min", s.min_us}, {"p50", s.p50_us}, {"p99", s.p99_us}, {"p99_9", s.p99_9_us}, {"max", s.max_us}};
}

}  // namespace ntrfc::board
