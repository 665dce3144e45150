// A UDP socket for the Linux board and the host: bound to a local address and port, talking to
// one configured peer. Non-blocking. Datagrams from any other address or port are dropped and
// counted (foreign()): only the configured device, or station, is heard.
#pragma once

#include <cstdint>
#include <string>

#include "ntrfc/hal/net/datagram.hpp"

namespace ntrfc::hal {

class UdpLink final : public DatagramLink {
 public:
  UdpLink() = default;
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;
  ~UdpLink() override { close(); }

  /// Binds local_ip:local_port (port 0: any free port, see local_port()) and sets the peer
  /// (dotted IPv4 addresses). "" or one line saying why not.
  std::string open(const std::string& local_ip, std::uint16_t local_port, const std::string& peer_ip, std::uint16_t peer_port);
  /// A new peer (e.g. once the other side's ephemeral port is known). "" or why not.
  std::string set_peer(const std::string& peer_ip, std::uint16_t peer_port);
  void close();
  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  std::uint16_t local_port() const { return local_port_; }

  bool send(const std::uint8_t* data, std::size_t n) override;
  long receive(std::uint8_t* buf, std::size_t capacity) override;

  /// Datagrams dropped because they came from another address or port.
  std::uint64_t foreign() const { return foreign_; }
  std::uint64_t send_failures() const { return send_failures_; }

 private:
  int fd_ = -1;
  std::uint16_t local_port_ = 0;
  std::uint32_t peer_addr_ = 0;  ///< network byte order
  std::uint16_t peer_port_ = 0;  ///< network byte order
  std::uint64_t foreign_ = 0, send_failures_ = 0;
};

/// Two links on 127.0.0.1, each the other's only peer, on free ports (laboratories and tests: the
/// board's end and a device's). "" or why not.
std::string open_loopback_pair(UdpLink& board, UdpLink& device);

}  // namespace ntrfc::hal
