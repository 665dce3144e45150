// The one seam between the protocol stacks (CANopen, ATI F/T, master link) and a CAN driver:
// SocketCAN on the Linux board, the in-process VirtualBus in tests and in host-sim.
// Non-blocking and allocation-free: send() queues or fails, receive() returns a frame or false.
#pragma once

#include <cstddef>

#include "ntrfc/hal/can/frame.hpp"

namespace ntrfc::hal {

class CanBus {
 public:
  virtual ~CanBus() = default;
  /// Queue one frame for transmission; false if the bus is off or the queue is full.
  virtual bool send(const CanFrame& frame) = 0;
  /// Take the next received frame that passes the filters; false if there is none.
  virtual bool receive(CanFrame& frame) = 0;
  /// Replace the receive filters (count 0: accept everything). False if too many.
  virtual bool set_filters(const CanFilter* filters, std::size_t count) = 0;
  virtual CanBusState state() const = 0;
};

}  // namespace ntrfc::hal
