// The master link: the project's own small CAN protocol between the operator's station (the
// PHANToM-like master) and the board. Documented in docs/protocols.md ("Master link").
//
//   station -> board, every station cycle (>= 500 Hz):
//     base+0 RATE_LIN  vx, vy, vz  i16 LE, 1e-4 m/s per count    seq u8   crc8
//     base+1 RATE_ANG  wx, wy, wz  i16 LE, 1e-4 rad/s per count  seq u8   crc8   (same seq)
//     (the count is the board config's master.rate_lsb: 1e-4 by default, +-3.2767 m/s; an arm's
//     fine teleoperation takes 1e-5, +-0.32767 m/s, rad/s)
//   board -> station, every control tick (force reflection, optional):
//     base+2 REFLECT_F fx, fy, fz  i16 LE, 0.01 N per count      seq u8   crc8
//   station -> board, every station cycle, when the board is configured for station control:
//     base+3 CONTROL   flags u8 (bit 0 emergency stop pressed, bit 1 reset request), 0 x 5,
//                      seq u8, crc8
//   crc8 = CRC-8/SMBUS (poly 0x07, init 0) over the identifier's low byte and bytes 0..6.
//
// Station control is fail-safe: no valid CONTROL frame for the configured timeout reads as the
// emergency stop pressed (a safety relay's heartbeat, not a request). A reset request counts
// once, on the first frame of a new sequence number that carries it.
//
// A command counts when both halves with the same sequence number and good checksums have
// arrived, and the sequence number differs from the last accepted one. No new command for
// `timeout_ticks` control ticks is a lost link (kFault): the supervisor then ramps the rate to 0.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/devices.hpp"

namespace ntrfc::hal::master_link {

constexpr double kRateLsb = 1e-4;   ///< m/s or rad/s per count
constexpr double kForceLsb = 1e-2;  ///< N per count

constexpr std::uint8_t crc8(const std::uint8_t* p, int n, std::uint8_t crc = 0) {
  for (int i = 0; i < n; ++i) {
    crc = static_cast<std::uint8_t>(crc ^ p[i]);
    for (int b = 0; b < 8; ++b) crc = static_cast<std::uint8_t>(crc & 0x80 ? (crc << 1) ^ 0x07 : crc << 1);
  }
  return crc;
}

inline std::int16_t to_counts(double v, double lsb, bool& clipped) {
  double c = v / lsb;
  if (std::isnan(c)) {  // no value to send: zero, flagged (a NaN has no integer conversion)
    clipped = true;
    return 0;
  }
  c = c < 0 ? c - 0.5 : c + 0.5;
  if (c > 32767) { clipped = true; return 32767; }
  if (c < -32768) { clipped = true; return -32768; }
  return static_cast<std::int16_t>(c);
}

/// Three values, a sequence number and the checksum, in one frame.
inline CanFrame encode3(std::uint32_t id, const double v[3], double lsb, std::uint8_t seq) {
  std::uint8_t d[8];
  bool clipped = false;
  for (int i = 0; i < 3; ++i) {
    const std::uint16_t u = static_cast<std::uint16_t>(to_counts(v[i], lsb, clipped));
    d[2 * i] = static_cast<std::uint8_t>(u);
    d[2 * i + 1] = static_cast<std::uint8_t>(u >> 8);
  }
  d[6] = seq;
  const std::uint8_t idb = static_cast<std::uint8_t>(id);
  d[7] = crc8(d, 7, crc8(&idb, 1));
  return CanFrame::standard(id, 8, d);
}

/// Checks the checksum; on success fills v and seq.
inline bool decode3(const CanFrame& f, double lsb, double v[3], std::uint8_t& seq) {
  if (f.len != 8 || f.extended() || f.rtr() || f.error()) return false;
  const std::uint8_t idb = static_cast<std::uint8_t>(f.identifier());
  if (crc8(f.data.data(), 7, crc8(&idb, 1)) != f.data[7]) return false;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::uint16_t u = static_cast<std::uint16_t>(f.data[2 * i] | (f.data[2 * i + 1] << 8));
    v[i] = static_cast<std::int16_t>(u) * lsb;
  }
  seq = f.data[6];
  return true;
}

