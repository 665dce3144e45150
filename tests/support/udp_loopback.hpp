// Two UDP links on loopback, each the other's only peer, on free ports: the board's end and the
// device's (a sensor, a station) for the tests of the datagram devices.
#pragma once

#include <gtest/gtest.h>

#include "ntrfc/hal/net/udp.hpp"

namespace ntrfc::test {

struct UdpLoopback {
  hal::UdpLink board, device;
  UdpLoopback() {
    EXPECT_EQ(device.open("127.0.0.1", 0, "127.0.0.1", 9), "");
    EXPECT_EQ(board.open("127.0.0.1", 0, "127.0.0.1", device.local_port()), "");
    EXPECT_EQ(device.set_peer("127.0.0.1", board.local_port()), "");
  }
};

}  // namespace ntrfc::test
