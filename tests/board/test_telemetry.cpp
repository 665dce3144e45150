// Live telemetry (issue 16): the board's decimated tick records as UDP JSON from a non-real-time
// thread, read back here as PlotJuggler or the dashboard would.
#include "ntrfc/board/telemetry.hpp"

#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "lab_1p.hpp"

namespace {

using namespace ntrfc;
using json = nlohmann::json;

/// Every datagram that arrives on `rx` within `ms`, as JSON.
std::vector<json> drain(hal::UdpLink& rx, int ms) {
  std::vector<json> out;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  std::uint8_t buf[2048];
  while (std::chrono::steady_clock::now() < end) {
    const long n = rx.receive(buf, sizeof buf);
    if (n < 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    out.push_back(json::parse(std::string(reinterpret_cast<char*>(buf), static_cast<std::size_t>(n))));
  }
  return out;
}

TEST(Telemetry, TheBoardsRecordsArriveAsJsonWithTheSteadyForceAndTheSupervisorsState) {
  hal::UdpLink rx, unused;
  ASSERT_EQ(hal::open_loopback_pair(rx, unused), "");
  const int rcvbuf = 4 << 20;  // room for a second of records if this thread is starved (CI's two cores)
  if (::setsockopt(rx.fd(), SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf) != 0)
    ::setsockopt(rx.fd(), SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  test::Lab1P lab({"telemetry.address=\"127.0.0.1\"", "telemetry.port=" + std::to_string(rx.local_port()), "telemetry.rate=100"});
  board::TelemetrySender sender;
  ASSERT_EQ(board::start_telemetry(sender, lab.cfg), "");
  ASSERT_EQ(rx.set_peer("127.0.0.1", sender.local_port()), "");  // the sender's port is ephemeral
  board::BoardTelemetryPublisher<board::Board1P> pub(sender, lab.cfg);
  EXPECT_EQ(lab.cfg.telemetry_decimation(), 10);
  lab.board->set_telemetry(&pub);
  ASSERT_GE(lab.run_until(board::BoardPhase::kRunning, 2000), 0) << lab.board->fault_reason();
  // A receiver of its own, as PlotJuggler or the dashboard is, and the lab at ten times real time
  // (unpaced it makes 80 records a millisecond, which overflow any receiver's socket buffer).
  std::vector<json> got;
  std::atomic<bool> board_done{false};
  std::thread receiver([&] {
    while (!board_done.load()) {
      auto more = drain(rx, 5);
      got.insert(got.end(), more.begin(), more.end());
    }
    auto rest = drain(rx, 50);
    got.insert(got.end(), rest.begin(), rest.end());
  });
  for (int k = 0; k < 8000; ++k) {
    lab.tick();
    if (k % 10 == 9) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  lab.board->set_telemetry(nullptr);
  sender.stop();
  board_done = true;
  receiver.join();
  // Every record sent arrived, in order, one every 10 ticks, none dropped.
  ASSERT_EQ(got.size(), sender.sent());
  EXPECT_EQ(sender.dropped(), 0u);
  EXPECT_GE(got.size(), 800u);
  for (std::size_t i = 1; i < got.size(); ++i) ASSERT_EQ(got[i]["tick"].get<std::uint64_t>() - got[i - 1]["tick"].get<std::uint64_t>(), 10u);
  const json& last = got.back();
  EXPECT_NEAR(last["t"].get<double>(), last["tick"].get<double>() * 1e-3, 1e-9);
  // The plotted steady force is the board's, and its reference is xdot_C / K_F.
  const double expected = lab.scenario.op.rate_mps / lab.cfg.k_F[0];
  EXPECT_NEAR(last["F_ref"]["x"].get<double>(), expected, 1e-6);
  double mean = 0;  // the last 50 records: every 10th of the last 500 ticks
  for (std::size_t i = got.size() - 50; i < got.size(); ++i) mean += got[i]["F_M"]["x"].get<double>() / 50;
  EXPECT_NEAR(mean, lab.board->mean_F_M(500), 1e-3 * std::fabs(expected));
  EXPECT_NEAR(last["F_M"]["x"].get<double>(), expected, 0.01 * std::fabs(expected));
  EXPECT_NEAR(last["xdot_C"]["x"].get<double>(), 0.1, 1e-4);
  EXPECT_EQ(last["phase"], "running");
  EXPECT_EQ(last["supervisor"], "enabled");
  EXPECT_EQ(last["supervisor_code"], static_cast<int>(SupervisorState::kEnabled));
  EXPECT_EQ(last["stepped"], 1);
  EXPECT_NEAR(last["theta"]["0"].get<double>(), lab.station->plant().L_A(), 2e-3);
  const auto loads = config::bus_loads(lab.cfg);
  ASSERT_EQ(last["bus_load"].size(), loads.size());
  for (const auto& l : loads) EXPECT_NEAR(last["bus_load"][l.name].get<double>(), l.load, 1e-6);
  EXPECT_EQ(last["overruns"], 0);
}

// The loop's side never waits: with no one draining, the ring takes its capacity and every
// sample beyond is dropped and counted (the records carry the count).
TEST(Telemetry, AFullRingDropsAndCountsInsteadOfBlocking) {
  board::TelemetrySender sender;  // not started: nothing drains
  board::TelemetrySample s;
  int taken = 0;
  for (int i = 0; i < 1500; ++i) taken += sender.push(s) ? 1 : 0;
  EXPECT_EQ(taken, 1024);
  EXPECT_EQ(sender.dropped(), 476u);
  const json j = json::parse(board::telemetry_json(s, {}, sender.dropped()));
  EXPECT_EQ(j["dropped"], 476);
}

TEST(Telemetry, NonFiniteValuesAreNullAndTheObjectIsValidJson) {
  board::TelemetrySample s;
  s.cart = 6;
  s.joints = 7;
  s.F_M[2] = NAN;
  s.sigma_min = INFINITY;
  board::TelemetryContext c;
  c.k_F = {-0.02, -0.02, 0, 0, 0, 0};
  c.bus_loads = {{"arm0", 0.5}};
  s.xdot_C[0] = 0.1;
  const json j = json::parse(board::telemetry_json(s, c, 0));
  EXPECT_TRUE(j["F_M"]["z"].is_null());
  EXPECT_TRUE(j["sigma_min"].is_null());
  EXPECT_DOUBLE_EQ(j["F_ref"]["x"].get<double>(), -5.0);
  EXPECT_EQ(j["F_ref"]["z"], 0);  // K_F = 0: no reference
  EXPECT_EQ(j["F_M"].size(), 6u);
  EXPECT_EQ(j["theta"].size(), 7u);
  EXPECT_EQ(j["supervisor"], "disabled");
}

TEST(BoardConfig, TheTelemetryAddressIsChecked) {
  const auto bad = config::load_board_config(test::kBoardConfig1P, {"telemetry.address=\"localhost\""});
  ASSERT_FALSE(bad.ok);
  EXPECT_EQ(bad.error, "command line (--telemetry.address): telemetry.address: \"localhost\" is not a dotted IPv4 address");
  const auto off = config::load_board_config(test::kBoardConfig1P, {});
  ASSERT_TRUE(off.ok) << off.error;
  EXPECT_FALSE(off.config.telemetry_on());
  board::TelemetrySender sender;
  EXPECT_EQ(board::start_telemetry(sender, off.config), "");
  EXPECT_FALSE(sender.is_open());
}

}  // namespace
