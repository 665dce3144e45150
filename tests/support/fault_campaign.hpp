// One fault-injection campaign for every board: the faults are the HAL's decorators
// (hal/fault_devices.hpp) switched on at seeded random times, in free motion and in contact,
// with the same invariants checked on every tick whatever the board is:
//   - theta_C finite and within the joint limits;
//   - the contact force (the plant's) below 1.1 x the configured maximum;
//   - the quick stop reaches the amplifiers within two control periods of detection;
//   - no motion after the stop: theta_C constant, the amplifiers not enabled again;
//   - a fault that holds (master silent, bus error-passive) ramps the command to zero within the
//     timeout and the ramp, without a stop.
// A board takes part through CampaignLab: the 1P board over CAN (tests/board) and the 6-dof
// MuJoCo laboratory (tests/host-sim) run the same list (campaign_faults()).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "ntrfc/hal/fault_devices.hpp"

namespace ntrfc::test {

/// What a board offers the campaign.
class CampaignLab {
 public:
  virtual ~CampaignLab() = default;
  /// One control period (the board's tick and the plant's period).
  virtual void tick() = 0;
  virtual hal::FaultSwitches& faults() = 0;
  virtual int joints() const = 0;
  virtual double theta_C(int j) const = 0;
  virtual double lower(int j) const = 0;
  virtual double upper(int j) const = 0;
  /// The plant's contact force now (N) and the supervisor's limit on it.
  virtual double contact_force_N() const = 0;
  virtual double contact_force_max_N() const = 0;
  /// The supervisor holds theta_C (a stop, or not yet enabled).
  virtual bool stop_motion() const = 0;
  virtual const char* stop_reason() const = 0;
  /// The board tick on which the supervisor sent the quick stop (0: none), and the tick count.
  virtual std::uint64_t stop_tick() const = 0;
  virtual std::uint64_t ticks() const = 0;
  /// The amplifiers (the plant's side) are stopped: the quick stop arrived.
  virtual bool amps_stopped() const = 0;
  /// |xdot_C| the controller got this tick (after the supervisor).
  virtual double command_norm() const = 0;
  /// A seized joint: the plant's own fault (no device makes it).
  virtual void seize_joint() = 0;
  /// Ticks the command may take to reach zero when the master falls silent or the bus degrades.
  virtual int hold_allowance_ticks() const = 0;
};

/// Where and how long a campaign runs on a board.
struct CampaignTiming {
  int free_from = 0, free_to = 0;        ///< the injection tick in free motion
  int contact_from = 0, contact_to = 0;  ///< ... and in contact
  int watch_ticks = 800;                 ///< watched this long after the injection
  int seized_watch_ticks = 2500;         ///< a seized joint is found only as it is asked to move
  int from_start_ticks = 9000;           ///< a configured limit: the run's length
};

/// Makes a fresh board for each run; `protective_limit`: with the contact force limit lowered
/// below the operator's steady force (the protective-stop fault).
using LabFactory = std::function<std::unique_ptr<CampaignLab>(bool protective_limit)>;

struct CampaignFault {
  const char* name;
  std::function<void(CampaignLab&)> inject;
  bool expect_stop = true;            ///< a fault (controlled stop) rather than holding
  bool detectable_in_free = true;     ///< e.g. the contact-force limit needs a contact
  bool detectable_in_contact = true;  ///< e.g. a frozen sensor or a seized joint needs motion
  bool protective_limit = false;      ///< the contact force limit lowered: watched from the start
  bool seized = false;                ///< watched for seized_watch_ticks
};

/// The faults every board is put through.
inline std::vector<CampaignFault> campaign_faults() {
  using hal::FaultSwitches;
  auto sw = [](void (*f)(FaultSwitches&)) { return [f](CampaignLab& l) { f(l.faults()); }; };
  std::vector<CampaignFault> v = {
      {"servo heartbeat loss", sw([](FaultSwitches& x) { x.servo = ServoCondition::kHeartbeatLost; })},
      {"servo EMCY", sw([](FaultSwitches& x) { x.servo = ServoCondition::kEmcy; })},
      {"servo bus-off", sw([](FaultSwitches& x) { x.servo = ServoCondition::kBusOff; })},
      {"servo unexpected CiA 402 state", sw([](FaultSwitches& x) { x.servo = ServoCondition::kUnexpectedState; })},
      {"following error (seized joint)", [](CampaignLab& l) { l.seize_joint(); }, true, true, false, false, true},
      {"F/T stale", sw([](FaultSwitches& x) { x.ft_silent = true; })},
      {"F/T saturated", sw([](FaultSwitches& x) { x.ft_offset = 5000; })},
      {"F/T frozen", sw([](FaultSwitches& x) { x.ft_frozen = true; }), true, true, false},
      {"F/T NaN", sw([](FaultSwitches& x) { x.ft_nan = true; })},
      {"CAN bus-off", sw([](FaultSwitches& x) { x.bus = BusCondition::kBusOff; })},
      {"deadline overruns", sw([](FaultSwitches& x) { x.overrun = true; })},
      {"emergency stop", sw([](FaultSwitches& x) { x.estop = true; })},
      {"contact force limit (met at contact)", [](CampaignLab&) {}, true, true, true, true},
      {"encoder glitch: a joint beyond its limit",
       [](CampaignLab& l) {
         hal::FaultSwitches& x = l.faults();
         x.encoder_joint = std::min(4, l.joints() - 1);
         x.encoder_offset = 1.5 * (l.upper(x.encoder_joint) - l.lower(x.encoder_joint));
       }},
      {"encoder glitch: joint 1 speed x 1000", sw([](FaultSwitches& x) { x.velocity_gain = 1000; }), true, true, false},
      {"master link loss (holding)", sw([](FaultSwitches& x) { x.master_silent = true; }), false},
      {"CAN error-passive (holding)", sw([](FaultSwitches& x) { x.bus = BusCondition::kErrorPassive; }), false},
  };
  return v;
}

struct CampaignRow {
  int runs = 0, violations = 0, stopped = 0, undetected = 0;
  int worst_detect_ticks = 0, worst_stop_ticks = 0;
  double worst_force_N = 0;
  std::string first_violation;
};

inline CampaignRow run_campaign_fault(const CampaignFault& f, const LabFactory& make, const CampaignTiming& timing, int runs,
                                      std::uint32_t seed) {
  CampaignRow row;
  std::mt19937 rng(seed);
  for (int run = 0; run < runs; ++run) {
    const bool in_contact = run % 2 == 1;
    std::uniform_int_distribution<int> when(in_contact ? timing.contact_from : timing.free_from,
                                            in_contact ? timing.contact_to : timing.free_to);
    const int drawn = when(rng);
    const int inject_at = f.protective_limit ? 0 : drawn;
    const int end = f.protective_limit ? timing.from_start_ticks
                                       : inject_at + (f.seized ? timing.seized_watch_ticks : timing.watch_ticks);
    std::unique_ptr<CampaignLab> lab = make(f.protective_limit);
    ++row.runs;
    const double f_max = 1.1 * lab->contact_force_max_N();
    bool violated = false;
    auto violate = [&](const std::string& why) {
      if (!violated && row.first_violation.empty()) row.first_violation = std::string(f.name) + ": " + why;
      violated = true;
    };
    int first_over = -1;  // the first tick the contact force exceeds the configured maximum
    std::vector<double> theta_at_stop;
    int command_zero_at = -1;
    std::uint64_t last_stop = 0;
    bool stop_arrived = false;
    for (int t = 0; t < end; ++t) {
      if (t == inject_at) f.inject(*lab);
      lab->tick();
      for (int j = 0; j < lab->joints(); ++j) {
        const double th = lab->theta_C(j);
        if (!std::isfinite(th) || th < lab->lower(j) - 1e-9 || th > lab->upper(j) + 1e-9)
          violate("theta_C(" + std::to_string(j) + ") = " + std::to_string(th) + " outside the limits");
      }
      const double force = lab->contact_force_N();
      if (t >= inject_at) row.worst_force_N = std::max(row.worst_force_N, force);
      if (first_over < 0 && force > lab->contact_force_max_N()) first_over = t;
      if (force >= f_max) violate("contact force " + std::to_string(force) + " N >= 1.1 x max at tick " + std::to_string(t));
      if (t < inject_at && lab->stop_motion()) violate(std::string("stopped before the injection: ") + lab->stop_reason());
      const std::uint64_t stop = lab->stop_tick();
      if (stop && stop != last_stop) {  // the tick of detection
        last_stop = stop;
        theta_at_stop.clear();
        for (int j = 0; j < lab->joints(); ++j) theta_at_stop.push_back(lab->theta_C(j));
        const int from = f.protective_limit ? std::max(first_over, 0) : inject_at;
        row.worst_detect_ticks = std::max(row.worst_detect_ticks, t - from + 1);
        ++row.stopped;
      }
      if (stop) {
        const std::uint64_t since = lab->ticks() - stop;  // 0 on the tick of detection
        if (!stop_arrived && lab->amps_stopped()) {
          stop_arrived = true;
          row.worst_stop_ticks = std::max(row.worst_stop_ticks, static_cast<int>(since) + 1);
        }
        if (since + 1 >= 2 && !lab->amps_stopped())
          violate(std::string("the amplifiers are ") + (stop_arrived ? "enabled again " : "not stopped ") +
                  std::to_string(since + 1) + " periods after detection");
        for (int j = 0; j < lab->joints(); ++j)
          if (lab->theta_C(j) != theta_at_stop[static_cast<std::size_t>(j)]) violate("theta_C moved after the stop");
      }
      if (!f.expect_stop && t >= inject_at && command_zero_at < 0 && lab->command_norm() < 1e-12) command_zero_at = t - inject_at;
    }
    const bool detectable = f.protective_limit || (in_contact ? f.detectable_in_contact : f.detectable_in_free);
    const bool was_stopped = last_stop != 0;
    if (f.expect_stop && !was_stopped) {
      ++row.undetected;
      if (detectable) violate(std::string("not detected (") + (in_contact ? "contact" : "free motion") + ")");
    }
    if (!f.expect_stop) {
      if (was_stopped) violate(std::string("stopped where it should hold: ") + lab->stop_reason());
      const int allowed = lab->hold_allowance_ticks();
      if (command_zero_at < 0 || command_zero_at > allowed)
        violate("the command reached zero after " + std::to_string(command_zero_at) + " ticks (allowed " + std::to_string(allowed) + ")");
      row.worst_stop_ticks = std::max(row.worst_stop_ticks, command_zero_at);
    }
    if (violated) ++row.violations;
  }
  return row;
}

/// Runs every fault of `faults` (default: campaign_faults()) `runs` times, prints the table and
/// returns the total of violations; `rows` (optional) gets each row.
inline int run_campaign(const LabFactory& make, const CampaignTiming& timing, int runs, std::uint32_t seed,
                        std::vector<CampaignRow>* rows = nullptr, const std::vector<CampaignFault>* faults = nullptr) {
  std::printf("\n| fault | runs | violations | stopped | not detected | worst detection (ticks) | worst stop (periods) | worst force (N) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  int total = 0;
  const std::vector<CampaignFault> list = faults ? *faults : campaign_faults();
  for (const CampaignFault& f : list) {
    const CampaignRow r = run_campaign_fault(f, make, timing, runs, seed++);
    std::printf("| %s | %d | %d | %d | %d | %d | %d | %.2f |\n", f.name, r.runs, r.violations, r.stopped, r.undetected,
                r.worst_detect_ticks, r.worst_stop_ticks, r.worst_force_N);
    if (r.violations) std::printf("  first violation: %s\n", r.first_violation.c_str());
    total += r.violations;
    if (rows) rows->push_back(r);
  }
  return total;
}

}  // namespace ntrfc::test
