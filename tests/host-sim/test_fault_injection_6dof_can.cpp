// Fault injection on the 6-dof board over CAN (issue 13): ntrfc-board's BoardArm against
// Station6 on three in-process buses (merlin_3bus.toml: drives 1-3 on can0, 4-6 on can1, the F/T
// sensor and the station on can2), in the corner scenario, at seeded random times in free motion
// and in contact, with the shared campaign's invariants checked on every tick:
//   - the shared campaign (tests/support/fault_campaign.hpp): the HAL's fault decorators around
//     the board's own devices, the list the 1P board and the in-process laboratory run;
//   - the protocol faults: the devices on the other side of the buses misbehave (a drive falls
//     silent or sends EMCY, a bus goes off or is cut, the sensor stops answering or freezes, the
//     station falls silent or presses its emergency stop), so the board's CANopen, ATI and
//     master-link code must find them itself; a fault on one bus stops the drives on every bus.
// And at bring-up: an SDO abort of one drive refuses the start, naming the node.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/fault_campaign.hpp"
#include "ntrfc/sim/can_lab_6dof.hpp"
#include "ntrfc/sim/scenario_6dof.hpp"

namespace {

using namespace ntrfc;
using namespace ntrfc::sim;

Scenario6 corner(const std::vector<std::string>& overrides) {
  const Scenario6Load l = load_scenario_6dof(std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/6dof_corner.toml", overrides);
  EXPECT_TRUE(l.ok) << l.error;
  return l.scenario;
}

config::BoardConfig three_buses() {
  const auto l = config::load_board_config(std::string(NTRFC_SOURCE_DIR) + "/board/merlin-linux/config/merlin_3bus.toml");
  EXPECT_TRUE(l.ok) << l.error;
  return l.config;
}

class CanLab6Campaign final : public test::CampaignLab {
 public:
  explicit CanLab6Campaign(bool protective_limit)
      : s_(corner(protective_limit ? std::vector<std::string>{"supervisor.contact_force_max_N=60"} : std::vector<std::string>{})),
        lab_(s_, three_buses(), &f_) {
    EXPECT_EQ(lab_.error(), "");
  }
  void tick() override { lab_.tick(); }
  hal::FaultSwitches& faults() override { return f_; }
  int joints() const override { return 6; }
  double theta_C(int j) const override { return lab_.last().theta_C(j); }
  double lower(int j) const override { return lab_.config().joints[static_cast<std::size_t>(j)].min; }
  double upper(int j) const override { return lab_.config().joints[static_cast<std::size_t>(j)].max; }
  double contact_force_N() const override { return lab().plant().contact_force_B().norm(); }
  double contact_force_max_N() const override { return s_.contact_force_max_N; }
  bool stop_motion() const override { return lab_.supervisor().stop_motion(); }
  const char* stop_reason() const override { return to_string(lab_.supervisor().last_reason()); }
  std::uint64_t stop_tick() const override { return lab_.stop_tick(); }
  std::uint64_t ticks() const override { return lab_.ticks(); }
  /// Every drive the board can still reach (its bus neither off nor cut) has left operation
  /// enabled: the quick stop arrived on every bus.
  bool amps_stopped() const override {
    for (int j = 0; j < 6; ++j) {
      const int b = lab_.config().joint_bus(j);
      if (unreachable_[static_cast<std::size_t>(b)]) continue;
      if (lab().station().drive(j).operation_enabled()) return false;
    }
    return true;
  }
  double command_norm() const override { return lab_.xdot_C().norm(); }
  void seize_joint() override { lab().plant().set_brake(1, true); }
  int hold_allowance_ticks() const override {
    // The master link's timeout and the ramp, as in-process, and the station's period (2 ticks at
    // 500 Hz) the last command may be older through CAN.
    return lab_.config().ticks(lab_.config().master_timeout_ms) + lab_.config().ticks(lab_.config().hold_ramp_ms) + 3 + 2;
  }

  CanLab6& lab() const { return const_cast<CanLab6&>(lab_); }
  /// Bus `b` can no longer carry the quick stop to its drives (bus-off, cut).
  void unreachable(int b) { unreachable_[static_cast<std::size_t>(b)] = true; }

 private:
  Scenario6 s_;
  hal::FaultSwitches f_;
  CanLab6 lab_;
  std::array<bool, board::kMaxBuses> unreachable_{};
};

test::CampaignTiming corner_timing() {
  test::CampaignTiming t;
  t.free_from = 800;  // 0.8-2.8 s: flying to the corner
  t.free_to = 2800;
  t.contact_from = 5000;  // 5-9 s: against the three faces
  t.contact_to = 9000;
  t.watch_ticks = 800;
  t.seized_watch_ticks = 2500;
  t.from_start_ticks = 9000;
  return t;
}

test::LabFactory factory() {
  return [](bool limit) { return std::make_unique<CanLab6Campaign>(limit); };
}

CanLab6Campaign& as_can(test::CampaignLab& l) { return static_cast<CanLab6Campaign&>(l); }

}  // namespace

TEST(FaultInjection6DofCan, TheSharedCampaignKeepsTheInvariants) {
  const int violations = test::run_campaign(factory(), corner_timing(), 4, 3030);
  EXPECT_EQ(violations, 0);
}

TEST(FaultInjection6DofCan, ProtocolFaultsOnOneBusStopTheDrivesOnEveryBus) {
  using test::CampaignFault;
  using test::CampaignLab;
  const std::vector<CampaignFault> faults = {
      {"drive 3 heartbeat loss (can0)", [](CampaignLab& l) { as_can(l).lab().station().drive(2).set_silent(true); }},
      {"drive 5 EMCY (can1)", [](CampaignLab& l) { as_can(l).lab().station().drive(4).inject_fault(0x2310); }},
      {"can1 bus-off",
       [](CampaignLab& l) {
         as_can(l).unreachable(1);
         as_can(l).lab().bus(1).set_state(hal::CanBusState::kBusOff);
       }},
      {"can0 cut (silent)",
       [](CampaignLab& l) {
         as_can(l).unreachable(0);
         as_can(l).lab().bus(0).set_cut(true);
       }},
      {"F/T stale (can2)", [](CampaignLab& l) { as_can(l).lab().station().ft_emulator().set_silent(true); }},
      {"F/T frozen (can2)", [](CampaignLab& l) { as_can(l).lab().station().ft_emulator().set_frozen(true); }, true, true, false},
      {"station emergency stop", [](CampaignLab& l) { as_can(l).lab().station().set_estop(true); }},
      {"station CONTROL silent", [](CampaignLab& l) { as_can(l).lab().station().set_control_silent(true); }},
      {"following error (seized joint 2)", [](CampaignLab& l) { l.seize_joint(); }, true, true, false, false, true},
      {"master link silent (holding)", [](CampaignLab& l) { as_can(l).lab().station().set_master_silent(true); }, false},
  };
  std::vector<test::CampaignRow> rows;
  const int violations = test::run_campaign(factory(), corner_timing(), 6, 4040, &rows, &faults);
  EXPECT_EQ(violations, 0);
  ASSERT_EQ(rows.size(), faults.size());
  for (std::size_t i = 0; i < faults.size(); ++i) {
    if (!faults[i].expect_stop) continue;
    // Every run stopped (a frozen sensor is invisible at rest in contact: free motion only).
    const int detectable_runs = faults[i].detectable_in_contact ? rows[i].runs : rows[i].runs / 2;
    EXPECT_GE(rows[i].stopped, detectable_runs) << faults[i].name;
  }
}

// One drive's fault on can0: the quick stop reaches the drives on can1 in the same tick's frames.
TEST(FaultInjection6DofCan, AFaultOnOneBusQuickStopsEveryBus) {
  CanLab6 lab(corner({}), three_buses());
  ASSERT_EQ(lab.error(), "");
  for (int t = 0; t < 1500; ++t) lab.tick();
  for (int j = 0; j < 6; ++j) ASSERT_TRUE(lab.station().drive(j).operation_enabled()) << j;
  lab.station().drive(0).inject_fault(0x2310);  // node 1, on can0
  int stopped_at = -1;
  for (int t = 0; t < 20 && stopped_at < 0; ++t) {
    lab.tick();
    bool all = true;
    for (int j = 3; j < 6; ++j) all = all && lab.station().drive(j).state() == hal::cia402::State::kQuickStopActive;
    if (all) stopped_at = t;
  }
  EXPECT_GE(stopped_at, 0) << "the drives on can1 were not quick-stopped";
  EXPECT_LE(stopped_at, 2);
  EXPECT_TRUE(lab.supervisor().stop_motion());
  EXPECT_NE(std::string(to_string(lab.supervisor().last_reason())).find("servo"), std::string::npos) << to_string(lab.supervisor().last_reason());
}

// Bring-up: one drive refuses a configuration write (SDO abort); the board does not start and
// says which node and object.
TEST(FaultInjection6DofCan, AnSdoAbortAtBringUpRefusesTheStartNamingTheNode) {
  // CanLab6 brings the board up in its constructor: the drive must refuse before. Station6's drives
  // exist from its construction, so the refusal is set through a scenario-independent hook: the
  // layout's node 4 (drive 4 on can1) rejects 0x60C2 (the interpolation period).
  const Scenario6 s = corner({});
  config::BoardConfig lay = three_buses();
  CanLab6 probe(s, lay);  // the healthy start, for comparison
  EXPECT_EQ(probe.error(), "");
  CanLab6::RejectAtBringUp reject{4, 0x60C2};
  CanLab6 lab(s, lay, nullptr, &reject);
  EXPECT_NE(lab.error().find("node 4"), std::string::npos) << lab.error();
  EXPECT_EQ(lab.board().phase(), board::BoardPhase::kFault);
  EXPECT_FALSE(lab.station().started());  // no motion at all
}
