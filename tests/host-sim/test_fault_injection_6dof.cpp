// Fault injection on the 6-dof laboratory (issue 7): every fault the simulated board can meet,
// injected at seeded random times in free motion and in contact (the corner scenario), with the
// invariants checked on every tick:
//   - theta_C finite and within the joint limits;
//   - the contact force (MuJoCo's, on the peg) below 1.1 x supervisor.contact_force_max_N;
//   - the quick stop reaches the amplifiers within two control periods of detection;
//   - no motion after the stop: theta_C and the amplifiers' target constant until reset;
//   - a master that falls silent (or a bus that goes error-passive) makes the command reach zero
//     within the timeout and the ramp, and the arm holds (no stop).
// The table (fault, runs, violations, worst detection and stop, worst force) is printed and kept
// in docs/supervisor.md. After the campaign, a reset is refused while the cause is present and
// accepted once it is gone, and motion resumes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "ntrfc/sim/lab_6dof.hpp"
#include "ntrfc/sim/scenario_6dof.hpp"

namespace {

using namespace ntrfc;
using namespace ntrfc::sim;
using Lab = Lab6<double>;

Scenario6 corner(const std::vector<std::string>& overrides) {
  const Scenario6Load l = load_scenario_6dof(std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/6dof_corner.toml", overrides);
  EXPECT_TRUE(l.ok) << l.error;
  return l.scenario;
}

struct Fault {
  const char* name;
  std::vector<std::string> overrides;
  std::function<void(SimFaults6&)> inject;
  bool expect_stop;                 ///< a fault (controlled stop) rather than holding
  bool detectable_in_free = true;   ///< e.g. the contact-force limit needs a contact
  bool detectable_in_contact = true;  ///< e.g. a frozen sensor or a seized joint needs motion
  bool from_start = false;          ///< a limit set by configuration: watched from the start, it trips at contact
  int after_ticks = 800;            ///< watched this long after the injection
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
    // Free motion: 0.8-2.8 s (flying to the corner); contact: 5-9 s (against all three faces).
    std::uniform_int_distribution<int> when(in_contact ? 5000 : 800, in_contact ? 9000 : 2800);
    const int inject_at = f.from_start ? 0 : when(rng);
    const int end = f.from_start ? 9000 : inject_at + f.after_ticks;
    int first_over = -1;  // the first tick the contact force exceeds the configured maximum
    const Scenario6 s = corner(f.overrides);
    Lab lab(s);
    EXPECT_EQ(lab.error(), "");
    ++row.runs;
    const double f_max = 1.1 * s.contact_force_max_N;
    bool violated = false;
    auto violate = [&](const std::string& why) {
      if (!violated && row.first_violation.empty()) row.first_violation = std::string(f.name) + ": " + why;
      violated = true;
    };
    const SerialChainConfig<double, 6> kin = lab_kinematics(s);
    Q6 theta_at_stop = Q6::Zero(), target_at_stop = Q6::Zero();
    int command_zero_at = -1;
    for (int t = 0; t < end; ++t) {
      if (t == inject_at) f.inject(lab.faults);
      lab.tick();
      const Q6 th = lab.last().theta_C;
      for (int j = 0; j < 6; ++j) {
        const auto& jm = kin.chain.joints[static_cast<size_t>(j)];
        if (!std::isfinite(th(j)) || th(j) < jm.lower - 1e-9 || th(j) > jm.upper + 1e-9)
          violate("theta_C(" + std::to_string(j) + ") = " + std::to_string(th(j)) + " outside the limits");
      }
      const double force = lab.plant().contact_force_B().norm();
      if (t >= inject_at) row.worst_force_N = std::max(row.worst_force_N, force);
      if (first_over < 0 && force > s.contact_force_max_N) first_over = t;
      if (force >= f_max) violate("contact force " + std::to_string(force) + " N >= 1.1 x max at tick " + std::to_string(t));
      if (t < inject_at && lab.supervisor().stop_motion())
        violate(std::string("stopped before the injection: ") + to_string(lab.supervisor().last_reason()));
      const std::uint64_t stop = lab.stop_tick();
      if (stop && t >= inject_at) {
        const std::uint64_t since = lab.ticks() - stop;  // 0 on the tick of detection
        if (since == 0) {
          theta_at_stop = th;
          target_at_stop = lab.plant().amps().target;
          row.worst_detect_ticks = std::max(row.worst_detect_ticks, t - (f.from_start ? std::max(first_over, 0) : inject_at) + 1);
          // The quick stop is sent on the tick of detection: the amps hold from the next SYNC.
          row.worst_stop_ticks = std::max(row.worst_stop_ticks, lab.plant().amps().quick_stopped ? 1 : 2);
        }
        if (since + 1 >= 2 && !lab.plant().amps().quick_stopped) violate("the amps are not stopped 2 periods after detection");
        if (th != theta_at_stop) violate("theta_C moved after the stop");
        if (lab.plant().amps().target != target_at_stop) violate("the amps' target moved after the stop");
      }
      if (!f.expect_stop && t >= inject_at && command_zero_at < 0 && lab.xdot_C().norm() < 1e-12) command_zero_at = t - inject_at;
    }
    const bool detectable = f.from_start || (in_contact ? f.detectable_in_contact : f.detectable_in_free);
    if (lab.stop_tick()) ++row.stopped;
    if (f.expect_stop && !lab.stop_tick()) {
      ++row.undetected;
      if (detectable) violate(std::string("not detected (") + (in_contact ? "contact" : "free motion") + ")");
    }
    if (!f.expect_stop) {
      if (lab.stop_tick()) violate(std::string("stopped where it should hold: ") + to_string(lab.supervisor().last_reason()));
      const int allowed = static_cast<int>(std::lround((s.master_timeout_ms + s.hold_ramp_ms) * s.control_rate_hz * 1e-3)) + 3;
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
      {"servo heartbeat loss", {}, [](SimFaults6& x) { x.servo_heartbeat_lost = true; }, true},
      {"servo EMCY", {}, [](SimFaults6& x) { x.servo_emcy = true; }, true},
      {"servo bus-off", {}, [](SimFaults6& x) { x.servo_bus_off = true; }, true},
      // Joint 2 turns at 0.003-0.012 rad/s in the approach: 0.5 deg of following error takes up to 2 s.
      {"following error (seized joint 2)", {}, [](SimFaults6& x) { x.brake_joint = 1; }, true, true, false, false, 2500},
      {"F/T stale", {}, [](SimFaults6& x) { x.ft_silent = true; }, true},
      {"F/T saturated", {}, [](SimFaults6& x) { x.ft_offset_N = 5000; }, true},
      {"F/T frozen", {}, [](SimFaults6& x) { x.ft_frozen = true; }, true, true, false},
      {"F/T NaN", {}, [](SimFaults6& x) { x.ft_nan = true; }, true},
      {"deadline overruns", {}, [](SimFaults6& x) { x.overrun = true; }, true},
      {"emergency stop", {}, [](SimFaults6& x) { x.estop = true; }, true},
      {"contact force limit (60 N, met at contact)", {"supervisor.contact_force_max_N=60"}, [](SimFaults6&) {}, true, true, true, true},
      {"servo unexpected CiA 402 state", {}, [](SimFaults6& x) { x.servo_unexpected_state = true; }, true},
      {"encoder glitch: joint 5 beyond its limit", {}, [](SimFaults6& x) { x.encoder_offset_rad = 2.0; }, true},
      {"encoder glitch: joint 1 speed x 1000", {}, [](SimFaults6& x) { x.velocity_gain = 1000; }, true, true, false},
      {"master link loss (holding)", {}, [](SimFaults6& x) { x.master_silent = true; }, false},
      {"CAN error-passive (holding)", {}, [](SimFaults6& x) { x.can_error_passive = true; }, false},
  };
}

TEST(FaultInjection6Dof, EveryFaultInFreeMotionAndInContactKeepsTheInvariants) {
  std::printf("\n| fault | runs | violations | stopped | not detected | worst detection (ticks) | worst stop (periods) | worst force (N) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  int total = 0;
  std::uint32_t seed = 2027;
  for (const Fault& f : faults()) {
    const Row r = campaign(f, 10, seed++);
    std::printf("| %s | %d | %d | %d | %d | %d | %d | %.1f |\n", f.name, r.runs, r.violations, r.stopped, r.undetected,
                r.worst_detect_ticks, r.worst_stop_ticks, r.worst_force_N);
    EXPECT_EQ(r.violations, 0) << r.first_violation;
    if (r.violations) std::printf("  first violation: %s\n", r.first_violation.c_str());
    total += r.violations;
  }
  EXPECT_EQ(total, 0);
}

// Leaving a fault takes an explicit reset, refused while the cause is present, then a new
// enable; motion resumes from where the arm stands, without a jump.
TEST(FaultInjection6Dof, ResetIsRefusedWhileTheCauseIsPresentThenMotionResumes) {
  Lab lab(corner({}));
  ASSERT_EQ(lab.error(), "");
  for (int t = 0; t < 1500; ++t) lab.tick();  // flying towards the corner
  lab.faults.ft_silent = true;
  for (int t = 0; t < 50; ++t) lab.tick();
  ASSERT_EQ(lab.supervisor().state(), SupervisorState::kFault);
  EXPECT_EQ(lab.supervisor().last_reason(), StopReason::kFtStale);
  for (int t = 0; t < 500; ++t) lab.tick();  // a fault never clears by itself
  EXPECT_EQ(lab.supervisor().state(), SupervisorState::kFault);
  EXPECT_FALSE(lab.reset_and_enable()) << "reset accepted while the sensor is still silent";
  lab.faults.ft_silent = false;
  lab.tick();  // the supervisor sees the sensor again
  const Q6 before = lab.last().theta_C;
  ASSERT_TRUE(lab.reset_and_enable());
  EXPECT_EQ(lab.supervisor().state(), SupervisorState::kEnabled);
  lab.tick();
  EXPECT_LT((lab.last().theta_C - before).cwiseAbs().maxCoeff(), 1e-3) << "a jump at re-enable";
  const Vec3<double> tip = lab.plant().peg_tip_B();
  for (int t = 0; t < 1000; ++t) lab.tick();
  EXPECT_GT((lab.plant().peg_tip_B() - tip).norm(), 1e-3) << "no motion after re-enable";
  EXPECT_FALSE(lab.supervisor().stop_motion());
}

}  // namespace