constexpr std::uint8_t kEstopBit = 0x01;
constexpr std::uint8_t kResetBit = 0x02;

inline CanFrame encode_control(std::uint32_t id, std::uint8_t flags, std::uint8_t seq) {
  std::uint8_t d[8] = {flags, 0, 0, 0, 0, 0, seq, 0};
  const std::uint8_t idb = static_cast<std::uint8_t>(id);
  d[7] = crc8(d, 7, crc8(&idb, 1));
  return CanFrame::standard(id, 8, d);
}

/// Checks the length, the checksum and that the reserved bits and bytes are zero.
inline bool decode_control(const CanFrame& f, std::uint8_t& flags, std::uint8_t& seq) {
  if (f.len != 8 || f.extended() || f.rtr() || f.error()) return false;
  const std::uint8_t idb = static_cast<std::uint8_t>(f.identifier());
  if (crc8(f.data.data(), 7, crc8(&idb, 1)) != f.data[7]) return false;
  if ((f.data[0] & ~(kEstopBit | kResetBit)) != 0) return false;
  for (int i = 1; i < 6; ++i) {
    if (f.data[static_cast<std::size_t>(i)] != 0) return false;
  }
  flags = f.data[0];
  seq = f.data[6];
  return true;
}

/// What every master link does at the end of a read: age the last command and the last control
/// message by one tick, hand out the rate, and say whether the link holds (kStale before the first
/// command, kFault once the last one is older than `timeout` ticks).
struct CommandAge {
  std::uint16_t since = 0, control_since = 0;  ///< ticks since the last command, the last control message
  template <class Scalar>
  DeviceStatus finish(const double rate[6], bool accepted_any, std::uint16_t timeout, Cartesian<Scalar, 6>& xdot_C) {
    if (since < 0xFFFF) ++since;
    if (control_since < 0xFFFF) ++control_since;
    for (int i = 0; i < 6; ++i) xdot_C(i) = static_cast<Scalar>(rate[i]);
    if (!accepted_any) return DeviceStatus::kStale;
    return since > timeout ? DeviceStatus::kFault : DeviceStatus::kOk;
  }
};

/// The board side: a MasterDevice reading rate commands, sending force reflection.
/// The station's side (the laboratories' stations; master_link_udp.hpp has it over UDP): one
/// command, RATE_LIN and RATE_ANG with the same sequence number.
inline void send_command(CanBus& bus, std::uint32_t base, const double lin[3], const double ang[3], double rate_lsb, std::uint8_t seq) {
  bus.send(encode3(base, lin, rate_lsb, seq));
  bus.send(encode3(base + 1, ang, rate_lsb, seq));
}
/// The station's CONTROL frame: its emergency-stop button and reset request.
inline void send_control(CanBus& bus, std::uint32_t base, bool estop, bool reset, std::uint8_t seq) {
  const std::uint8_t flags = static_cast<std::uint8_t>((estop ? kEstopBit : 0) | (reset ? kResetBit : 0));
  bus.send(encode_control(base + 3, flags, seq));
}
/// True when `f` is a REFLECT_F frame of the link at `base` with a good checksum; then F_N holds it.
inline bool reflection_of(const CanFrame& f, std::uint32_t base, double F_N[3]) {
  std::uint8_t seq;
  return f.identifier() == base + 2 && decode3(f, kForceLsb, F_N, seq);
}

template <class Scalar>
class MasterLinkDevice final : public MasterDevice<Scalar, 6> {
 public:
  /// `control_timeout_ticks` > 0: station control (the CONTROL frames carry the emergency stop
  /// and the reset requests; silent for longer than this, the emergency stop); 0: none.
  /// `rate_lsb`: m/s (rad/s) per count of RATE_LIN/RATE_ANG, as the station encodes them.
  MasterLinkDevice(CanBus& bus, std::uint32_t base_id, std::uint16_t timeout_ticks = 20,
                   std::uint16_t control_timeout_ticks = 0, double rate_lsb = kRateLsb)
      : bus_(bus), base_(base_id), timeout_(timeout_ticks), control_timeout_(control_timeout_ticks), rate_lsb_(rate_lsb) {}

