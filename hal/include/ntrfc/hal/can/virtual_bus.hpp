// An in-process CAN bus: up to kMaxNodes endpoints; a frame sent by one endpoint is delivered to
// every other endpoint whose filters accept it, with the bus time as its timestamp. Each
// endpoint has a fixed receive queue; a full queue drops the frame and counts it (as a socket
// buffer would). Static memory only, so firmware tests and host-sim can share it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/can/rx_queue.hpp"

namespace ntrfc::hal {

template <std::size_t kQueue = 256, std::size_t kMaxNodes = 8, std::size_t kMaxFilters = 8>
class VirtualCanBus {
 public:
  class Endpoint final : public CanBus {
   public:
    bool send(const CanFrame& frame) override { return bus_ && bus_->deliver(*this, frame); }
    bool receive(CanFrame& frame) override { return rx_.pop(frame); }
    bool set_filters(const CanFilter* filters, std::size_t n) override { return rx_.set_filters(filters, n); }
    CanBusState state() const override { return bus_ ? bus_->state_ : CanBusState::kBusOff; }
    std::size_t pending() const { return rx_.pending(); }
    std::uint64_t dropped() const { return rx_.dropped(); }

   private:
    friend class VirtualCanBus;
    VirtualCanBus* bus_ = nullptr;
    CanRxQueue<kQueue, kMaxFilters> rx_;
  };

  /// Attach an endpoint (owned by the caller, must outlive the bus). False if the bus is full.
  bool attach(Endpoint& e) {
    if (n_nodes_ == kMaxNodes) return false;
    nodes_[n_nodes_++] = &e;
    e.bus_ = this;
    return true;
  }

  void set_time_ns(std::uint64_t t) { time_ns_ = t; }
  void set_state(CanBusState s) { state_ = s; }
  /// A cut bus (fault injection): frames are sent but reach nobody; the controllers' state is
  /// unchanged, so only the silence itself (heartbeats, PDOs, replies) tells.
  void set_cut(bool c) { cut_ = c; }
  /// Every frame sent on the bus, in order, is also offered to a tap (e.g. a capture writer).
  void set_tap(void (*tap)(void* ctx, const CanFrame&), void* ctx) {
    tap_ = tap;
    tap_ctx_ = ctx;
  }
  std::uint64_t frames_sent() const { return sent_; }

 private:
  bool deliver(const Endpoint& from, const CanFrame& frame) {
    if (state_ == CanBusState::kBusOff) return false;
    CanFrame f = frame;
    f.timestamp_ns = time_ns_;
    ++sent_;
    if (tap_) tap_(tap_ctx_, f);
    for (std::size_t i = 0; i < n_nodes_ && !cut_; ++i) {
      Endpoint* e = nodes_[i];
      if (e != &from && e->rx_.accepts(f)) e->rx_.push(f);
    }
    return true;
  }

  std::array<Endpoint*, kMaxNodes> nodes_{};
  std::size_t n_nodes_ = 0;
  std::uint64_t time_ns_ = 0;
  std::uint64_t sent_ = 0;
  CanBusState state_ = CanBusState::kErrorActive;
  bool cut_ = false;
  void (*tap_)(void*, const CanFrame&) = nullptr;
  void* tap_ctx_ = nullptr;
};

}  // namespace ntrfc::hal
