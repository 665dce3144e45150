// One CAN controller shared by several devices, as a Linux board gives each device a socket of its
// own: each client is a CanBus with its own filters and receive queue. A client's receive() first
// drains the controller (a bounded number of frames) into every client whose filters take the
// frame; send() goes straight to the controller. The controller's own filters are set to the
// union of the clients' (a ZynqMP controller keeps four in hardware, more in software).
//
// Bare metal has one receive FIFO per controller, where a Linux board has a socket per device:
// without this, the CANopen master would take the F/T sensor's replies off the FIFO. Static
// memory; a full client queue drops the frame and counts it, as a socket buffer would.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/can/rx_queue.hpp"

namespace ntrfc::hal {

template <std::size_t kClients = 4, std::size_t kQueue = 64, std::size_t kFilters = 32>
class SharedCanBus {
 public:
  /// The most frames one receive() takes off the controller (the ZynqMP RX FIFO holds 64).
  static constexpr int kDrainMax = 64;

  class Client final : public CanBus {
   public:
    bool send(const CanFrame& frame) override { return shared_ && shared_->controller_.send(frame); }
    bool receive(CanFrame& frame) override {
      if (shared_) shared_->drain();
      return rx_.pop(frame);
    }
    bool set_filters(const CanFilter* filters, std::size_t n) override {
      return shared_ && rx_.set_filters(filters, n) && shared_->update_filters();
    }
    CanBusState state() const override { return shared_ ? shared_->controller_.state() : CanBusState::kBusOff; }
    std::uint64_t dropped() const { return rx_.dropped(); }

   private:
    friend class SharedCanBus;
    SharedCanBus* shared_ = nullptr;
    CanRxQueue<kQueue, kFilters> rx_;
  };

  explicit SharedCanBus(CanBus& controller) : controller_(controller) {}

  /// Attach a client (owned by the caller, must outlive this). False if there are kClients.
  bool attach(Client& c) {
    if (n_ == kClients) return false;
    clients_[n_++] = &c;
    c.shared_ = this;
    return update_filters();
  }

  /// Frames taken off the controller that no client wanted (the controller's filters are the
  /// union, so only a software filter's misses).
  std::uint64_t unclaimed() const { return unclaimed_; }

 private:
  void drain() {
    CanFrame f;
    for (int k = 0; k < kDrainMax && controller_.receive(f); ++k) {
      bool taken = false;
      for (std::size_t i = 0; i < n_; ++i)
        if (clients_[i]->rx_.accepts(f)) {
          clients_[i]->rx_.push(f);
          taken = true;
        }
      if (!taken) ++unclaimed_;
    }
  }

  /// The controller's filters: the union of the clients', or none (everything) when a client has
  /// none or the union does not fit.
  bool update_filters() {
    std::array<CanFilter, kClients * kFilters> all{};
    std::size_t n = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      const auto& rx = clients_[i]->rx_;
      if (rx.filter_count() == 0) return controller_.set_filters(nullptr, 0);
      for (std::size_t k = 0; k < rx.filter_count(); ++k) all[n++] = rx.filter(k);
    }
    return controller_.set_filters(all.data(), n) || controller_.set_filters(nullptr, 0);
  }

  CanBus& controller_;
  std::array<Client*, kClients> clients_{};
  std::size_t n_ = 0;
  std::uint64_t unclaimed_ = 0;
};

}  // namespace ntrfc::hal
