// The seam between a datagram protocol (ATI's RDT, the master link over UDP) and its transport:
// a UDP socket on the Linux board and the host (udp.hpp), anything that carries whole datagrams
// in tests. Non-blocking and allocation-free: send() sends or fails, receive() returns one
// datagram from the configured peer or nothing.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ntrfc::hal {

class DatagramLink {
 public:
  virtual ~DatagramLink() = default;
  /// Send one datagram to the peer; false if it could not be sent now.
  virtual bool send(const std::uint8_t* data, std::size_t n) = 0;
  /// The next datagram from the peer into `buf` (at most `capacity` bytes): its length, or -1 if
  /// there is none. A longer datagram is cut to `capacity` and its length returned as
  /// capacity + 1 (so that a decoder refuses it); datagrams from anyone else are dropped.
  virtual long receive(std::uint8_t* buf, std::size_t capacity) = 0;
};

}  // namespace ntrfc::hal
