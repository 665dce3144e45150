// The CANopen master against six emulated CiA 402 drives on the in-process bus.
#include "ntrfc/hal/canopen/cia402_master.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "ntrfc/hal/can/virtual_bus.hpp"
#include "ntrfc/sim/cia402_drive_emulator.hpp"

namespace {

using namespace ntrfc::hal;
using ntrfc::sim::Cia402DriveEmulator;
using Bus = VirtualCanBus<512, 8, 8>;
constexpr int kN = 6;

struct Rig {
  Bus bus;
  Bus::Endpoint master_ep;
  std::array<Bus::Endpoint, kN> drive_ep;
  std::vector<std::unique_ptr<Cia402DriveEmulator>> drives;
  ManualClock clock;  ///< 1 ms a tick
  std::unique_ptr<Cia402Master<kN>> master;

  Rig() {
    bus.attach(master_ep);
    std::array<Cia402DriveConfig, kN> cfg;
    for (int i = 0; i < kN; ++i) {
      bus.attach(drive_ep[static_cast<size_t>(i)]);
      drives.push_back(std::make_unique<Cia402DriveEmulator>(drive_ep[static_cast<size_t>(i)], static_cast<std::uint8_t>(i + 1)));
      drives.back()->set_position_counts(1000 * (i + 1));  // wherever the arm was left
      cfg[static_cast<size_t>(i)] = {static_cast<std::uint8_t>(i + 1), 100000.0};
    }
    master = std::make_unique<Cia402Master<kN>>(master_ep, cfg, Cia402MasterConfig{}, clock);
  }
  void tick() {
    master->poll();
    for (auto& d : drives) d->poll();
    clock.advance_ns(1000000);
  }
  int run_until(MasterPhase p, int max_ticks) {
    for (int k = 0; k < max_ticks; ++k) {
      tick();
      if (master->phase() == p || master->phase() == MasterPhase::kFault) return k;
    }
    return -1;
  }
  /// Bring-up, a few cycles so that TPDOs report the positions, then enable.
  void enable_all() {
    master->start();
    run_until(MasterPhase::kConfigured, 2000);
    for (int k = 0; k < 5; ++k) tick();
    master->enable();
    run_until(MasterPhase::kEnabled, 100);
    ASSERT_EQ(master->phase(), MasterPhase::kEnabled) << static_cast<int>(master->fault());
  }
};

TEST(Cia402Master, BringsUpConfiguresAndEnablesWithoutMoving) {
  Rig r;
  r.master->start();
  const int configured = r.run_until(MasterPhase::kConfigured, 2000);
  ASSERT_EQ(r.master->phase(), MasterPhase::kConfigured) << static_cast<int>(r.master->fault());
  EXPECT_GT(configured, 0);
  for (auto& d : r.drives) {
    EXPECT_EQ(d->nmt_state(), ntrfc::hal::cia301::NmtState::kOperational);
    EXPECT_EQ(d->object(0x6060, 0), 8u);  // CSP
    EXPECT_EQ(d->object(0x60C2, 1), 1u);  // 1 ms
    EXPECT_EQ(d->object(0x1600, 1), 0x60400010u);
    EXPECT_EQ(d->object(0x1A00, 2), 0x60640020u);
    EXPECT_EQ(d->object(0x1800, 2), 1u);  // every SYNC
    EXPECT_EQ(d->object(0x1400, 2), 1u);  // RPDO1 synchronous: the targets taken at the SYNC
    EXPECT_EQ(d->object(0x6061, 0), 8u);  // the mode read back
    EXPECT_EQ(d->object(0x1017, 0), 50u);
  }
  for (int k = 0; k < 5; ++k) r.tick();  // TPDOs report the actual positions
  ASSERT_TRUE(r.master->enable());
  r.run_until(MasterPhase::kEnabled, 100);
  ASSERT_EQ(r.master->phase(), MasterPhase::kEnabled) << static_cast<int>(r.master->fault());
  for (int i = 0; i < kN; ++i) {
    EXPECT_EQ(r.drives[static_cast<size_t>(i)]->state(), cia402::State::kOperationEnabled);
    EXPECT_EQ(r.drives[static_cast<size_t>(i)]->position_counts(), 1000 * (i + 1));  // enabling moved nothing
    EXPECT_NEAR(r.master->position_rad(i), 0.01 * (i + 1), 1e-12);
  }
}

TEST(Cia402Master, TargetsReachTheDrivesEverySync) {
  Rig r;
  r.enable_all();
  std::array<double, kN> targets{};
  for (int k = 0; k < 100; ++k) {
    for (int i = 0; i < kN; ++i) targets[static_cast<size_t>(i)] = 0.01 * (i + 1) + 1e-4 * k;
    r.master->set_targets(targets);
    r.tick();
  }
  r.tick();
  for (int i = 0; i < kN; ++i) {
    EXPECT_EQ(r.drives[static_cast<size_t>(i)]->position_counts(), static_cast<std::int32_t>(std::lround(targets[static_cast<size_t>(i)] * 1e5)));
    EXPECT_NEAR(r.master->position_rad(i), targets[static_cast<size_t>(i)], 1e-5);
  }
  EXPECT_EQ(r.master->phase(), MasterPhase::kEnabled);
}

TEST(Cia402Master, HeartbeatLossIsAFaultWithAQuickStop) {
  Rig r;
  r.enable_all();
  r.drives[3]->set_silent(true);
  const int k = r.run_until(MasterPhase::kFault, 1000);
  ASSERT_EQ(r.master->phase(), MasterPhase::kFault);
  EXPECT_EQ(r.master->fault(), MasterFault::kHeartbeatLost);
  EXPECT_EQ(r.master->fault_drive(), 3);
  EXPECT_LE(k, 200 + 50 + 2);  // timeout after the last heartbeat (50 ms producer)
  r.tick();
  EXPECT_EQ(r.drives[0]->state(), cia402::State::kQuickStopActive);
}

TEST(Cia402Master, EmcyIsAFault) {
  Rig r;
  r.enable_all();
  r.drives[1]->inject_fault(0x2310);  // over-current
  r.run_until(MasterPhase::kFault, 10);
  EXPECT_EQ(r.master->fault(), MasterFault::kEmcy);
  EXPECT_EQ(r.master->fault_drive(), 1);
  EXPECT_EQ(r.master->emcy_code(), 0x2310);
}

TEST(Cia402Master, SdoAbortAndMissingDrivesAreFaults) {
  Rig r;
  r.drives[4]->reject(0x60C2);
  r.master->start();
  r.run_until(MasterPhase::kConfigured, 2000);
  EXPECT_EQ(r.master->fault(), MasterFault::kSdoAbort);
  EXPECT_EQ(r.master->fault_drive(), 4);
  EXPECT_EQ(r.master->sdo_abort_code(), 0x06090030u);

  Rig quiet;
  quiet.drives.pop_back();  // drive 6 never answers
  quiet.master->start();
  quiet.run_until(MasterPhase::kConfigured, 2000);
  EXPECT_EQ(quiet.master->fault(), MasterFault::kBootUpTimeout);
}

// The reading minus the zero offset overflowed 32 bits near the encoder's limits (found by
// tests/fuzz/fuzz_canopen: undefined behaviour, and a position of the wrong sign).
TEST(Cia402Master, PositionNearTheEncoderLimitsDoesNotOverflow) {
  Bus bus;
  Bus::Endpoint master_ep, drive_ep;
  bus.attach(master_ep);
  bus.attach(drive_ep);
  const std::array<Cia402DriveConfig, 1> cfg{{{1, 1000.0, 1000}}};
  ManualClock clock;
  Cia402Master<1> m(master_ep, cfg, Cia402MasterConfig{}, clock);
  for (const std::int32_t p : {std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()}) {
    std::uint8_t d[6];
    cia301::put_le(d, 0x0027, 2);
    cia301::put_le(d + 2, static_cast<std::uint32_t>(p), 4);
    ASSERT_TRUE(drive_ep.send(CanFrame::standard(cia301::kTpdo1Base + 1, 6, d)));
    m.receive();
    EXPECT_EQ(m.position_rad(0), (static_cast<double>(p) - 1000.0) / 1000.0);
  }
}

}  // namespace
