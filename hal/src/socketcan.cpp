#include "ntrfc/hal/can/socketcan.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace ntrfc::hal {

CanBusState bus_state_after_error_frame(CanBusState previous, const CanFrame& f) {
  if (!f.error()) return previous;
  const std::uint32_t cls = f.id & CAN_ERR_MASK;
  if (cls & CAN_ERR_BUSOFF) return CanBusState::kBusOff;
  if (cls & CAN_ERR_RESTARTED) return CanBusState::kErrorActive;
  if (cls & CAN_ERR_CRTL) {
    const std::uint8_t ctrl = f.len > 1 ? f.data[1] : 0;
    if (ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) return CanBusState::kErrorPassive;
    if (ctrl & CAN_ERR_CRTL_ACTIVE) return CanBusState::kErrorActive;
  }
  return previous;
}

std::string SocketCanBus::open(const std::string& iface, int rcvbuf_bytes) {
  close();
  if (iface.empty() || iface.size() >= IFNAMSIZ) return "CAN interface name '" + iface + "' is empty or too long";
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return iface + ": socket(PF_CAN, SOCK_RAW, CAN_RAW): " + std::strerror(errno);
  auto fail = [&](const std::string& what) {
    const std::string msg = iface + ": " + what + ": " + std::strerror(errno);
    ::close(fd);
    return msg;
  };
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, iface.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) return fail("no such interface (SIOCGIFINDEX)");
  const can_err_mask_t err_mask = CAN_ERR_MASK;  // every error class
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0)
    return fail("setsockopt(CAN_RAW_ERR_FILTER)");
  const int on = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0) return fail("setsockopt(SO_TIMESTAMPNS)");
  if (rcvbuf_bytes > 0 && ::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf_bytes, sizeof rcvbuf_bytes) < 0 &&
      ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf_bytes, sizeof rcvbuf_bytes) < 0)
    return fail("setsockopt(SO_RCVBUF)");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) return fail("bind");
  fd_ = fd;
  state_ = CanBusState::kErrorActive;
  return "";
}

void SocketCanBus::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_ = CanBusState::kBusOff;
}

bool SocketCanBus::send(const CanFrame& f) {
  if (fd_ < 0 || state_ == CanBusState::kBusOff) {
    ++send_failures_;
    return false;
  }
  can_frame cf{};
  cf.can_id = f.id;
  cf.len = f.len > 8 ? 8 : f.len;
  std::memcpy(cf.data, f.data.data(), 8);
  const ssize_t n = ::write(fd_, &cf, sizeof cf);
  if (n != static_cast<ssize_t>(sizeof cf)) {
    ++send_failures_;  // EAGAIN (queue full), ENOBUFS, ENETDOWN: the caller decides
    return false;
  }
  return true;
}

bool SocketCanBus::receive(CanFrame& f) {
  if (fd_ < 0) return false;
  can_frame cf{};
  iovec iov{&cf, sizeof cf};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n != static_cast<ssize_t>(sizeof cf)) return false;
  f = CanFrame{};
  f.id = cf.can_id;
  f.len = cf.len > 8 ? 8 : cf.len;
  std::memcpy(f.data.data(), cf.data, 8);
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts;
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      f.timestamp_ns = static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<std::uint64_t>(ts.tv_nsec);
    }
  }
  if (f.error()) {
    ++error_frames_;
    state_ = bus_state_after_error_frame(state_, f);
  }
  return true;
}

bool SocketCanBus::set_filters(const CanFilter* filters, std::size_t count) {
  if (fd_ < 0 || count > 64) return false;
  can_filter kf[64];
  for (std::size_t i = 0; i < count; ++i) {
    kf[i].can_id = filters[i].id;
    kf[i].can_mask = filters[i].mask;
  }
  if (count == 0) {  // accept everything
    kf[0].can_id = 0;
    kf[0].can_mask = 0;
    count = 1;
  }
  return ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, kf, static_cast<socklen_t>(count * sizeof(can_filter))) == 0;
}

bool SocketCanBus::wait_readable(int timeout_ms) {
  if (fd_ < 0) return false;
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, timeout_ms) == 1 && (p.revents & POLLIN);
}

}  // namespace ntrfc::hal
