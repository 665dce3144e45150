// The master link over UDP: the CAN master link's messages (master_link.hpp: the twist command,
// the station's emergency stop and reset, force reflection), one datagram each way per cycle,
// every datagram authenticated under a pre-shared key (libsodium crypto_auth, HMAC-SHA-512-256,
// 32-byte key and tag). Documented in docs/protocols.md ("Master link over UDP").
//
//   offset  0  u8 'N', u8 'M'   magic
//           2  u8 version = 1
//           3  u8 type: 1 COMMAND (station -> board), 2 REFLECT (board -> station)
//           4  u64 sequence, big-endian: strictly increasing per sender (the station starts it at
//              its wall clock's nanoseconds, so that a restarted station continues above)
//          12  COMMAND: vx vy vz wx wy wz i16 BE (master.rate_lsb per count), u8 flags (bit 0
//              emergency stop pressed, bit 1 reset request, others 0)          -> 25 bytes
//              REFLECT: fx fy fz i16 BE, 0.01 N per count                        -> 18 bytes
//          ..  32-byte tag over every byte before it
//
// The board takes a COMMAND only with a good tag (checked in constant time), the right length,
// magic, version, type and reserved bits, and a sequence above the last one it took: a forged
// datagram (bad tag), a replay or a stale one (sequence not above), a malformed one and, at the
// UDP link, one from any address but the configured station's, are dropped and counted, and
// never change the command. The link's timeouts are the CAN link's: no new command for
// timeout_ticks is a lost link (kFault); with station control, no good datagram for the control
// timeout reads as the emergency stop. A reset request counts once per datagram that carries it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "ntrfc/hal/devices.hpp"
#include "ntrfc/hal/master_link.hpp"
#include "ntrfc/hal/net/datagram.hpp"
#include "ntrfc/hal/net/psk.hpp"

namespace ntrfc::hal::master_udp {

inline constexpr std::size_t kKeyBytes = 32, kTagBytes = 32, kHeaderBytes = 12;
inline constexpr std::size_t kCommandBytes = kHeaderBytes + 13 + kTagBytes;  // 57
inline constexpr std::size_t kReflectBytes = kHeaderBytes + 6 + kTagBytes;   // 50
inline constexpr std::uint8_t kVersion = 1, kCommand = 1, kReflect = 2;

using Key = PresharedKey;
using hal::parse_key_hex;  // a key from its 64 hexadecimal digits (net/psk.hpp)

struct Command {
  std::uint64_t seq = 0;
  std::array<std::int16_t, 6> counts{};  ///< vx vy vz wx wy wz in counts of the rate lsb
  std::uint8_t flags = 0;                ///< master_link::kEstopBit | kResetBit
};

struct Reflection {
  std::uint64_t seq = 0;
  std::array<std::int16_t, 3> counts{};  ///< fx fy fz, 0.01 N per count
};

enum class Verdict : std::uint8_t {
  kOk = 0,
  kMalformed,  ///< length, magic, version, type or reserved bits
  kForged,     ///< the tag does not verify under the key
};

/// false only if libsodium could not start (it then refuses everything).
bool available();

std::array<std::uint8_t, kCommandBytes> encode(const Key& key, const Command& c);
std::array<std::uint8_t, kReflectBytes> encode(const Key& key, const Reflection& r);
Verdict decode(const Key& key, const std::uint8_t* p, std::size_t n, Command& out);
Verdict decode(const Key& key, const std::uint8_t* p, std::size_t n, Reflection& out);

// The station's side (the laboratories' stations, ntrfc-station).

/// Where a station's sequence starts: the wall clock's nanoseconds, so that a restarted station
/// continues above what the board has taken.
std::uint64_t first_sequence();
/// One COMMAND datagram under the sequence after `seq` (which it advances): the twist (vx vy vz
/// m/s, wx wy wz rad/s) in counts of `rate_lsb` (`clipped` set when one saturates) and the flags.
/// false if the link did not send it.
bool send_command(DatagramLink& link, const Key& key, std::uint64_t& seq, const std::array<double, 6>& twist, double rate_lsb,
                  std::uint8_t flags, bool& clipped);
/// The next authentic force reflection (N, {M}); datagrams that fail the tag or the format are
/// skipped and counted in `refused` (at most 64 read a call). false when there is none.
bool receive_reflection(DatagramLink& link, const Key& key, std::array<double, 3>& F_N, std::uint64_t& refused);

/// The board side: a MasterDevice over a DatagramLink to the station.
template <class Scalar>
class MasterLinkUdpDevice final : public MasterDevice<Scalar, 6> {
 public:
  /// `control_timeout_ticks` > 0: station control (the datagrams' flags are the emergency stop
  /// and the reset requests; no good datagram for longer than this, the emergency stop); 0: none.
  MasterLinkUdpDevice(DatagramLink& link, const Key& key, std::uint16_t timeout_ticks = 20,
                      std::uint16_t control_timeout_ticks = 0, double rate_lsb = master_link::kRateLsb)
      : link_(link), key_(key), timeout_(timeout_ticks), control_timeout_(control_timeout_ticks), rate_lsb_(rate_lsb) {}

