#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "../support/temp_path.hpp"

#include "ntrfc/hal/can/log.hpp"
#include "ntrfc/hal/can/virtual_bus.hpp"

namespace {

using namespace ntrfc::hal;

CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (auto b : bytes) f.data[i++] = b;
  return f;
}

TEST(VirtualCanBus, DeliversToEveryOtherEndpointWithTheBusTime) {
  VirtualCanBus<8> bus;
  VirtualCanBus<8>::Endpoint a, b, c;
  ASSERT_TRUE(bus.attach(a) && bus.attach(b) && bus.attach(c));
  bus.set_time_ns(1234);
  ASSERT_TRUE(a.send(frame(0x181, {1, 2, 3})));
  CanFrame got;
  EXPECT_FALSE(a.receive(got));  // not to itself
  ASSERT_TRUE(b.receive(got));
  EXPECT_EQ(got, frame(0x181, {1, 2, 3}));
  EXPECT_EQ(got.timestamp_ns, 1234u);
  ASSERT_TRUE(c.receive(got));
  EXPECT_FALSE(c.receive(got));
}

TEST(VirtualCanBus, FiltersAsCanRawFilter) {
  VirtualCanBus<8> bus;
  VirtualCanBus<8>::Endpoint a, b;
  bus.attach(a);
  bus.attach(b);
  const CanFilter tpdo1{0x180, 0x780};  // 0x180..0x1FF
  ASSERT_TRUE(b.set_filters(&tpdo1, 1));
  a.send(frame(0x181, {}));
  a.send(frame(0x201, {}));
  a.send(frame(0x1FF, {}));
  CanFrame got;
  ASSERT_TRUE(b.receive(got));
  EXPECT_EQ(got.identifier(), 0x181u);
  ASSERT_TRUE(b.receive(got));
  EXPECT_EQ(got.identifier(), 0x1FFu);
  EXPECT_FALSE(b.receive(got));
}

TEST(VirtualCanBus, FullQueueDropsAndCounts) {
  VirtualCanBus<4> bus;
  VirtualCanBus<4>::Endpoint a, b;
  bus.attach(a);
  bus.attach(b);
  for (int i = 0; i < 6; ++i) a.send(frame(0x100 + static_cast<std::uint32_t>(i), {}));
  EXPECT_EQ(b.pending(), 4u);
  EXPECT_EQ(b.dropped(), 2u);
  CanFrame got;
  b.receive(got);
  EXPECT_EQ(got.identifier(), 0x100u);  // oldest first
}

TEST(VirtualCanBus, BusOffRefusesToSend) {
  VirtualCanBus<4> bus;
  VirtualCanBus<4>::Endpoint a, b;
  bus.attach(a);
  bus.attach(b);
  bus.set_state(CanBusState::kBusOff);
  EXPECT_FALSE(a.send(frame(0x80, {})));
  EXPECT_EQ(a.state(), CanBusState::kBusOff);
  EXPECT_EQ(b.pending(), 0u);
}

struct Golden {
  const char* line;
  std::uint32_t id;
  std::uint8_t len;
  std::uint8_t d0;
};

TEST(Candump, GoldenLinesRoundTrip) {
  // Lines as can-utils' candump -l writes them (lib.c: "%03X#" standard, "%08X#" extended and
  // error frames, "R" for remote frames, the timestamp as "(%010lu.%06lu)").
  const Golden golden[] = {
      {"(1436509052.249713) vcan0 123#DEADBEEF", 0x123, 4, 0xDE},
      {"(0000000001.000000) can0 12345678#00", 0x12345678 | CanFrame::kExtendedFlag, 1, 0x00},
      {"(0000000002.500000) can0 080#", 0x080, 0, 0},
      {"(0000000003.000001) can0 701#R", 0x701 | CanFrame::kRtrFlag, 0, 0},
      {"(0000000004.000000) can0 20000080#0000000000000000", 0x20000080, 8, 0},
  };
  for (const Golden& g : golden) {
    CanFrame f;
    std::string iface, err;
    ASSERT_TRUE(parse_candump(g.line, f, iface, err)) << g.line << ": " << err;
    EXPECT_EQ(f.id, g.id) << g.line;
    EXPECT_EQ(f.len, g.len) << g.line;
    EXPECT_EQ(f.data[0], g.d0) << g.line;
    EXPECT_EQ(format_candump(f, iface), g.line);
  }
}

