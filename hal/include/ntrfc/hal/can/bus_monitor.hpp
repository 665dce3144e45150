// The supervisor's view of a board's CAN buses: the worst state of any of them.
#pragma once

#include <array>
#include <cstddef>

#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/devices.hpp"

namespace ntrfc::hal {

constexpr BusCondition bus_condition(CanBusState s) {
  return s == CanBusState::kBusOff ? BusCondition::kBusOff
         : s == CanBusState::kErrorPassive ? BusCondition::kErrorPassive
                                           : BusCondition::kErrorActive;
}

template <std::size_t kMaxBuses = 4>
class CanBusMonitor final : public BusMonitor {
 public:
  /// Watches `bus` too; false when kMaxBuses are watched already.
  bool watch(const CanBus& bus) {
    if (n_ == kMaxBuses) return false;
    buses_[n_++] = &bus;
    return true;
  }
  BusCondition condition() const override {
    BusCondition worst = BusCondition::kErrorActive;
    for (std::size_t i = 0; i < n_; ++i) {
      const BusCondition c = bus_condition(buses_[i]->state());
      if (static_cast<int>(c) > static_cast<int>(worst)) worst = c;
    }
    return worst;
  }

 private:
  std::array<const CanBus*, kMaxBuses> buses_{};
  std::size_t n_ = 0;
};

}  // namespace ntrfc::hal
