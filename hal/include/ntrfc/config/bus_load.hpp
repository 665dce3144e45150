// Each bus's worst-case load per control period, from the frames the board config's devices send
// and receive on it (every frame at its worst-case length, hal/can/frame_bits.hpp):
//
//   a bus with drives      SYNC (0 bytes) once a period; per drive RPDO1 (controlword + target,
//                          6 bytes) and TPDO1 (statusword + position, 6 bytes); heartbeats
//                          (1 byte) every servo.heartbeat_producer_ms
//   the F/T sensor         READ_SG (0 bytes) and its two replies (8 and 6 bytes) once a period
//   the master link        RATE_LIN + RATE_ANG (8 bytes each) and CONTROL (8 bytes, with station
//                          control) at the station's rate; REFLECT_F (8 bytes) once a period
//
// Bring-up traffic (NMT, SDO) and the rare EMCY are not cyclic and left out. A cyclic bus runs at
// 80% at most: the loader refuses a bus above it, naming the bus, its load and its three largest
// contributors. docs/bus-layouts.md has the layouts and their loads.
#pragma once

#include <string>
#include <vector>

#include "ntrfc/config/board_config.hpp"

namespace ntrfc::config {

inline constexpr double kMaxBusLoad = 0.80;

struct BusLoadTerm {
  std::string what;  ///< "drives (nodes 1, 2, 3): RPDO1 + TPDO1"
  double bits = 0;   ///< per control period
};

struct BusLoad {
  std::string name, interface;
  double bitrate_bps = 0;
  double period_s = 0;
  double bits = 0;         ///< per control period, every term
  double load = 0;         ///< bits / (bitrate * period)
  bool sync = false;       ///< the board sends a SYNC on it (drives are on it)
  int drives = 0;
  std::vector<BusLoadTerm> terms;  ///< largest first

  /// "can1 (vcan1): 74.9% of 1000 bits per 1 ms period".
  std::string summary() const;
  /// The three largest terms: "drives (...) 690 bits, SYNC 55 bits, heartbeats 3.9 bits".
  std::string largest(int n = 3) const;
};

/// Every bus of the config, in its order. The config's bus names must resolve (validated).
std::vector<BusLoad> bus_loads(const BoardConfig& c);

/// "" when every bus is at or below kMaxBusLoad, else one line for the first that is not:
/// "bus[i]: NAME (IFACE): X% of N bits per P ms period, above the 80% a cyclic bus may carry;
/// largest: ...". The loader's check, and the laboratory's on a layout merged with a scenario.
std::string bus_load_refusal(const BoardConfig& c);

}  // namespace ntrfc::config
