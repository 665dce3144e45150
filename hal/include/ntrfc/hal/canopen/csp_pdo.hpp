// The process data of a CiA 402 drive in cyclic synchronous position mode (CiA 402 §6.2.1 and
// CiA 301 PDO/SYNC): the SDO writes that map RPDO1 (controlword, target position) and TPDO1
// (statusword, position actual, sent at every SYNC) and set the mode, and the cyclic frames of a
// period: every drive's RPDO1, then the one SYNC, at which the drives take their targets.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/canopen/cia301.hpp"

namespace ntrfc::hal::canopen {

struct SdoWrite {
  std::uint16_t index;
  std::uint8_t subindex;
  std::uint32_t value;
  std::uint8_t size;
};

inline constexpr int kCspConfigWrites = 18;

/// The configuration writes for one drive, in order: heartbeat producer, CSP, the interpolation
/// period, the PDO mapping and communication (RPDO1 and TPDO1 with transmission type 1: RPDO1's
/// target is taken at the next SYNC, TPDO1 is sent at every SYNC; a drive left at its default
/// RPDO type 0xFF would take each target the moment it arrives, not with the other drives).
inline int csp_config_writes(std::uint8_t node, std::uint16_t heartbeat_producer_ms, std::uint8_t period_ms,
                             std::array<SdoWrite, kCspConfigWrites>& w) {
  const std::uint32_t n8 = node;
  std::size_t n = 0;
  w[n++] = {0x1017, 0, heartbeat_producer_ms, 2};          // heartbeat producer time
  w[n++] = {0x6060, 0, 8, 1};                              // modes of operation: CSP
  w[n++] = {0x60C2, 1, period_ms, 1};                      // interpolation period value
  w[n++] = {0x60C2, 2, static_cast<std::uint8_t>(-3), 1};  // ... in 10^-3 s
  w[n++] = {0x1400, 1, 0x80000200u + n8, 4};               // RPDO1 off while mapping
  w[n++] = {0x1600, 0, 0, 1};
  w[n++] = {0x1600, 1, 0x60400010u, 4};                    // controlword, 16 bit
  w[n++] = {0x1600, 2, 0x607A0020u, 4};                    // target position, 32 bit
  w[n++] = {0x1600, 0, 2, 1};
  w[n++] = {0x1400, 2, 1, 1};                              // transmission type 1: at the SYNC
  w[n++] = {0x1400, 1, 0x00000200u + n8, 4};               // RPDO1 on
  w[n++] = {0x1800, 1, 0x80000180u + n8, 4};               // TPDO1 off while mapping
  w[n++] = {0x1A00, 0, 0, 1};
  w[n++] = {0x1A00, 1, 0x60410010u, 4};                    // statusword
  w[n++] = {0x1A00, 2, 0x60640020u, 4};                    // position actual
  w[n++] = {0x1A00, 0, 2, 1};
  w[n++] = {0x1800, 2, 1, 1};                              // transmission type 1: every SYNC
  w[n++] = {0x1800, 1, 0x00000180u + n8, 4};               // TPDO1 on
  return static_cast<int>(n);
}

/// One period's cyclic frames: each drive's RPDO1 (controlword, target), then SYNC (the first
/// `count` drives of the arrays).
template <int N>
void send_cyclic(CanBus& bus, const std::array<std::uint8_t, static_cast<std::size_t>(N)>& nodes,
                 const std::array<std::uint16_t, static_cast<std::size_t>(N)>& controlwords,
                 const std::array<std::int32_t, static_cast<std::size_t>(N)>& targets, int count = N) {
  for (int i = 0; i < count && i < N; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    bus.send(cia301::rpdo1_csp(nodes[k], controlwords[k], targets[k]));
  }
  bus.send(cia301::sync_frame());
}

}  // namespace ntrfc::hal::canopen
