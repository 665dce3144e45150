// A CAN endpoint's receive side: its filters and a fixed queue of the frames they took. A full
// queue drops the frame and counts it, as a socket buffer would. Shared by the in-process bus's
// endpoints (virtual_bus.hpp) and the clients of one shared controller (shared_bus.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "ntrfc/hal/can/frame.hpp"

namespace ntrfc::hal {

template <std::size_t kQueue, std::size_t kFilters>
class CanRxQueue {
 public:
  bool pop(CanFrame& frame) {
    if (count_ == 0) return false;
    frame = queue_[head_];
    head_ = (head_ + 1) % kQueue;
    --count_;
    return true;
  }
  /// Count 0: accept everything. False (filters unchanged) if too many.
  bool set_filters(const CanFilter* filters, std::size_t n) {
    if (n > kFilters) return false;
    for (std::size_t i = 0; i < n; ++i) filters_[i] = filters[i];
    n_filters_ = n;
    return true;
  }
  bool accepts(const CanFrame& f) const {
    if (n_filters_ == 0) return true;
    for (std::size_t i = 0; i < n_filters_; ++i)
      if (filters_[i].accepts(f)) return true;
    return false;
  }
  void push(const CanFrame& f) {
    if (count_ == kQueue) {
      ++dropped_;
      return;
    }
    queue_[(head_ + count_) % kQueue] = f;
    ++count_;
  }
  std::size_t pending() const { return count_; }
  std::uint64_t dropped() const { return dropped_; }
  std::size_t filter_count() const { return n_filters_; }
  const CanFilter& filter(std::size_t i) const { return filters_[i]; }

 private:
  std::array<CanFrame, kQueue> queue_{};
  std::size_t head_ = 0, count_ = 0;
  std::array<CanFilter, kFilters> filters_{};
  std::size_t n_filters_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace ntrfc::hal
