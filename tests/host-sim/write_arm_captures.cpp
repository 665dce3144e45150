// Writes one pcap capture per bus of the 6-dof board over CAN (ntrfc-board's BoardArm against
// Station6, merlin_3bus.toml: can0, can1, can2) from power-up through bring-up and 200 running
// ticks, for tshark to decode as CANopen (tests/host-sim/tshark_arm_buses.sh).
// Usage: write_arm_captures DIR   (writes DIR/can0.pcap, DIR/can1.pcap, DIR/can2.pcap)
#include <array>
#include <cstdio>
#include <memory>
#include <string>

#include "ntrfc/hal/can/log.hpp"
#include "ntrfc/sim/can_lab_6dof.hpp"

using namespace ntrfc;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_arm_captures DIR\n");
    return 2;
  }
  const auto bl = config::load_board_config(std::string(NTRFC_SOURCE_DIR) + "/board/merlin-linux/config/merlin_3bus.toml");
  const auto sl = sim::load_scenario_6dof(std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/6dof_corner.toml", {});
  if (!bl.ok || !sl.ok) {
    std::fprintf(stderr, "%s%s\n", bl.error.c_str(), sl.error.c_str());
    return 2;
  }
  std::array<hal::PcapWriter, board::kMaxBuses> writers;
  std::string error;
  auto prepare = [&](int b, sim::CanLab6::Bus& bus) {
    hal::PcapWriter& w = writers[static_cast<std::size_t>(b)];
    const std::string e = w.open(std::string(argv[1]) + "/" + bl.config.buses[static_cast<std::size_t>(b)].name + ".pcap");
    if (!e.empty()) error = e;
    bus.set_tap([](void* ctx, const hal::CanFrame& f) { static_cast<hal::PcapWriter*>(ctx)->write(f); }, &w);
  };
  sim::CanLab6 lab(sl.scenario, bl.config, nullptr, nullptr, prepare);
  if (!error.empty() || !lab.error().empty()) {
    std::fprintf(stderr, "%s%s\n", error.c_str(), lab.error().c_str());
    return 1;
  }
  for (int k = 0; k < 200; ++k) lab.tick();
  return lab.board().phase() == board::BoardPhase::kRunning ? 0 : 1;
}
