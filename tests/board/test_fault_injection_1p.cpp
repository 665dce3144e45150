// Fault injection on the 1P board over CAN (ntrfc-board's runtime against host-sim's Station1P
// on the in-process bus), two campaigns with the invariants checked on every tick:
//   - the shared campaign (tests/support/fault_campaign.hpp): the HAL's fault decorators around
//     the board's own devices, the same list the 6-dof laboratory runs;
//   - the protocol faults: the devices on the other side of the bus misbehave (a drive falls
//     silent or sends EMCY, the sensor stops answering or freezes, the bus goes off, the station
//     falls silent), so the board's CANopen, ATI and master-link code must find them itself.
// The tables (fault, runs, violations, worst detection and stopping time, worst force) are
// printed and kept in docs/supervisor.md. NaN/Inf inputs cannot come over CAN (every field is an
// integer); the shared campaign injects them above the decoders, and tests/firmware/test_supervisor.cpp
// one by one.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "../support/fault_campaign.hpp"
#include "lab_1p.hpp"

namespace {

using namespace ntrfc;
using Lab = test::Lab1P;

struct Fault {
  const char* name;
  std::vector<std::string> overrides;
  std::function<void(Lab&)> inject;
  bool expect_stop;  ///< a fault (controlled stop) rather than holding
  bool bus_off = false;
  bool detectable_at_rest = true;
};

struct Row {
  int runs = 0, violations = 0, stopped = 0, undetected = 0;
  int worst_detect_ticks = 0, worst_stop_ticks = 0;
  double worst_force_N = 0;
  std::string first_violation;
};

Row campaign(const Fault& f, int runs, std::uint32_t seed) {
  Row row;
  std::mt19937 rng(seed);
  for (int run = 0; run < runs; ++run) {
    const bool in_contact = run % 2 == 1;
    // Free motion: 0.2-1.0 s after motion starts (approaching the wall); contact: 3-6 s.
    std::uniform_int_distribution<int> when(in_contact ? 3000 : 200, in_contact ? 6000 : 1000);
    const int inject_at = when(rng);
    Lab lab(f.overrides);
    for (int k = 0; k < 2000 && lab.board->phase() != board::BoardPhase::kRunning; ++k) lab.tick();
    ++row.runs;
    const double f_max = 1.1 * lab.cfg.contact_force_max;
    const double lo = lab.cfg.joints[0].min, hi = lab.cfg.joints[0].max;
    bool violated = false;
    auto violate = [&](const std::string& why) {
      if (!violated && row.first_violation.empty()) row.first_violation = std::string(f.name) + ": " + why;
      violated = true;
    };
    double theta_at_stop = NAN;
    std::uint64_t stop_tick = 0, stop_reached = 0;
    int command_zero_at = -1;
    for (int t = 0; t < inject_at + 1500; ++t) {
      if (t == inject_at) f.inject(lab);
      lab.tick();
      const double th = lab.board->last().theta_C(0);
      if (!std::isfinite(th) || th < lo - 1e-9 || th > hi + 1e-9) violate("theta_C " + std::to_string(th) + " outside the limits");
      const double force = std::fabs(lab.station->plant().contact_force());
      if (t >= inject_at) row.worst_force_N = std::max(row.worst_force_N, force);
      if (force >= f_max) violate("contact force " + std::to_string(force) + " N >= 1.1 x max");
      if (lab.board->stop_tick() && !stop_tick) {
        stop_tick = lab.board->stop_tick();
        theta_at_stop = th;
        row.worst_detect_ticks = std::max(row.worst_detect_ticks, t - inject_at + 1);
      }
      if (stop_tick) {
        const auto since = lab.board->ticks() - stop_tick;  // 0 on the tick of detection
        const bool enabled = lab.station->drive().operation_enabled();
        if (!enabled && !stop_reached) {
          stop_reached = lab.board->ticks();
          row.worst_stop_ticks = std::max(row.worst_stop_ticks, static_cast<int>(since) + 1);
        }
        if (!f.bus_off && since + 1 >= 2 && enabled) violate("the drive is enabled " + std::to_string(since + 1) + " periods after the stop");
        if (lab.board->last().theta_C(0) != theta_at_stop) violate("theta_C moved after the stop");
      }
      if (!f.expect_stop && t >= inject_at && command_zero_at < 0 && std::fabs(lab.board->xdot_C()) < 1e-12)
        command_zero_at = t - inject_at;
    }
    if (stop_tick) ++row.stopped;
    if (f.expect_stop && !stop_tick) ++row.undetected;
    if (!f.expect_stop) {
      if (stop_tick) violate("stopped where it should hold");
      const int allowed = lab.cfg.ticks(lab.cfg.master_timeout_ms) + lab.cfg.ticks(lab.cfg.hold_ramp_ms) + 3;
      if (command_zero_at < 0 || command_zero_at > allowed)
        violate("the command reached zero after " + std::to_string(command_zero_at) + " ticks (allowed " + std::to_string(allowed) + ")");
      row.worst_stop_ticks = std::max(row.worst_stop_ticks, command_zero_at);
    }
    if (violated) ++row.violations;
  }
  return row;
}

std::vector<Fault> faults() {
  return {
      {"servo heartbeat loss", {}, [](Lab& l) { l.station->drive_emulator().set_silent(true); }, true},
      {"servo EMCY", {}, [](Lab& l) { l.station->drive_emulator().inject_fault(0x2310); }, true},
      {"following error (stuck joint)", {}, [](Lab& l) { l.station->set_brake(true); }, true, false, false},
      {"F/T stale", {}, [](Lab& l) { l.station->ft_emulator().set_silent(true); }, true},
      {"F/T saturated", {}, [](Lab& l) { l.station->set_ft_offset_N(5000); }, true},
      {"F/T frozen", {}, [](Lab& l) { l.station->ft_emulator().set_frozen(true); }, true, false, false},
      {"CAN bus-off", {}, [](Lab& l) { l.buses[static_cast<std::size_t>(l.cfg.joint_bus(0))].set_state(hal::CanBusState::kBusOff); }, true, true},
      {"master link loss (holding)", {}, [](Lab& l) { l.station->set_master_silent(true); }, false},
  };
}

TEST(FaultInjection1P, ProtocolFaultsInFreeMotionAndInContactKeepTheInvariants) {
  std::printf("\n| fault | runs | violations | stopped | not detected | worst detection (ticks) | worst stop (periods) | worst force (N) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  int total_violations = 0;
  std::uint32_t seed = 2026;
  for (const Fault& f : faults()) {
    const Row r = campaign(f, 10, seed++);
    std::printf("| %s | %d | %d | %d | %d | %d | %d | %.2f |\n", f.name, r.runs, r.violations, r.stopped, r.undetected,
                r.worst_detect_ticks, r.worst_stop_ticks, r.worst_force_N);
    EXPECT_EQ(r.violations, 0) << r.first_violation;
    total_violations += r.violations;
    // A frozen sensor or a stuck joint is invisible while the arm rests in contact (nothing
    // changes that would not change anyway): detected only in free motion.
    if (!f.detectable_at_rest) {
      EXPECT_EQ(r.undetected, r.runs / 2) << f.name;
    } else {
      EXPECT_EQ(r.undetected, 0) << f.name;
    }
  }
  EXPECT_EQ(total_violations, 0);
}

// The shared campaign on this board: every device behind its decorator.
class Board1PCampaign final : public test::CampaignLab {
 public:
  explicit Board1PCampaign(bool protective_limit)
      : lab_(protective_limit ? std::vector<std::string>{"supervisor.contact_force_max=3.5"} : std::vector<std::string>{}, &f_) {
    for (int k = 0; k < 2000 && lab_.board->phase() != board::BoardPhase::kRunning; ++k) lab_.tick();
    EXPECT_EQ(lab_.board->phase(), board::BoardPhase::kRunning) << lab_.board->fault_reason();
  }
  void tick() override { lab_.tick(f_.overrun); }
  hal::FaultSwitches& faults() override { return f_; }
  int joints() const override { return 1; }
  double theta_C(int) const override { return lab_.board->last().theta_C(0); }
  double lower(int) const override { return lab_.cfg.joints[0].min; }
  double upper(int) const override { return lab_.cfg.joints[0].max; }
  double contact_force_N() const override { return std::fabs(lab_.station->plant().contact_force()); }
  double contact_force_max_N() const override { return lab_.cfg.contact_force_max; }
  bool stop_motion() const override { return lab_.board->supervisor().stop_motion(); }
  const char* stop_reason() const override { return to_string(lab_.board->supervisor().last_reason()); }
  std::uint64_t stop_tick() const override { return lab_.board->stop_tick(); }
  std::uint64_t ticks() const override { return lab_.board->ticks(); }
  bool amps_stopped() const override { return !lab_.station->drive().operation_enabled(); }
  double command_norm() const override { return std::fabs(lab_.board->runtime().last().in.xdot_C(0)); }
  void seize_joint() override { lab_.station->set_brake(true); }
  int hold_allowance_ticks() const override {
    return lab_.cfg.ticks(lab_.cfg.master_timeout_ms) + lab_.cfg.ticks(lab_.cfg.hold_ramp_ms) + 3;
  }

 private:
  hal::FaultSwitches f_;
  Lab lab_;
};

TEST(FaultInjection1P, TheSharedCampaignKeepsTheInvariants) {
  test::CampaignTiming timing;
  timing.free_from = 200;  // 0.2-1.0 s after motion starts (approaching the wall)
  timing.free_to = 1000;
  timing.contact_from = 3000;  // 3-6 s: in contact
  timing.contact_to = 6000;
  timing.watch_ticks = 1500;
  timing.seized_watch_ticks = 1500;
  timing.from_start_ticks = 4000;  // contact at 1.5 s; the 3.5 N limit is met about 1.5 s later
  std::vector<test::CampaignRow> rows;
  const int violations = test::run_campaign([](bool limit) { return std::make_unique<Board1PCampaign>(limit); }, timing, 10, 3030, &rows);
  EXPECT_EQ(violations, 0);
  const auto faults = test::campaign_faults();
  for (std::size_t i = 0; i < faults.size(); ++i) {
    // A frozen sensor, a seized joint and a speed glitch are invisible while the arm rests in
    // contact: found in every free-motion run and in none in contact.
    const bool motion_only = faults[i].expect_stop && !faults[i].detectable_in_contact;
    EXPECT_EQ(rows[i].undetected, motion_only ? rows[i].runs / 2 : 0) << faults[i].name;
  }
}

}  // namespace
