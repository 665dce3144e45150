// Two UDP links on loopback, each the other's only peer, on free ports: the board's end and the
// device's (a sensor, a station) for the tests of the datagram devices.
#pragma once

#include <gtest/gtest.h>

#include "ntrfc/hal/net/udp.hpp"

namespace ntrfc::test {

struct UdpLoopback {
  hal::UdpLink board, device;
  UdpLoopback() { EXPECT_EQ(hal::open_loopback_pair(board, device), ""); }
};

}  // namespace ntrfc::test