TEST(Candump, BadLinesSayWhy) {
  const std::pair<const char*, const char*> bad[] = {
      {"123#00", "expected '(seconds.micro) interface id#data'"},
      {"(1.0) can0 1234#00", "must have 3 (standard) or 8 (extended) hex digits"},
      {"(1.0) can0 800#00", "standard identifier above 0x7FF"},
      {"(1.0) can0 123#0", "pairs of hex digits"},
      {"(1.0) can0 123#000102030405060708", "0 to 8 bytes"},
      {"(1.0) can0 12G#00", "is not hexadecimal"},
      {"(1.0) can0 12300", "has no '#'"},
      {"(1.0) can0 123#00 extra", "unexpected text after the frame"},
      // The time wrapped around 2^64 ns without a word (found by tests/fuzz/fuzz_candump).
      {"(1436509650905.249713) can0 123#00", "timestamp out of range"},  // a millisecond epoch
      {"(1.1000000) can0 123#00", "timestamp out of range"},
      // An error frame with the EFF or RTR flag, which format_candump cannot write back (fuzz_candump).
      {"(1.0) can0 FA7E1400#00", "error frame identifier above 0x3FFFFFFF"},
  };
  for (const auto& [line, why] : bad) {
    CanFrame f;
    std::string iface, err;
    EXPECT_FALSE(parse_candump(line, f, iface, err)) << line;
    EXPECT_NE(err.find(why), std::string::npos) << line << " -> " << err;
  }
}

TEST(Candump, FileErrorsNameTheLine) {
  const std::string path = ntrfc::test::temp_path("bus.log");
  std::ofstream(path) << "(0000000001.000000) can0 080#\n\n(0000000001.001000) can0 zzz#00\n";
  std::vector<CanFrame> frames;
  std::string err;
  EXPECT_FALSE(read_candump_file(path, frames, err));
  EXPECT_EQ(err, path + ": line 3: identifier 'zzz' is not hexadecimal");
}

TEST(Pcap, GoldenBytesAndRoundTrip) {
  const std::string path = ntrfc::test::temp_path("bus.pcap");
  CanFrame a = frame(0x601, {0x2F, 0x60, 0x60, 0x00, 0x08, 0, 0, 0});
  a.timestamp_ns = 1'000'000'250'000ull;  // 1000.000250 s
  CanFrame b = frame(0x1ABCDE | CanFrame::kExtendedFlag, {0x11});
  b.timestamp_ns = 1'000'001'000'000ull;
  {
    PcapWriter w;
    ASSERT_EQ(w.open(path), "");
    ASSERT_TRUE(w.write(a));
    ASSERT_TRUE(w.write(b));
  }
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(bytes.size(), 24u + 2 * (16u + 16u));
  // Global header (little-endian host): magic d4 c3 b2 a1, v2.4, link type 227.
  EXPECT_EQ(bytes[0], 0xD4);
  EXPECT_EQ(bytes[3], 0xA1);
  EXPECT_EQ(bytes[4], 2);
  EXPECT_EQ(bytes[6], 4);
  EXPECT_EQ(bytes[20], 227);
  // First record: ts 1000 s 250 us, 16 bytes, CAN id big-endian 00 00 06 01, len 8, data.
  EXPECT_EQ(bytes[24], 0xE8);  // 1000 = 0x3E8
  EXPECT_EQ(bytes[25], 0x03);
  EXPECT_EQ(bytes[28], 250);
  EXPECT_EQ(bytes[32], 16);
  const unsigned char id_be[4] = {0x00, 0x00, 0x06, 0x01};
  for (int i = 0; i < 4; ++i) EXPECT_EQ(bytes[40 + static_cast<size_t>(i)], id_be[i]);
  EXPECT_EQ(bytes[44], 8);
  EXPECT_EQ(bytes[48], 0x2F);
  // Second record's identifier carries the extended flag in its top bit.
  EXPECT_EQ(bytes[72], 0x80);
  std::vector<CanFrame> back;
  std::string err;
  ASSERT_TRUE(read_pcap(path, back, err)) << err;
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0], a);
  EXPECT_EQ(back[0].timestamp_ns, a.timestamp_ns);
  EXPECT_EQ(back[1], b);
  EXPECT_TRUE(back[1].extended());
}

TEST(Pcap, RefusesOtherFiles) {
  const std::string path = ntrfc::test::temp_path("not.pcap");
  std::ofstream(path) << "this is not a capture at all";
  std::vector<CanFrame> frames;
  std::string err;
  EXPECT_FALSE(read_pcap(path, frames, err));
  EXPECT_NE(err.find("not a pcap file"), std::string::npos) << err;
}

}  // namespace
