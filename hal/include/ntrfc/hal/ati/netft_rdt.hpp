// ATI Net F/T and Axia: the Raw Data Transfer (RDT) protocol over UDP, port 49152, every field
// big-endian (ATI's Net F/T manual 9620-05-NET FT; the ROS netft_rdt_driver and
// ros2_net_ft_driver agree on the layout; ../shared/reference/peers.md 7.3):
//
//   request, 8 bytes:  u16 header 0x1234, u16 command, u32 sample count (0: until stopped)
//                      commands 0x0000 stop, 0x0002 real-time streaming, 0x0042 set software bias
//   record, 36 bytes:  u32 rdt_sequence, u32 ft_sequence, u32 status,
//                      i32 Fx Fy Fz Tx Ty Tz in counts (counts per force / per torque: the sensor's
//                      configuration, cfgcpf / cfgcpt)
//
// rdt_sequence counts every record the sensor sends: a gap is a lost record, one at or before the
// last taken is late (out of order) and is dropped. A non-zero status word is a sensor fault.
// Pure functions and a small tracker: no heap, no exceptions, bounded.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace ntrfc::hal::netft {

inline constexpr std::uint16_t kPort = 49152;
inline constexpr std::uint16_t kHeader = 0x1234;
inline constexpr std::size_t kRequestBytes = 8;
inline constexpr std::size_t kRecordBytes = 36;

enum class Command : std::uint16_t {
  kStop = 0x0000,
  kStartStreaming = 0x0002,
  kSetSoftwareBias = 0x0042,
};

struct Request {
  Command command = Command::kStop;
  std::uint32_t sample_count = 0;  ///< 0: stream until stopped
};

struct Record {
  std::uint32_t rdt_sequence = 0;
  std::uint32_t ft_sequence = 0;
  std::uint32_t status = 0;  ///< 0: healthy
  std::array<std::int32_t, 6> counts{};  ///< Fx Fy Fz Tx Ty Tz
};

namespace detail {
inline void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
inline void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}
inline std::uint16_t get16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
inline std::uint32_t get32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | static_cast<std::uint32_t>(p[3]);
}
}  // namespace detail

inline std::array<std::uint8_t, kRequestBytes> encode(const Request& r) {
  std::array<std::uint8_t, kRequestBytes> b{};
  detail::put16(b.data(), kHeader);
  detail::put16(b.data() + 2, static_cast<std::uint16_t>(r.command));
  detail::put32(b.data() + 4, r.sample_count);
  return b;
}

/// A request as the sensor reads it: exactly 8 bytes, the header, a known command.
inline bool decode(const std::uint8_t* p, std::size_t n, Request& out) {
  if (n != kRequestBytes || detail::get16(p) != kHeader) return false;
  const std::uint16_t c = detail::get16(p + 2);
  if (c != 0x0000 && c != 0x0002 && c != 0x0042) return false;
  out.command = static_cast<Command>(c);
  out.sample_count = detail::get32(p + 4);
  return true;
}

inline std::array<std::uint8_t, kRecordBytes> encode(const Record& r) {
  std::array<std::uint8_t, kRecordBytes> b{};
  detail::put32(b.data(), r.rdt_sequence);
  detail::put32(b.data() + 4, r.ft_sequence);
  detail::put32(b.data() + 8, r.status);
  for (int i = 0; i < 6; ++i) detail::put32(b.data() + 12 + 4 * i, static_cast<std::uint32_t>(r.counts[static_cast<std::size_t>(i)]));
  return b;
}

/// A record: exactly 36 bytes (anything else is not one).
inline bool decode(const std::uint8_t* p, std::size_t n, Record& out) {
  if (n != kRecordBytes) return false;
  out.rdt_sequence = detail::get32(p);
  out.ft_sequence = detail::get32(p + 4);
  out.status = detail::get32(p + 8);
  for (int i = 0; i < 6; ++i) out.counts[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(detail::get32(p + 12 + 4 * i));
  return true;
}

/// What one record did to the stream.
enum class Arrival : std::uint8_t {
  kNext = 0,    ///< the next record (or the first)
  kAfterGap,    ///< newer, with records lost before it (counted)
  kLate,        ///< at or before the last one taken: out of order or repeated, dropped
};

/// Loss and order from rdt_sequence (modulo 2^32: a jump forward of less than 2^31 is newer).
class SequenceTracker {
 public:
  Arrival take(std::uint32_t seq) {
    if (!started_) {
      started_ = true;
      last_ = seq;
      return Arrival::kNext;
    }
    const std::uint32_t ahead = seq - last_;  // modulo 2^32
    if (ahead == 0 || ahead >= 0x80000000u) {
      ++late_;
      return Arrival::kLate;
    }
    last_ = seq;
    if (ahead == 1) return Arrival::kNext;
    lost_ += ahead - 1;
    return Arrival::kAfterGap;
  }
  void reset() { *this = SequenceTracker(); }
  std::uint64_t lost() const { return lost_; }
  std::uint64_t late() const { return late_; }
  std::uint32_t last() const { return last_; }
  bool started() const { return started_; }

 private:
  bool started_ = false;
  std::uint32_t last_ = 0;
  std::uint64_t lost_ = 0, late_ = 0;
};

}  // namespace ntrfc::hal::netft
