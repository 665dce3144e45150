// The operator's station's side of the master link over UDP (hal/master_link_udp.hpp), shared by
// the 1P and the 6-dof stations: one authenticated COMMAND datagram a station cycle, the
// authenticated REFLECT datagrams back. The sequence starts at the wall clock's nanoseconds, so
// that a restarted station continues above what the board has taken. Builds without libsodium
// have no UDP master link (the laboratories then make no station socket).
#pragma once

#include <chrono>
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
  if (seq == 0)
    seq = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
  mu::Command c;
  c.seq = ++seq;
  bool clipped = false;
  for (int i = 0; i < 3; ++i) {
    c.counts[static_cast<std::size_t>(i)] = hal::master_link::to_counts(lin[i], board.master_rate_lsb, clipped);
    c.counts[static_cast<std::size_t>(3 + i)] = hal::master_link::to_counts(ang[i], board.master_rate_lsb, clipped);
  }
  if (board.master_station_control)
    c.flags = static_cast<std::uint8_t>((estop ? hal::master_link::kEstopBit : 0) | (reset ? hal::master_link::kResetBit : 0));
  const auto b = mu::encode(board.master_key, c);
  return link.send(b.data(), b.size());
#else
  (void)link, (void)board, (void)seq, (void)lin, (void)ang, (void)estop, (void)reset;
  return false;
#endif
}

/// The next authentic force reflection (N, {M}); false when there is none (forged ones skipped).
inline bool receive_reflection(hal::DatagramLink& link, const std::array<std::uint8_t, 32>& key, Vec3<double>& F_N) {
#if NTRFC_HAVE_MASTER_UDP
  namespace mu = hal::master_udp;
  std::uint8_t buf[mu::kReflectBytes + 1];
  for (int guard = 0; guard < 64; ++guard) {
    const long n = link.receive(buf, sizeof buf);
    if (n < 0) return false;
    mu::Reflection r;
    if (mu::decode(key, buf, static_cast<std::size_t>(n), r) != mu::Verdict::kOk) continue;
    for (int i = 0; i < 3; ++i) F_N(i) = r.counts[static_cast<std::size_t>(i)] * hal::master_link::kForceLsb;
    return true;
  }
  return false;
#else
  (void)link, (void)key, (void)F_N;
  return false;
#endif
}

}  // namespace ntrfc::sim
