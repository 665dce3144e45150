#include "ntrfc/hal/net/udp.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace ntrfc::hal {
namespace {

bool parse_ipv4(const std::string& ip, std::uint32_t& out) {
  in_addr a{};
  if (inet_pton(AF_INET, ip.c_str(), &a) != 1) return false;
  out = a.s_addr;
  return true;
}

}  // namespace

std::string UdpLink::open(const std::string& local_ip, std::uint16_t local_port, const std::string& peer_ip, std::uint16_t peer_port) {
  close();
  std::uint32_t local = 0;
  if (!parse_ipv4(local_ip, local)) return "local address \"" + local_ip + "\": not a dotted IPv4 address";
  if (const std::string why = set_peer(peer_ip, peer_port); !why.empty()) return why;
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return std::string("socket(AF_INET, SOCK_DGRAM): ") + std::strerror(errno);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = local;
  a.sin_port = htons(local_port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const std::string why = local_ip + ":" + std::to_string(local_port) + ": bind: " + std::strerror(errno);
    ::close(fd);
    return why;
  }
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  local_port_ = ntohs(a.sin_port);
  fd_ = fd;
  return "";
}

std::string UdpLink::set_peer(const std::string& peer_ip, std::uint16_t peer_port) {
  std::uint32_t peer = 0;
  if (!parse_ipv4(peer_ip, peer)) return "peer address \"" + peer_ip + "\": not a dotted IPv4 address";
  if (peer_port == 0) return "peer port: must be 1..65535";
  peer_addr_ = peer;
  peer_port_ = htons(peer_port);
  return "";
}

void UdpLink::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool UdpLink::send(const std::uint8_t* data, std::size_t n) {
  if (fd_ < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = peer_addr_;
  a.sin_port = peer_port_;
  const ssize_t r = ::sendto(fd_, data, n, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  if (r != static_cast<ssize_t>(n)) {
    ++send_failures_;
    return false;
  }
  return true;
}

long UdpLink::receive(std::uint8_t* buf, std::size_t capacity) {
  if (fd_ < 0) return -1;
  // Bounded: at most 64 foreign datagrams are skipped per call.
  for (int guard = 0; guard < 64; ++guard) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t r = ::recvfrom(fd_, buf, capacity, MSG_DONTWAIT | MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &len);
    if (r < 0) return -1;  // EAGAIN: nothing (or an error: nothing either)
    if (from.sin_addr.s_addr != peer_addr_ || from.sin_port != peer_port_) {
      ++foreign_;
      continue;
    }
    return static_cast<std::size_t>(r) > capacity ? static_cast<long>(capacity) + 1 : static_cast<long>(r);
  }
  return -1;
}

std::string open_loopback_pair(UdpLink& board, UdpLink& device) {
  std::string why = device.open("127.0.0.1", 0, "127.0.0.1", 9);  // the peer set once the board's port is known
  if (why.empty()) why = board.open("127.0.0.1", 0, "127.0.0.1", device.local_port());
  if (why.empty()) why = device.set_peer("127.0.0.1", board.local_port());
  return why;
}

}  // namespace ntrfc::hal
