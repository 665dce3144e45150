// The plant core's composition (board/zynqmp-r5), on one CAN controller (the ZCU102's CAN1):
// host-sim's 1P laboratory, the drive, the sensor and the station's emulators in front of the
// plant (can_station_1p.hpp), each a client of one SharedCanBus. Platform-independent, as the
// board's (one_bus.hpp): the host's tests run it on the in-process bus.
#pragma once

#include "ntrfc/hal/can/shared_bus.hpp"
#include "ntrfc/sim/can_station_1p.hpp"

namespace ntrfc::r5 {

template <class Config>
class OneBusStation1P {
 public:
  using Station = sim::CanStation1P<Config>;
  using Shared = hal::SharedCanBus<3, 64, 1>;

  OneBusStation1P(hal::CanBus& controller, const Config& config, const sim::Station1PPhysics& physics)
      : shared_(controller), attached_(shared_.attach(drive_) && shared_.attach(ft_) && shared_.attach(master_)),
        station_(config, physics, {drive_, ft_, master_}) {}

  Station& station() { return station_; }
  const Station& station() const { return station_; }
  std::uint64_t dropped() const { return drive_.dropped() + ft_.dropped() + master_.dropped(); }
  bool attached() const { return attached_; }

 private:
  Shared shared_;
  typename Shared::Client drive_, ft_, master_;
  bool attached_;
  Station station_;
};

}  // namespace ntrfc::r5
