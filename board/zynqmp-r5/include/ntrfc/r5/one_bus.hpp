// The compositions of the R5 images, on one CAN controller each (the ZCU102's CAN0 for the
// board, CAN1 for the plant core, both on the one QEMU bus). Platform-independent, so the host's
// tests run the very same objects on the in-process bus before the images run them under QEMU.
//
//   OneBusBoard<Controller, Config>   the board: CanBoard (the amplifiers' CANopen master, the
//                                     ATI sensor, the master link, the controller and the one
//                                     runtime) with each device a client of one SharedCanBus,
//                                     filtered as the Linux board filters its sockets
// The plant core's is in one_bus_plant.hpp.
#pragma once

#include "ntrfc/board/can_board.hpp"
#include "ntrfc/hal/can/shared_bus.hpp"

namespace ntrfc::r5 {

template <class Controller, class Config>
class OneBusBoard {
 public:
  using Board = board::CanBoard<Controller, Config>;
  using Shared = hal::SharedCanBus<3, 64, 32>;

  /// `config`: every device on bus 0.
  OneBusBoard(hal::CanBus& controller, const Config& config, const hal::Clock& clock, const hal::FaultSwitches* faults = nullptr)
      : shared_(controller), attached_(attach(config)), board_(config, typename Board::Buses(amps_, ft_, master_), clock, faults) {}

  Board& board() { return board_; }
  const Board& board() const { return board_; }
  /// Frames a client's full queue dropped (amplifiers, sensor, master link).
  std::uint64_t dropped() const { return amps_.dropped() + ft_.dropped() + master_.dropped(); }
  bool attached() const { return attached_; }

 private:
  bool attach(const Config& c) {
    bool ok = shared_.attach(amps_) && shared_.attach(ft_) && shared_.attach(master_);
    const board::DeviceFilters a = board::amp_filters(c, 0), f = board::ft_filters(c), m = board::master_filters(c);
    ok = amps_.set_filters(a.f.data(), a.n) && ok;
    ok = ft_.set_filters(f.f.data(), f.n) && ok;
    return master_.set_filters(m.f.data(), m.n) && ok;
  }

  Shared shared_;
  typename Shared::Client amps_, ft_, master_;
  bool attached_;
  Board board_;
};

}  // namespace ntrfc::r5