  /// Outside the loop the link is drained, so that its queue stays short and its timeout current.
  Result configure() override {
    service();
    return Result::kOk;
  }
  void service() override {
    Cartesian<Scalar, 6> xdot;
    read_rate(xdot);
  }

  DeviceStatus read_rate(Cartesian<Scalar, 6>& xdot_C) override {
    CanFrame f;
    for (int guard = 0; guard < 64 && bus_.receive(f); ++guard) {
      const std::uint32_t id = f.identifier();
      double v[3];
      std::uint8_t seq;
      if ((id == base_ || id == base_ + 1) && decode3(f, rate_lsb_, v, seq)) {
        const int half = id == base_ ? 0 : 1;
        for (int i = 0; i < 3; ++i) pending_[3 * half + i] = v[i];
        seq_[half] = seq;
        have_[half] = true;
        if (have_[0] && have_[1] && seq_[0] == seq_[1]) {
          if (!accepted_any_ || seq_[0] != last_seq_) {
            for (int i = 0; i < 6; ++i) rate_[i] = pending_[i];
            last_seq_ = seq_[0];
            accepted_any_ = true;
            age_.since = 0;
            ++commands_;
          }
          have_[0] = have_[1] = false;
        }
      } else if (id == base_ + 3) {
        std::uint8_t flags = 0, cseq = 0;
        if (decode_control(f, flags, cseq)) {
          estop_pressed_ = (flags & kEstopBit) != 0;
          if ((flags & kResetBit) && (!control_any_ || cseq != control_seq_)) ++reset_requests_;
          control_seq_ = cseq;
          control_any_ = true;
          age_.control_since = 0;
        } else {
          ++bad_frames_;
        }
      } else if (id == base_ || id == base_ + 1) {
        ++bad_frames_;
      }
    }
    return age_.finish(rate_, accepted_any_, timeout_, xdot_C);
  }

  /// Force reflection to the station: the contact force (N) the operator's hand should feel.
  bool write_reflection(const Cartesian<Scalar, 6>& F) override {
    const double f[3] = {static_cast<double>(F(0)), static_cast<double>(F(1)), static_cast<double>(F(2))};
    return bus_.send(encode3(base_ + 2, f, kForceLsb, reflect_seq_++));
  }

  /// Station control: the emergency stop as the board must take it this tick, pressed or the
  /// CONTROL frames silent for more than the control timeout (or never heard). Call after
  /// read_rate(). Without station control: never.
  bool estop() const override {
    return control_timeout_ > 0 && (!control_any_ || estop_pressed_ || age_.control_since > control_timeout_);
  }
  /// Reset requests received so far (each new sequence number carrying the reset bit).
  std::uint32_t reset_requests() const override { return reset_requests_; }

  std::uint32_t commands() const { return commands_; }
  std::uint32_t bad_frames() const { return bad_frames_; }

 private:
  CanBus& bus_;
  std::uint32_t base_;
  std::uint16_t timeout_;
  std::uint16_t control_timeout_;
  double rate_lsb_;
  double pending_[6] = {0, 0, 0, 0, 0, 0};
  double rate_[6] = {0, 0, 0, 0, 0, 0};
  std::uint8_t seq_[2] = {0, 0};
  bool have_[2] = {false, false};
  std::uint8_t last_seq_ = 0;
  bool accepted_any_ = false;
  CommandAge age_;
  std::uint32_t commands_ = 0, bad_frames_ = 0;
  std::uint8_t reflect_seq_ = 0;
  bool control_any_ = false, estop_pressed_ = true;
  std::uint8_t control_seq_ = 0;
  std::uint32_t reset_requests_ = 0;
};

}  // namespace ntrfc::hal::master_link
