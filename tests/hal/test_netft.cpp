// ATI Net F/T RDT over UDP (issue 16): the wire format, the sequence tracker, and the sensor
// device against the emulator on real loopback UDP sockets (UdpLink): streaming, software bias,
// lost and out-of-order records, a status fault, silence, malformed and foreign datagrams.
#include <array>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "ntrfc/hal/ati/netft_rdt.hpp"
#include "ntrfc/hal/ati/netft_sensor.hpp"
#include "ntrfc/hal/net/udp.hpp"
#include "../support/udp_loopback.hpp"
#include "ntrfc/sim/netft_emulator.hpp"

using namespace ntrfc;
using namespace ntrfc::hal;

namespace {

// The byte layout as ATI's manual gives it: big-endian, the header 0x1234 first.
TEST(NetFtRdt, RequestAndRecordBytesAreBigEndian) {
  const auto q = netft::encode(netft::Request{netft::Command::kStartStreaming, 0x01020304});
  const std::array<std::uint8_t, 8> want_q = {0x12, 0x34, 0x00, 0x02, 0x01, 0x02, 0x03, 0x04};
  EXPECT_EQ(q, want_q);
  netft::Record r;
  r.rdt_sequence = 0x0A0B0C0D;
  r.ft_sequence = 7;
  r.status = 0x80000000u;
  r.counts = {1, -1, 256, -256, 0x7FFFFFFF, -2147483647 - 1};
  const auto b = netft::encode(r);
  EXPECT_EQ(b[0], 0x0A);
  EXPECT_EQ(b[3], 0x0D);
  EXPECT_EQ(b[8], 0x80);
  EXPECT_EQ(b[15], 0x01);                       // Fx = 1
  EXPECT_EQ(b[16], 0xFF);                       // Fy = -1
  EXPECT_EQ(b[19], 0xFF);
  EXPECT_EQ(b[22], 0x01);                       // Fz = 256
  netft::Record back;
  ASSERT_TRUE(netft::decode(b.data(), b.size(), back));
  EXPECT_EQ(back.rdt_sequence, r.rdt_sequence);
  EXPECT_EQ(back.status, r.status);
  EXPECT_EQ(back.counts, r.counts);
}

TEST(NetFtRdt, MalformedDatagramsAreRefused) {
  const auto q = netft::encode(netft::Request{netft::Command::kSetSoftwareBias, 0});
  netft::Request rq;
  EXPECT_TRUE(netft::decode(q.data(), 8, rq));
  EXPECT_FALSE(netft::decode(q.data(), 7, rq));  // short
  auto bad = q;
  bad[0] = 0x13;  // header
  EXPECT_FALSE(netft::decode(bad.data(), 8, rq));
  bad = q;
  bad[3] = 0x05;  // command 0x0005: not one the sensor takes here
  EXPECT_FALSE(netft::decode(bad.data(), 8, rq));
  const auto r = netft::encode(netft::Record{});
  netft::Record rr;
  EXPECT_FALSE(netft::decode(r.data(), 35, rr));
  std::array<std::uint8_t, 37> longer{};
  EXPECT_FALSE(netft::decode(longer.data(), longer.size(), rr));
}

TEST(NetFtRdt, TheTrackerCountsGapsAndDropsLateRecordsAcrossTheWrap) {
  netft::SequenceTracker t;
  EXPECT_EQ(t.take(0xFFFFFFFDu), netft::Arrival::kNext);
  EXPECT_EQ(t.take(0xFFFFFFFEu), netft::Arrival::kNext);
  EXPECT_EQ(t.take(1), netft::Arrival::kAfterGap);  // 0xFFFFFFFF and 0 lost across the wrap
  EXPECT_EQ(t.lost(), 2u);
  EXPECT_EQ(t.take(1), netft::Arrival::kLate);  // repeated
  EXPECT_EQ(t.take(0xFFFFFFFFu), netft::Arrival::kLate);  // one of the lost, late
  EXPECT_EQ(t.late(), 2u);
  EXPECT_EQ(t.take(2), netft::Arrival::kNext);
  EXPECT_EQ(t.lost(), 2u);
}

using Link = ntrfc::test::UdpLoopback;  // .board, .device (the sensor)

Cartesian<double, 6> wrench(double fx, double fy, double fz, double tx, double ty, double tz) {
  Cartesian<double, 6> w;
  w << fx, fy, fz, tx, ty, tz;
  return w;
}

// The device against the emulator over loopback UDP, tick by tick as the board runs it.
TEST(NetFtSensor, StreamsBiasesAndCountsLossOverLoopbackUdp) {
  Link net;
  const double cpf = 1000000, cpt = 1000000;  // the Net F/T's usual counts per N and per N m
  sim::NetFtEmulator emu(net.device, cpf, cpt);
  NetFtSensor<double> ft(net.board, cpf, cpt, 2);
  Cartesian<double, 6> F;
  EXPECT_EQ(ft.read_wrench(F), DeviceStatus::kStale);  // nothing yet
  ASSERT_EQ(ft.activate(), Result::kOk);
  auto period = [&] {  // the sensor's side of one control period, then the board's read
    emu.poll();
    emu.send();
    return ft.read_wrench(F);
  };
  emu.set_wrench(wrench(12.5, -3.25, 40, 0.5, -0.125, 1.0));
  ASSERT_EQ(period(), DeviceStatus::kOk);
  EXPECT_TRUE(emu.streaming());
  EXPECT_NEAR(F(0), 12.5, 1e-6);
  EXPECT_NEAR(F(1), -3.25, 1e-6);
  EXPECT_NEAR(F(2), 40, 1e-6);
  EXPECT_NEAR(F(5), 1.0, 1e-6);

  ft.tare();  // the sensor's software bias: it reads zero from its next record
  EXPECT_EQ(period(), DeviceStatus::kOk);
  EXPECT_NEAR(F.norm(), 0, 1e-12);
  emu.set_wrench(wrench(13.5, -3.25, 40, 0.5, -0.125, 1.0));
  EXPECT_EQ(period(), DeviceStatus::kOk);
  EXPECT_NEAR(F(0), 1.0, 1e-6);

  // Three records lost: counted; the next one is taken.
  emu.drop_next(3);
  for (int k = 0; k < 3; ++k) period();
  EXPECT_EQ(ft.lost(), 0u);
  EXPECT_EQ(period(), DeviceStatus::kOk);
  EXPECT_EQ(ft.lost(), 3u);

  // An old record again after a new one: late, dropped; the reading stays the newest.
  emu.set_wrench(wrench(20, 0, 0, 0, 0, 0));
  period();
  const Cartesian<double, 6> before = F;
  emu.set_wrench(wrench(25, 0, 0, 0, 0, 0));
  emu.repeat_previous_once();
  EXPECT_EQ(period(), DeviceStatus::kOk);
  EXPECT_EQ(ft.late(), 1u);
  EXPECT_NEAR(F(0) - before(0), 5.0, 1e-6);  // the new record, not the repeated old one

  // Silence: stale after stale_ticks periods without a new record.
  emu.set_silent(true);
  EXPECT_EQ(period(), DeviceStatus::kOk);
  EXPECT_EQ(period(), DeviceStatus::kOk);
  EXPECT_EQ(period(), DeviceStatus::kStale);
  emu.set_silent(false);
  EXPECT_EQ(period(), DeviceStatus::kOk);

  // A status word: a fault.
  emu.set_status(0x00010000);
  EXPECT_EQ(period(), DeviceStatus::kFault);
  emu.set_status(0);
  EXPECT_EQ(period(), DeviceStatus::kOk);

  // Stop: the emulator stops streaming.
  ft.deactivate();
  emu.poll();
  EXPECT_FALSE(emu.streaming());
  EXPECT_EQ(emu.bad_requests(), 0u);
}

// A datagram from anyone but the configured sensor is dropped before the decoder; a malformed one
// from the sensor is counted and changes nothing.
TEST(NetFtSensor, ForeignAndMalformedDatagramsNeverChangeTheReading) {
  Link net;
  sim::NetFtEmulator emu(net.device, 1e6, 1e6);
  NetFtSensor<double> ft(net.board, 1e6, 1e6, 2);
  ASSERT_EQ(ft.activate(), Result::kOk);
  emu.set_wrench(wrench(1, 2, 3, 0, 0, 0));
  emu.poll();
  emu.send();
  Cartesian<double, 6> F;
  ASSERT_EQ(ft.read_wrench(F), DeviceStatus::kOk);
  const Cartesian<double, 6> good = F;

  UdpLink intruder;
  ASSERT_EQ(intruder.open("127.0.0.1", 0, "127.0.0.1", net.board.local_port()), "");
  netft::Record forged;
  forged.rdt_sequence = 1000;
  forged.counts = {99000000, 0, 0, 0, 0, 0};
  const auto fb = netft::encode(forged);
  ASSERT_TRUE(intruder.send(fb.data(), fb.size()));
  const std::uint8_t junk[5] = {1, 2, 3, 4, 5};
  ASSERT_TRUE(net.device.send(junk, sizeof junk));  // from the sensor's own address, malformed
  Cartesian<double, 6> G;
  ft.read_wrench(G);
  EXPECT_EQ(G, good);
  EXPECT_EQ(net.board.foreign(), 1u);
  EXPECT_EQ(ft.malformed(), 1u);
  EXPECT_EQ(ft.lost(), 0u);
}

TEST(UdpLink, BadAddressesGetOneLine) {
  UdpLink u;
  EXPECT_EQ(u.open("localhost", 0, "127.0.0.1", 49152), "local address \"localhost\": not a dotted IPv4 address");
  EXPECT_EQ(u.open("127.0.0.1", 0, "10.0.0", 49152), "peer address \"10.0.0\": not a dotted IPv4 address");
  EXPECT_EQ(u.open("127.0.0.1", 0, "127.0.0.1", 0), "peer port: must be 1..65535");
  EXPECT_FALSE(u.is_open());
}

}  // namespace
