// A bounded single-producer single-consumer ring: how data leaves the real-time loop (bus log
// frames, telemetry records) for a non-real-time thread. push() never blocks and never
// allocates: when the ring is full the item is dropped and counted. Lock-free on two atomic
// indices (acquire/release), so the loop never waits on the consumer.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace ntrfc::hal {

template <class T, std::size_t kCapacity>
class SpscRing {
  static_assert(kCapacity >= 2 && (kCapacity & (kCapacity - 1)) == 0, "SpscRing: the capacity is a power of two");

 public:
  /// The producer's side: false (and counted) when full.
  bool push(const T& item) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == kCapacity) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    items_[head & (kCapacity - 1)] = item;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  /// The consumer's side: false when empty.
  bool pop(T& item) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    item = items_[tail & (kCapacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  /// Items dropped because the ring was full.
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  static constexpr std::size_t capacity() { return kCapacity; }
  std::size_t size() const { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }

 private:
  std::array<T, kCapacity> items_{};
  std::atomic<std::size_t> head_{0}, tail_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace ntrfc::hal
