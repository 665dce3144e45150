// The operator's station's side of the master link over UDP (hal/master_link_udp.hpp), shared by
// the 1P and the 6-dof stations: one authenticated COMMAND datagram a station cycle, the
// authenticated REFLECT datagrams back (the protocol's station side is hal's: master_udp::
// send_command, receive_reflection; these take the board config). Builds without libsodium
// have no UDP master link (the laboratories then make no station socket).
#pragma once

#include <array>
#include <cstdint>

#include "ntrfc/config/board_config.hpp"
#include "ntrfc/hal/net/datagram.hpp"
#include "ntrfc/rigid.hpp"
#if NTRFC_HAVE_MASTER_UDP
#include "ntrfc/hal/master_link_udp.hpp"
#endif

namespace ntrfc::sim {

/// The command (m/s, rad/s) with the station's flags (station control: the emergency stop, a
/// reset request), under the board config's key.
inline bool send_command_udp(hal::DatagramLink& link, const config::BoardConfig& board, std::uint64_t& seq, const double lin[3],
                             const double ang[3], bool estop, bool reset) {
#if NTRFC_HAVE_MASTER_UDP
  namespace mu = hal::master_udp;
  if (seq == 0) seq = mu::first_sequence();
  const std::array<double, 6> twist{lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]};
  const std::uint8_t flags = board.master_station_control
                                 ? static_cast<std::uint8_t>((estop ? hal::master_link::kEstopBit : 0) | (reset ? hal::master_link::kResetBit : 0))
                                 : 0;
  bool clipped = false;
  return mu::send_command(link, board.master_key, seq, twist, board.master_rate_lsb, flags, clipped);
#else
  (void)link, (void)board, (void)seq, (void)lin, (void)ang, (void)estop, (void)reset;
  return false;
#endif
}

/// The next authentic force reflection (N, {M}); false when there is none (forged ones skipped).
inline bool receive_reflection(hal::DatagramLink& link, const std::array<std::uint8_t, 32>& key, Vec3<double>& F_N) {
#if NTRFC_HAVE_MASTER_UDP
  std::array<double, 3> F{};
  std::uint64_t refused = 0;
  if (!hal::master_udp::receive_reflection(link, key, F, refused)) return false;
  F_N = Vec3<double>(F[0], F[1], F[2]);
  return true;
#else
  (void)link, (void)key, (void)F_N;
  return false;
#endif
}

}  // namespace ntrfc::sim
