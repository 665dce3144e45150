// Linux SocketCAN transport: a raw CAN socket (PF_CAN, SOCK_RAW, CAN_RAW), non-blocking, with
// CAN_RAW_FILTER receive filters, every error-frame class enabled, and kernel receive
// timestamps (SO_TIMESTAMPNS). Linux board and host only.
//
// Bus state is tracked from the kernel's error frames (linux/can/error.h): controller
// error-passive -> kErrorPassive, recovered-active -> kErrorActive, bus-off -> kBusOff,
// restarted -> kErrorActive.
// Recovery policy: the driver does not restart the controller itself. The interface is to be
// configured with automatic restart (`ip link set can0 type can bitrate 1000000 restart-ms 100`);
// while bus-off, send() refuses (the supervisor stops the arm); the kernel's "restarted" error
// frame returns the bus to error-active, and bring-up (NMT, enable) is the supervisor's decision.
#pragma once

#include <cstdint>
#include <string>

#include "ntrfc/hal/can/bus.hpp"

namespace ntrfc::hal {

/// The bus state after an error frame (pure: the rule above, testable without a kernel).
CanBusState bus_state_after_error_frame(CanBusState previous, const CanFrame& error_frame);

class SocketCanBus final : public CanBus {
 public:
  SocketCanBus() = default;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;
  ~SocketCanBus() override { close(); }

  /// Opens `iface` (e.g. "can0", "vcan0"). rcvbuf_bytes > 0 raises the socket receive buffer
  /// (SO_RCVBUFFORCE, needs CAP_NET_ADMIN; falls back to SO_RCVBUF). "" or one line saying why.
  std::string open(const std::string& iface, int rcvbuf_bytes = 0);
  void close();
  bool is_open() const { return fd_ >= 0; }
  /// The socket, for a poll() over several buses; -1 when closed.
  int fd() const { return fd_; }

  bool send(const CanFrame& frame) override;
  /// Next frame, data or error; error frames also update state(). Non-blocking.
  bool receive(CanFrame& frame) override;
  bool set_filters(const CanFilter* filters, std::size_t count) override;
  CanBusState state() const override { return state_; }

  /// Waits until a frame can be read or `timeout_ms` passes (poll). False on timeout or error.
  bool wait_readable(int timeout_ms);

  std::uint64_t send_failures() const { return send_failures_; }
  std::uint64_t error_frames() const { return error_frames_; }

 private:
  int fd_ = -1;
  CanBusState state_ = CanBusState::kBusOff;  // until opened
  std::uint64_t send_failures_ = 0, error_frames_ = 0;
};

}  // namespace ntrfc::hal