  Result configure() override {
    service();
    return available() ? Result::kOk : Result::kError;
  }
  void describe_error(Text& out) const override { out.add("libsodium could not start"); }
  void service() override {
    Cartesian<Scalar, 6> xdot;
    read_rate(xdot);
  }

  DeviceStatus read_rate(Cartesian<Scalar, 6>& xdot_C) override {
    std::array<std::uint8_t, kCommandBytes + 1> buf{};
    for (int guard = 0; guard < 64; ++guard) {
      const long n = link_.receive(buf.data(), buf.size());
      if (n < 0) break;
      Command c;
      const Verdict v = decode(key_, buf.data(), static_cast<std::size_t>(n), c);
      if (v == Verdict::kMalformed) {
        ++malformed_;
        continue;
      }
      if (v == Verdict::kForged) {
        ++forged_;
        continue;
      }
      if (accepted_any_ && c.seq <= last_seq_) {
        ++replayed_;
        continue;
      }
      accepted_any_ = true;
      last_seq_ = c.seq;
      for (int i = 0; i < 6; ++i) rate_[i] = c.counts[static_cast<std::size_t>(i)] * rate_lsb_;
      estop_pressed_ = (c.flags & master_link::kEstopBit) != 0;
      if (c.flags & master_link::kResetBit) ++reset_requests_;
      age_.since = age_.control_since = 0;
      ++commands_;
    }
    return age_.finish(rate_, accepted_any_, timeout_, xdot_C);
  }

  bool write_reflection(const Cartesian<Scalar, 6>& F) override {
    Reflection r;
    r.seq = ++reflect_seq_;
    bool clipped = false;
    for (int i = 0; i < 3; ++i)
      r.counts[static_cast<std::size_t>(i)] = master_link::to_counts(static_cast<double>(F(i)), master_link::kForceLsb, clipped);
    const auto b = encode(key_, r);
    return link_.send(b.data(), b.size());
  }

  bool estop() const override {
    return control_timeout_ > 0 && (!accepted_any_ || estop_pressed_ || age_.control_since > control_timeout_);
  }
  std::uint32_t reset_requests() const override { return reset_requests_; }

  std::uint32_t commands() const { return commands_; }
  /// Dropped: a bad tag, a sequence not above the last taken, not a COMMAND datagram.
  std::uint32_t forged() const { return forged_; }
  std::uint32_t replayed() const { return replayed_; }
  std::uint32_t malformed() const { return malformed_; }

 private:
  DatagramLink& link_;
  Key key_;
  std::uint16_t timeout_, control_timeout_;
  double rate_lsb_;
  double rate_[6] = {0, 0, 0, 0, 0, 0};
  bool accepted_any_ = false, estop_pressed_ = true;
  std::uint64_t last_seq_ = 0, reflect_seq_ = 0;
  master_link::CommandAge age_;
  std::uint32_t commands_ = 0, forged_ = 0, replayed_ = 0, malformed_ = 0, reset_requests_ = 0;
};

}  // namespace ntrfc::hal::master_udp
