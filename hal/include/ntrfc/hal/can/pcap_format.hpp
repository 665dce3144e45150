// The bytes of a pcap capture of CAN frames (LINKTYPE_CAN_SOCKETCAN, 227; microsecond stamps),
// which Wireshark and tshark decode (tshark -r FILE -d can.subdissector,canopen). Header-only,
// no files: the Linux board's PcapWriter (log.hpp) writes them to a file, a bare-metal image to a
// buffer it hands to the host.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ntrfc/hal/can/frame.hpp"

namespace ntrfc::hal::pcap {

inline constexpr std::uint32_t kLinkTypeCanSocketCan = 227;
inline constexpr std::size_t kGlobalHeaderBytes = 24;
inline constexpr std::size_t kRecordBytes = 16 + 16;  ///< the record header, a SocketCAN frame

namespace detail {
inline void put_le32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline void put_be32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}
}  // namespace detail

/// The global header, little-endian: magic, version 2.4, zone 0, sigfigs 0, snaplen, link type.
inline void global_header(std::uint8_t out[kGlobalHeaderBytes]) {
  detail::put_le32(out, 0xa1b2c3d4u);
  out[4] = 2, out[5] = 0, out[6] = 4, out[7] = 0;
  detail::put_le32(out + 8, 0);
  detail::put_le32(out + 12, 0);
  detail::put_le32(out + 16, 16);
  detail::put_le32(out + 20, kLinkTypeCanSocketCan);
}

/// One frame: its timestamp, then the 16-byte SocketCAN frame (identifier and flags big-endian).
inline void record(const CanFrame& f, std::uint8_t out[kRecordBytes]) {
  detail::put_le32(out, static_cast<std::uint32_t>(f.timestamp_ns / 1000000000ull));
  detail::put_le32(out + 4, static_cast<std::uint32_t>((f.timestamp_ns % 1000000000ull) / 1000ull));
  detail::put_le32(out + 8, 16);
  detail::put_le32(out + 12, 16);
  std::uint8_t* c = out + 16;
  detail::put_be32(c, f.id);
  c[4] = f.len;
  c[5] = c[6] = c[7] = 0;
  for (std::size_t i = 0; i < 8; ++i) c[8 + i] = f.data[i];
}

}  // namespace ntrfc::hal::pcap
