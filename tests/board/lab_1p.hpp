// The 1P laboratory the board tests share: ntrfc-board's runtime (Board1P) against host-sim's
// Station1P on in-process buses (one per [[bus]] of the board config), each device on its own
// filtered endpoint of its bus, as on vcan0 and vcan1, in lock-step.
#pragma once

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ntrfc/board/can_board.hpp"
#include "ntrfc/hal/can/virtual_bus.hpp"
#include "ntrfc/hal/net/udp.hpp"
#if NTRFC_HAVE_MASTER_UDP
#include "ntrfc/hal/master_link_udp.hpp"
#endif
#include <optional>
#include "ntrfc/sim/station_1p.hpp"

namespace ntrfc::test {

using Bus = hal::VirtualCanBus<1024, 8, 8>;

inline const std::string kBoardConfig1P = std::string(NTRFC_SOURCE_DIR) + "/board/merlin-linux/config/1p_vcan.toml";
inline const std::string kScenario1P = std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/1p_paper.toml";

struct Lab1P {
  config::BoardConfig cfg;
  sim::Scenario1P scenario;
  std::array<Bus, 4> buses;  ///< [i]: the config's bus i
  Bus::Endpoint b_amps, b_ft, b_master, s_drive, s_ft, s_master;
  hal::UdpLink b_net, s_net;  ///< ft.kind = "netft": the board's and the sensor's sockets on loopback
  hal::UdpLink b_master_net, s_master_net;  ///< master.transport = "udp": the board's and the station's
#if NTRFC_HAVE_MASTER_UDP
  std::optional<hal::master_udp::MasterLinkUdpDevice<double>> master_udp;  ///< the board's master device
#endif
  hal::ManualClock clock;  ///< the board's time: one control period a tick
  std::unique_ptr<board::Board1P> board;
  std::unique_ptr<sim::Station1P> station;

  /// `faults`: the board's devices wrapped in their fault decorators (fault injection), or none.
  explicit Lab1P(const std::vector<std::string>& board_overrides = {}, const hal::FaultSwitches* faults = nullptr) {
    auto bl = config::load_board_config(kBoardConfig1P, board_overrides);
    EXPECT_TRUE(bl.ok) << bl.error;
    cfg = bl.config;
    auto sl = sim::load_scenario_1p(kScenario1P, {});
    EXPECT_TRUE(sl.ok) << sl.error;
    scenario = sl.scenario;
    EXPECT_LE(cfg.buses.size(), buses.size());
    auto on = [&](int bus) -> Bus& { return buses[static_cast<std::size_t>(bus < 0 ? 0 : bus)]; };
    for (Bus::Endpoint* e : {&b_amps, &s_drive}) on(cfg.joint_bus(0)).attach(*e);
    for (Bus::Endpoint* e : {&b_ft, &s_ft}) on(cfg.ft_bus_index()).attach(*e);
    for (Bus::Endpoint* e : {&b_master, &s_master}) on(cfg.master_bus_index()).attach(*e);
    auto set = [](Bus::Endpoint& e, const board::DeviceFilters& d) { e.set_filters(d.f.data(), d.n); };
    set(b_amps, board::amp_filters(cfg, cfg.joint_bus(0)));
    set(b_ft, board::ft_filters(cfg));
    set(b_master, board::master_filters(cfg));
    board::Board1P::Buses bb{b_amps, b_ft, b_master};
    sim::Station1P::Buses sb{s_drive, s_ft, s_master};
    if (!cfg.ft_on_can()) {  // the Net F/T emulator on loopback UDP, any free ports
      EXPECT_EQ(hal::open_loopback_pair(b_net, s_net), "");
      bb.ft_net = &b_net;
      sb.ft_net = &s_net;
    }
#if NTRFC_HAVE_MASTER_UDP
    if (!cfg.master_on_can()) {  // the station on loopback UDP, any free ports
      EXPECT_EQ(hal::open_loopback_pair(b_master_net, s_master_net), "");
      master_udp.emplace(b_master_net, cfg.master_key, cfg.master_timeout_ticks(), cfg.master_control_timeout_ticks(),
                         cfg.master_rate_lsb);
      bb.master_device = &*master_udp;
      sb.master_net = &s_master_net;
    }
#endif
    board = std::make_unique<board::Board1P>(cfg, bb, clock, faults);
    station = std::make_unique<sim::Station1P>(cfg, scenario, sb);
  }
  void tick(bool overran = false) {
    board->tick(overran);
    station->poll();
    clock.advance_ns(static_cast<std::uint64_t>(std::llround(cfg.period_s() * 1e9)));
  }
  /// Ticks until the board reaches `p` or a fault; the tick count, or -1 after max_ticks.
  int run_until(board::BoardPhase p, int max_ticks) {
    for (int k = 0; k < max_ticks; ++k) {
      tick();
      if (board->phase() == p || board->phase() == board::BoardPhase::kFault) return k;
    }
    return -1;
  }
};

}  // namespace ntrfc::test
