// The bus log leaves the real-time loop through a lock-free ring: every frame a device sends or
// receives is pushed by its LoggingCanBus, a thread writes them out; a full ring drops frames from
// the log (never from the bus) and counts them.
#include <atomic>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../support/temp_path.hpp"

#include "ntrfc/board/bus_logger.hpp"
#include "ntrfc/hal/can/log.hpp"
#include "ntrfc/hal/can/logging_bus.hpp"
#include "ntrfc/hal/can/virtual_bus.hpp"
#include "ntrfc/hal/spsc_ring.hpp"

namespace {

using namespace ntrfc;

TEST(SpscRing, FullDropsAndCountsAndOrderIsKept) {
  hal::SpscRing<int, 4> r;
  for (int i = 0; i < 6; ++i) r.push(i);
  EXPECT_EQ(r.dropped(), 2u);
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(r.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(r.pop(v));
}

TEST(SpscRing, AProducerAndAConsumerOnTwoThreadsLoseNothingThatFitted) {
  static hal::SpscRing<std::uint32_t, 1024> r;
  constexpr std::uint32_t kN = 200000;
  std::atomic<bool> done{false};
  std::vector<std::uint32_t> got;
  std::thread consumer([&] {
    std::uint32_t v;
    while (!done.load() || r.size() > 0)
      while (r.pop(v)) got.push_back(v);
  });
  std::uint32_t pushed = 0;
  for (std::uint32_t i = 0; i < kN; ++i) pushed += r.push(i) ? 1 : 0;
  done = true;
  consumer.join();
  EXPECT_EQ(got.size(), pushed);
  EXPECT_EQ(pushed + r.dropped(), kN);
  for (std::size_t i = 1; i < got.size(); ++i) ASSERT_LT(got[i - 1], got[i]) << "out of order at " << i;
}

TEST(BusLog, EveryFrameSentAndReceivedReachesTheFileFromTheWriterThread) {
  hal::VirtualCanBus<64, 4, 4> bus;
  hal::VirtualCanBus<64, 4, 4>::Endpoint board_ep, other_ep;
  bus.attach(board_ep);
  bus.attach(other_ep);
  static hal::FrameLog log;
  hal::ManualClock clock;
  clock.set_ns(1797429554925667000ULL);
  hal::LoggingCanBus logged(board_ep, log, clock);
  const std::string path = ntrfc::test::temp_path("ntrfc_bus_log.candump");
  board::BusLogger writer(log);
  ASSERT_EQ(writer.open("", path, {"can0"}), "");
  writer.start();
  const std::uint8_t d[2] = {0x82, 0x00};
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(logged.send(hal::CanFrame::standard(0x000, 2, d)));
    other_ep.send(hal::CanFrame::standard(0x701, 1, d + 1));
    hal::CanFrame f;
    ASSERT_TRUE(logged.receive(f));
  }
  writer.stop();
  EXPECT_EQ(writer.written(), 200u);
  EXPECT_EQ(log.dropped(), 0u);
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 200u);
  EXPECT_EQ(lines[0], "(1797429554.925667) can0 000#8200");
  EXPECT_NE(lines[1].find("can0 701#00"), std::string::npos) << lines[1];
}

}  // namespace
