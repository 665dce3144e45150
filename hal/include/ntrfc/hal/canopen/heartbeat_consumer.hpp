// CANopen heartbeat consumer (CiA 301 §7.2.8.3.2.3) for up to N nodes (the first `count`): every heartbeat (and the
// boot-up message, a heartbeat with state 0) marks its node alive at the time it was read; a node
// silent for longer than the timeout is lost. Time in microseconds from the board's clock.
#pragma once

#include <array>
#include <cstdint>

#include "ntrfc/hal/canopen/cia301.hpp"

namespace ntrfc::hal::canopen {

template <int N>
class HeartbeatConsumer {
 public:
  explicit HeartbeatConsumer(const std::array<std::uint8_t, N>& nodes, int count = N)
      : nodes_(nodes), count_(count < 0 ? 0 : count > N ? N : count) {}

  /// A heartbeat or boot-up of one of the nodes: recorded, true. Anything else: false.
  bool on_frame(const CanFrame& f, std::uint64_t now_us) {
    std::uint8_t node = 0;
    cia301::NmtState state{};
    if (!cia301::parse_heartbeat(f, node, state)) return false;
    const int i = index_of(node);
    if (i < 0) return false;
    last_us_[static_cast<std::size_t>(i)] = now_us;
    if (state == cia301::NmtState::kBootUp) booted_[static_cast<std::size_t>(i)] = true;
    return true;
  }
  /// Before an NMT reset: no node has booted since.
  void forget_boot_ups() { booted_.fill(false); }
  bool all_booted() const {
    for (int i = 0; i < count_; ++i)
      if (!booted_[static_cast<std::size_t>(i)]) return false;
    return true;
  }
  /// Heartbeats are watched from now on (every node counts as just heard).
  void watch_from(std::uint64_t now_us) { last_us_.fill(now_us); }
  /// The first node silent for more than timeout_us, or -1.
  /// When node `i`'s last heartbeat (or boot-up) arrived, us of the board's clock.
  std::uint64_t last_us(int i) const { return last_us_[static_cast<std::size_t>(i)]; }
  int lost(std::uint64_t now_us, std::uint32_t timeout_us) const {
    for (int i = 0; i < count_; ++i)
      if (now_us - last_us_[static_cast<std::size_t>(i)] > timeout_us) return i;
    return -1;
  }
  int index_of(std::uint8_t node) const {
    for (int i = 0; i < count_; ++i)
      if (nodes_[static_cast<std::size_t>(i)] == node) return i;
    return -1;
  }

 private:
  std::array<std::uint8_t, N> nodes_;
  int count_;
  std::array<std::uint64_t, N> last_us_{};
  std::array<bool, N> booted_{};
};

}  // namespace ntrfc::hal::canopen
