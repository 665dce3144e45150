// CAN frames, filters and bus state, in the layout-independent form the drivers use. The
// SocketCAN flag bits are kept in the identifier word, as Linux does (linux/can.h), so a frame
// round-trips through a socket, a candump log or a pcap capture unchanged.
#pragma once

#include <array>
#include <cstdint>

namespace ntrfc::hal {

struct CanFrame {
  static constexpr std::uint32_t kExtendedFlag = 0x80000000u;  ///< CAN_EFF_FLAG
  static constexpr std::uint32_t kRtrFlag = 0x40000000u;       ///< CAN_RTR_FLAG
  static constexpr std::uint32_t kErrorFlag = 0x20000000u;     ///< CAN_ERR_FLAG
  static constexpr std::uint32_t kStandardMask = 0x7FFu;
  static constexpr std::uint32_t kExtendedMask = 0x1FFFFFFFu;

  std::uint32_t id = 0;  ///< identifier and flags
  std::uint8_t len = 0;  ///< 0..8
  std::array<std::uint8_t, 8> data{};
  std::uint64_t timestamp_ns = 0;  ///< receive time (kernel timestamp where available)

  bool extended() const { return (id & kExtendedFlag) != 0; }
  bool rtr() const { return (id & kRtrFlag) != 0; }
  bool error() const { return (id & kErrorFlag) != 0; }
  std::uint32_t identifier() const { return id & (extended() ? kExtendedMask : kStandardMask); }

  static CanFrame standard(std::uint32_t ident, std::uint8_t n, const std::uint8_t* bytes) {
    CanFrame f;
    f.id = ident & kStandardMask;
    f.len = n > 8 ? 8 : n;
    for (std::uint8_t i = 0; i < f.len; ++i) f.data[i] = bytes[i];
    return f;
  }
};

inline bool operator==(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.len != b.len) return false;
  for (std::uint8_t i = 0; i < a.len && i < 8; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

/// Accept a frame when (frame.id & mask) == (id & mask), as CAN_RAW_FILTER.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool accepts(const CanFrame& f) const { return (f.id & mask) == (id & mask); }
};

enum class CanBusState : std::uint8_t { kErrorActive = 0, kErrorPassive, kBusOff };

}  // namespace ntrfc::hal
