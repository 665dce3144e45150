// Fault injection on the 6-dof laboratory: the shared campaign (tests/support/fault_campaign.hpp:
// the HAL's fault decorators around the laboratory's devices, the list the 1P board over CAN
// runs too) in the corner scenario, at seeded random times in free motion and in contact, with
// the invariants checked on every tick. The table is printed and kept in docs/supervisor.md.
// After the campaign, a reset is refused while the cause is present and accepted once it is gone,
// and motion resumes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "../support/fault_campaign.hpp"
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

// The shared campaign on the 6-dof laboratory: every device behind its decorator.
class Lab6Campaign final : public test::CampaignLab {
 public:
  explicit Lab6Campaign(bool protective_limit)
      : s_(corner(protective_limit ? std::vector<std::string>{"supervisor.contact_force_max_N=60"} : std::vector<std::string>{})),
        kin_(lab_kinematics(s_)),
        lab_(s_, &f_) {
    EXPECT_EQ(lab_.error(), "");
  }
  void tick() override { lab_.tick(); }
  hal::FaultSwitches& faults() override { return f_; }
  int joints() const override { return 6; }
  double theta_C(int j) const override { return lab_.last().theta_C(j); }
  double lower(int j) const override { return kin_.chain.joints[static_cast<size_t>(j)].lower; }
  double upper(int j) const override { return kin_.chain.joints[static_cast<size_t>(j)].upper; }
  double contact_force_N() const override { return const_cast<Lab&>(lab_).plant().contact_force_B().norm(); }
  double contact_force_max_N() const override { return s_.contact_force_max_N; }
  bool stop_motion() const override { return lab_.supervisor().stop_motion(); }
  const char* stop_reason() const override { return to_string(lab_.supervisor().last_reason()); }
  std::uint64_t stop_tick() const override { return lab_.stop_tick(); }
  std::uint64_t ticks() const override { return lab_.ticks(); }
  bool amps_stopped() const override { return const_cast<Lab&>(lab_).plant().amps().quick_stopped; }
  double command_norm() const override { return lab_.xdot_C().norm(); }
  // Joint 2 turns at 0.003-0.012 rad/s in the approach: 0.5 deg of following error takes up to 2 s.
  void seize_joint() override { lab_.set_brake(1, true); }
  int hold_allowance_ticks() const override {
    return static_cast<int>(std::lround((s_.master_timeout_ms + s_.hold_ramp_ms) * s_.control_rate_hz * 1e-3)) + 3;
  }

 private:
  Scenario6 s_;
  SerialChainConfig<double, 6> kin_;
  hal::FaultSwitches f_;
  Lab lab_;
};

TEST(FaultInjection6Dof, TheSharedCampaignKeepsTheInvariants) {
  test::CampaignTiming timing;
  timing.free_from = 800;  // 0.8-2.8 s: flying to the corner
  timing.free_to = 2800;
  timing.contact_from = 5000;  // 5-9 s: against the three faces
  timing.contact_to = 9000;
  timing.watch_ticks = 800;
  timing.seized_watch_ticks = 2500;
  timing.from_start_ticks = 9000;
  const int violations = test::run_campaign([](bool limit) { return std::make_unique<Lab6Campaign>(limit); }, timing, 10, 2027);
  EXPECT_EQ(violations, 0);
}

// Leaving a fault takes an explicit reset, refused while the cause is present, then a new
// enable; motion resumes from where the arm stands, without a jump.
TEST(FaultInjection6Dof, ResetIsRefusedWhileTheCauseIsPresentThenMotionResumes) {
  hal::FaultSwitches faults;
  Lab lab(corner({}), &faults);
  ASSERT_EQ(lab.error(), "");
  for (int t = 0; t < 1500; ++t) lab.tick();  // flying towards the corner
  faults.ft_silent = true;
  for (int t = 0; t < 50; ++t) lab.tick();
  ASSERT_EQ(lab.supervisor().state(), SupervisorState::kFault);
  EXPECT_EQ(lab.supervisor().last_reason(), StopReason::kFtStale);
  for (int t = 0; t < 500; ++t) lab.tick();  // a fault never clears by itself
  EXPECT_EQ(lab.supervisor().state(), SupervisorState::kFault);
  lab.request_reset();
  lab.tick();
  EXPECT_EQ(lab.runtime().resets_refused(), 1u) << "reset accepted while the sensor is still silent";
  EXPECT_EQ(lab.supervisor().state(), SupervisorState::kFault);
  faults.ft_silent = false;
  lab.tick();  // the supervisor sees the sensor again
  const Q6 before = lab.last().theta_C;
  lab.request_reset();
  for (int t = 0; t < 10 && lab.runtime().phase() != hal::RuntimePhase::kRunning; ++t) lab.tick();
  ASSERT_EQ(lab.runtime().phase(), hal::RuntimePhase::kRunning) << lab.runtime().fault_reason().c_str();
  EXPECT_EQ(lab.runtime().resets(), 1u);
  EXPECT_EQ(lab.supervisor().state(), SupervisorState::kEnabled);
  lab.tick();
  EXPECT_LT((lab.last().theta_C - before).cwiseAbs().maxCoeff(), 1e-3) << "a jump at re-enable";
  const Vec3<double> tip = lab.plant().peg_tip_B();
  for (int t = 0; t < 1000; ++t) lab.tick();
  EXPECT_GT((lab.plant().peg_tip_B() - tip).norm(), 1e-3) << "no motion after re-enable";
  EXPECT_FALSE(lab.supervisor().stop_motion());
}

}  // namespace
