// Fault injection on the 1P laboratory through CAN (issue 7): every fault the in-process lab
// can produce, injected at seeded random times in free motion and in contact, with the
// invariants checked on every tick:
//   - theta_C finite and within the joint limits;
//   - the contact force below 1.1 x supervisor.contact_force_max;
//   - the stop reaches the drive within two control periods of detection (quick stop: the drive
//     leaves operation enabled), except on a bus-off, where no frame can be sent;
//   - no motion after the stop: theta_C constant, the drive never enabled again.
// The table (fault, runs, violations, worst detection and stopping time, worst force) is printed
// and kept in docs/supervisor.md. NaN/Inf inputs cannot come over CAN (every field is an
// integer); they are injected in tests/firmware/test_supervisor.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>

#include <gtest/gtest.h>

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
      if (std::string(f.name) == "deadline overruns") lab.board->set_overran(t >= inject_at);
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
      {"CAN bus-off", {}, [](Lab& l) { l.bus.set_state(hal::CanBusState::kBusOff); }, true, true},
      {"deadline overruns", {}, [](Lab&) {}, true},
      {"contact force limit", {"supervisor.contact_force_max=3.5"}, [](Lab&) {}, true},
      {"master link loss (holding)", {}, [](Lab& l) { l.station->set_master_silent(true); }, false},
  };
}

TEST(FaultInjection1P, EveryFaultInFreeMotionAndInContactKeepsTheInvariants) {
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

}  // namespace
