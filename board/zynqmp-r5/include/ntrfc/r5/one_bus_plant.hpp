// The plant core's compositions (board/zynqmp-r5), on one CAN controller (the ZCU102's CAN1), each
// emulator a client of one SharedCanBus. Platform-independent, as the board's (one_bus.hpp): the
// host's tests run them on the in-process bus.
//   OneBusStation1P<Config>       host-sim's 1P laboratory: the drive, the sensor and the station's
//                                 emulators in front of the plant (can_station_1p.hpp)
//   OneBusStationArm<Config, N>   the kinematic arm laboratory: N drives that follow their targets,
//                                 the sensor, the station and the corner (can_station_arm.hpp)
#pragma once

#include <array>
#include <cstdint>

#include "ntrfc/hal/can/shared_bus.hpp"
#include "ntrfc/sim/can_station_1p.hpp"
#include "ntrfc/sim/can_station_arm.hpp"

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

template <class Config, int N>
class OneBusStationArm {
 public:
  using Station = sim::KinematicArmStation<Config, N>;
  using Shared = hal::SharedCanBus<N + 2, 64, 1>;

  OneBusStationArm(hal::CanBus& controller, const Config& config, const sim::StationArmPhysics& physics)
      : shared_(controller), attached_(attach()), station_(config, physics, buses()) {}

  Station& station() { return station_; }
  const Station& station() const { return station_; }
  std::uint64_t dropped() const {
    std::uint64_t n = 0;
    for (const auto& c : clients_) n += c.dropped();
    return n;
  }
  bool attached() const { return attached_; }

 private:
  bool attach() {
    bool ok = true;
    for (auto& c : clients_) ok = shared_.attach(c) && ok;
    return ok;
  }
  typename Station::Buses buses() {
    typename Station::Buses b;
    for (int j = 0; j < N; ++j) b.drive[static_cast<std::size_t>(j)] = &clients_[static_cast<std::size_t>(j)];
    b.ft = &clients_[N];
    b.master = &clients_[N + 1];
    return b;
  }

  Shared shared_;
  std::array<typename Shared::Client, N + 2> clients_;  ///< the drives, the sensor, the station
  bool attached_;
  Station station_;
};

}  // namespace ntrfc::r5
