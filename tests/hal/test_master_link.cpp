#include "ntrfc/hal/master_link.hpp"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "../support/candump_text.hpp"
#include "ntrfc/hal/can/log.hpp"
#include "ntrfc/hal/can/virtual_bus.hpp"

namespace {

using namespace ntrfc::hal;
using ntrfc::test::cd;
using namespace ntrfc::hal::master_link;
using ntrfc::Cartesian;


TEST(MasterLink, Crc8IsSmbus) {
  const std::uint8_t check[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc8(check, 9), 0xF4);  // the CRC-8/SMBUS check value
}

TEST(MasterLink, GoldenRateFrame) {
  const double v[3] = {0.1, -0.2, 0.0015};  // m/s -> 1000, -2000, 15 counts
  const CanFrame f = encode3(0x300, v, kRateLsb, 7);
  const std::uint8_t body[7] = {0xE8, 0x03, 0x30, 0xF8, 0x0F, 0x00, 0x07};
  const std::uint8_t idb = 0x00;
  const std::uint8_t crc = crc8(body, 7, crc8(&idb, 1));
  char want[64];
  std::snprintf(want, sizeof want, "300#E80330F80F0007%02X", crc);
  EXPECT_EQ(cd(f), want);
  double back[3];
  std::uint8_t seq;
  ASSERT_TRUE(decode3(f, kRateLsb, back, seq));
  EXPECT_NEAR(back[0], 0.1, 1e-12);
  EXPECT_NEAR(back[1], -0.2, 1e-12);
  EXPECT_EQ(seq, 7);
  CanFrame bad = f;
  bad.data[2] ^= 0x01;  // one bit flipped on the wire
  EXPECT_FALSE(decode3(bad, kRateLsb, back, seq));
  CanFrame moved = f;
  moved.id = 0x301;  // the checksum covers the identifier: a frame cannot change axis
  EXPECT_FALSE(decode3(moved, kRateLsb, back, seq));
}

struct Link {
  VirtualCanBus<64, 4, 4> bus;
  VirtualCanBus<64, 4, 4>::Endpoint station, board;
  MasterLinkDevice<double> dev{board, 0x300, 20};
  std::uint8_t seq = 0;
  Link() {
    bus.attach(station);
    bus.attach(board);
  }
  void send(const double lin[3], const double ang[3], bool both = true) {
    station.send(encode3(0x300, lin, kRateLsb, seq));
    if (both) station.send(encode3(0x301, ang, kRateLsb, seq));
    ++seq;
  }
};

TEST(MasterLink, BothHalvesMakeACommand) {
  Link l;
  Cartesian<double, 6> x;
  EXPECT_EQ(l.dev.read_rate(x), DeviceStatus::kStale);  // nothing yet
  const double lin[3] = {0.01, 0.02, -0.03}, ang[3] = {0.1, 0, -0.1};
  l.send(lin, ang);
  ASSERT_EQ(l.dev.read_rate(x), DeviceStatus::kOk);
  EXPECT_NEAR(x(0), 0.01, 1e-12);
  EXPECT_NEAR(x(2), -0.03, 1e-12);
  EXPECT_NEAR(x(5), -0.1, 1e-12);
  // Half a command changes nothing.
  const double lin2[3] = {0.5, 0.5, 0.5};
  l.send(lin2, ang, false);
  l.dev.read_rate(x);
  EXPECT_NEAR(x(0), 0.01, 1e-12);
  EXPECT_EQ(l.dev.commands(), 1u);
}

TEST(MasterLink, SilenceIsALostLink) {
  Link l;
  const double lin[3] = {0.01, 0, 0}, ang[3] = {0, 0, 0};
  l.send(lin, ang);
  Cartesian<double, 6> x;
  for (int k = 0; k < 20; ++k) EXPECT_EQ(l.dev.read_rate(x), DeviceStatus::kOk) << k;
  EXPECT_EQ(l.dev.read_rate(x), DeviceStatus::kFault);
  l.send(lin, ang);  // the station comes back
  EXPECT_EQ(l.dev.read_rate(x), DeviceStatus::kOk);
}

TEST(MasterLink, RepeatedSequenceIsNotANewCommand) {
  Link l;
  const double lin[3] = {0.01, 0, 0}, ang[3] = {0, 0, 0};
  l.send(lin, ang);
  Cartesian<double, 6> x;
  l.dev.read_rate(x);
  l.seq = 0;  // a stuck station repeating itself
  for (int k = 0; k < 25; ++k) {
    l.seq = 0;
    l.send(lin, ang);
    l.dev.read_rate(x);
  }
  EXPECT_EQ(l.dev.commands(), 1u);
  l.seq = 0;
  l.send(lin, ang);
  EXPECT_EQ(l.dev.read_rate(x), DeviceStatus::kFault);
}

TEST(MasterLink, ForceReflectionGoesBack) {
  Link l;
  Cartesian<double, 6> F = Cartesian<double, 6>::Zero();
  F << -4.44, 2.5, 0, 0, 0, 0;
  ASSERT_TRUE(l.dev.write_reflection(F));
  CanFrame f;
  ASSERT_TRUE(l.station.receive(f));
  EXPECT_EQ(f.identifier(), 0x302u);
  double v[3];
  std::uint8_t seq;
  ASSERT_TRUE(decode3(f, kForceLsb, v, seq));
  EXPECT_NEAR(v[0], -4.44, 1e-12);
  EXPECT_NEAR(v[1], 2.5, 1e-12);
}

// A NaN force (or rate) has no count: converting it to int16 was undefined behaviour (found by
// tests/fuzz/fuzz_master_link). It is sent as 0 and flagged; infinities clip.
TEST(MasterLink, NanIsSentAsZeroAndInfinityClips) {
  bool clipped = false;
  EXPECT_EQ(to_counts(std::nan(""), kForceLsb, clipped), 0);
  EXPECT_TRUE(clipped);
  const double v[3] = {std::nan(""), INFINITY, -INFINITY};
  double back[3];
  std::uint8_t seq;
  ASSERT_TRUE(decode3(encode3(0x302, v, kForceLsb, 1), kForceLsb, back, seq));
  EXPECT_EQ(back[0], 0.0);
  EXPECT_EQ(back[1], 32767 * kForceLsb);
  EXPECT_EQ(back[2], -32768 * kForceLsb);
}

}  // namespace
