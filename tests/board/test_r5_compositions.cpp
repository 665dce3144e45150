// The R5 images' configs and compositions on the host (board/zynqmp-r5): the baked board config
// reads back as the file it came from, and the board and the plant core, each on one controller
// of one bus (OneBusBoard, OneBusStation1P), run the 1P paper scenario as the images do under
// QEMU, in-process on the virtual bus and a manual clock.
#include <cmath>
#include <cstring>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "board_1p.hpp"
#include "board_arm.hpp"
#include "ntrfc/config/baked_board_io.hpp"
#include "ntrfc/hal/can/virtual_bus.hpp"
#include "ntrfc/hal/clock.hpp"
#include "ntrfc/r5/one_bus.hpp"
#include "ntrfc/r5/one_bus_plant.hpp"
#include "ntrfc/r5/self_test.hpp"
#include "ntrfc/sim/can_station_arm.hpp"
#include "ntrfc/sim/station_1p.hpp"
#include "plant_1p_paper.hpp"

namespace ntrfc {
namespace {

const std::string kR5Config1P = std::string(NTRFC_SOURCE_DIR) + "/board/zynqmp-r5/config/board_1p.toml";

config::BoardConfig load(const std::string& path) {
  auto l = config::load_board_config(path);
  EXPECT_TRUE(l.ok) << l.error;
  return l.config;
}

template <class T>
bool same(const T& a, const T& b) {
  if constexpr (std::is_floating_point_v<T>) return std::memcmp(&a, &b, sizeof a) == 0;  // NaN too
  else return a == b;
}
template <class T, std::size_t N>
bool same(const std::array<T, N>& a, const std::array<T, N>& b) {
  for (std::size_t i = 0; i < N; ++i)
    if (!same(a[i], b[i])) return false;
  return true;
}

TEST(BakedBoard, TheCommittedHeaderReadsBackAsItsConfigFieldByField) {
  const config::BakedBoard<1> want = config::bake<1>(load(kR5Config1P));
  const config::BakedBoard<1> have = baked::board_1p();
#define NTRFC_EXPECT_SAME(type, name) EXPECT_TRUE(same(have.name, want.name)) << #name;
#define NTRFC_EXPECT_SAME_ARRAY(type, name, n) EXPECT_TRUE(same(have.name, want.name)) << #name;
  NTRFC_BAKED_BOARD_FIELDS(NTRFC_EXPECT_SAME, NTRFC_EXPECT_SAME_ARRAY)
  for (std::size_t j = 0; j < 1; ++j) {
    const config::BakedJoint& h = have.joints[j];
    const config::BakedJoint& w = want.joints[j];
#define NTRFC_EXPECT_SAME_J(type, name) EXPECT_TRUE(same(h.name, w.name)) << "joint " << j << " " #name;
#define NTRFC_EXPECT_SAME_JA(type, name, n) EXPECT_TRUE(same(h.name, w.name)) << "joint " << j << " " #name;
    NTRFC_BAKED_JOINT_FIELDS(NTRFC_EXPECT_SAME_J, NTRFC_EXPECT_SAME_JA)
  }
  // The values that matter, against the file's own text.
  EXPECT_EQ(have.control_rate_hz, 1000.0);
  EXPECT_EQ(have.k_F[0], -0.0225);
  EXPECT_EQ(have.joints[0].counts_per_unit(), 8192000.0);  // 4096 counts x 10 / 5 mm
  EXPECT_EQ(have.master_station_rate_hz, 250.0);
  EXPECT_TRUE(std::isnan(have.ft_matrix[0]));  // read from the sensor at bring-up
}

TEST(BakedBoard, TheR5ArmConfigIsTheLinuxOneBusConfigButForItsDurationAndStaleTicks) {
  // board_arm.toml is a copy of merlin_1bus.toml with two numbers changed (the file says which and
  // why): a change to the Linux board's file that the copy did not follow fails here.
  config::BakedBoard<6> have = config::bake<6>(load(std::string(NTRFC_SOURCE_DIR) + "/board/zynqmp-r5/config/board_arm.toml"));
  const config::BakedBoard<6> want = config::bake<6>(load(std::string(NTRFC_SOURCE_DIR) + "/board/merlin-linux/config/merlin_1bus.toml"));
  EXPECT_EQ(have.duration_s, 8.0);
  EXPECT_EQ(have.ft_stale_ticks, 9);
  EXPECT_EQ(want.ft_stale_ticks, 2);
  have.duration_s = want.duration_s;
  have.ft_stale_ticks = want.ft_stale_ticks;
  NTRFC_BAKED_BOARD_FIELDS(NTRFC_EXPECT_SAME, NTRFC_EXPECT_SAME_ARRAY)
  for (std::size_t j = 0; j < 6; ++j) {
    const config::BakedJoint& h = have.joints[j];
    const config::BakedJoint& w = want.joints[j];
    NTRFC_BAKED_JOINT_FIELDS(NTRFC_EXPECT_SAME_J, NTRFC_EXPECT_SAME_JA)
  }
}

TEST(BakedBoard, TheMappingGivesTheSameDevicesFromTheFileAndFromTheBakedConfig) {
  const config::BoardConfig file = load(kR5Config1P);
  const config::BakedBoard<1> baked = baked::board_1p();
  using Params = board::Controller1P::Params;
  const Params a = config::controller_params<Params, 1, 1>(file), b = config::controller_params<Params, 1, 1>(baked);
  EXPECT_EQ(a.dt_s, b.dt_s);
  EXPECT_EQ(a.law.K_F(0), b.law.K_F(0));
  EXPECT_EQ(a.theta_max(0), b.theta_max(0));
  EXPECT_EQ(a.thetaddot_max(0), b.thetaddot_max(0));
  using Limits = board::Board1P::Sup::Limits;
  const Limits la = config::supervisor_limits<Limits, 1, 1>(file), lb = config::supervisor_limits<Limits, 1, 1>(baked);
  EXPECT_EQ(la.master_timeout_ticks, lb.master_timeout_ticks);
  EXPECT_EQ(la.ft_frozen_ticks, lb.ft_frozen_ticks);
  EXPECT_EQ(la.following_error_max(0), lb.following_error_max(0));
  EXPECT_EQ(la.contact_force_max, lb.contact_force_max);
  const hal::RuntimeOptions oa = board::runtime_options(file), ob = board::runtime_options(baked);
  EXPECT_EQ(oa.run_ticks, ob.run_ticks);
  EXPECT_EQ(ob.run_ticks, 6000u);
  EXPECT_EQ(oa.device_tare, ob.device_tare);
  const board::DeviceFilters fa = board::amp_filters(file, 0), fb = board::amp_filters(baked, 0);
  ASSERT_EQ(fa.n, fb.n);
  for (std::size_t i = 0; i < fa.n; ++i) EXPECT_EQ(fa.f[i].id, fb.f[i].id);
  EXPECT_EQ(board::master_filters(file).n, board::master_filters(baked).n);
}

TEST(BakedBoard, WhatAnImageCannotHaveIsRefusedInOneLine) {
  config::BoardConfig c = load(kR5Config1P);
  EXPECT_EQ(config::check_bakeable(c, 1), "");
  EXPECT_EQ(config::check_bakeable(c, 6), "board.model: \"1p\" has 1 joints; this image has 6");
  c.ft_kind = config::BoardConfig::FtKind::kNetFt;
  EXPECT_EQ(config::check_bakeable(c, 1), "ft.kind: \"netft\" is Ethernet; an image has CAN only");
  c = load(kR5Config1P);
  c.master_transport = config::BoardConfig::MasterTransport::kUdp;
  EXPECT_EQ(config::check_bakeable(c, 1), "master.transport: \"udp\" is Ethernet; an image has CAN only");
}

TEST(R5SelfTest, PassesOnTheBakedConfigAndFailsOnOneTheControllerRefuses) {
  config::BakedBoard<1> c = baked::board_1p();
  EXPECT_TRUE(r5::controller_self_test<board::Controller1P>(c));
  config::BakedBoard<1> refused = c;
  refused.joints[0].min = 0.5;  // above max: the controller refuses its joint limits
  EXPECT_FALSE(r5::controller_self_test<board::Controller1P>(refused));
  config::BakedBoard<1> nan_gain = c;
  nan_gain.k_F[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(r5::controller_self_test<board::Controller1P>(nan_gain));
  // The arm's, from its start pose, on the Merlin's one-bus config.
  EXPECT_TRUE(r5::controller_self_test<board::ControllerArm>(baked::board_arm()));
}

/// The two R5 cores' compositions on one in-process bus, ticked as the images tick.
struct OneBusLab1P {
  using Bus = hal::VirtualCanBus<256, 2, 1>;
  Bus bus;
  Bus::Endpoint can0, can1;
  hal::ManualClock clock;
  config::BakedBoard<1> cfg = baked::board_1p();
  r5::OneBusBoard<board::Controller1P, config::BakedBoard<1>> board{can0, cfg, clock};
  r5::OneBusStation1P<config::BakedBoard<1>> plant{can1, cfg, baked::plant_1p_paper()};
  bool attached = bus.attach(can0) && bus.attach(can1);

  void tick() {
    clock.advance_ns(1000000);
    bus.set_time_ns(clock.now_ns());
    board.board().tick();
    plant.station().poll();
  }
};

TEST(R5Composition, ThePaper1PScenarioOnOneBusSteadyForceWithinOnePercentAndACleanStop) {
  OneBusLab1P lab;
  ASSERT_TRUE(lab.attached && lab.board.attached() && lab.plant.attached());
  auto& b = lab.board.board();
  int running_at = -1;
  for (int k = 0; k < 7000 && !b.done(); ++k) {
    lab.tick();
    if (running_at < 0 && b.phase() == board::BoardPhase::kRunning) running_at = k;
    ASSERT_NE(b.phase(), board::BoardPhase::kFault) << b.fault_reason_text() << " at " << k;
    if (b.running_ticks() == 5999) {  // the last running tick: the steady state
      const double expected = baked::plant_1p_paper().op.rate_mps / lab.cfg.k_F[0];  // -4.444 N
      EXPECT_NEAR(b.xdot_C(), 0.1, 1e-4);
      EXPECT_NEAR(b.mean_F_M(1000), b.xdot_C() / lab.cfg.k_F[0], 0.01 * std::fabs(expected));
      RecordProperty("steady_F_M_N", std::to_string(b.mean_F_M(1000)));
    }
  }
  EXPECT_GE(running_at, 0);
  EXPECT_LT(running_at, 200) << "bring-up and enable";
  EXPECT_TRUE(b.done());
  EXPECT_EQ(b.phase(), board::BoardPhase::kStopped);
  EXPECT_EQ(b.running_ticks(), 6000u);
  EXPECT_EQ(b.held_steps(), 0u);
  EXPECT_TRUE(lab.plant.station().board_stopped());
  EXPECT_EQ(lab.board.dropped() + lab.plant.dropped(), 0u);
  // The station at 250 Hz: a command every 4 SYNCs.
  EXPECT_NEAR(static_cast<double>(lab.plant.station().commands_sent()), static_cast<double>(lab.plant.station().drive().syncs()) / 4, 2);
}

}  // namespace
}  // namespace ntrfc

namespace ntrfc {
namespace {

TEST(R5Composition, TheArmInTheCornerOnOneBusSteadyForcesWithinThreePercent) {
  using Cfg = config::BakedBoard<6>;
  using Bus = hal::VirtualCanBus<512, 2, 1>;
  Bus bus;
  Bus::Endpoint can0, can1;
  hal::ManualClock clock;
  const Cfg cfg = baked::board_arm();
  r5::OneBusBoard<board::ControllerArm, Cfg> board_side(can0, cfg, clock);
  const sim::StationArmPhysics phys;
  r5::OneBusStationArm<Cfg, 6> plant_side(can1, cfg, phys);  // the plant core's composition
  ASSERT_TRUE(board_side.attached() && plant_side.attached());
  auto& station = plant_side.station();
  ASSERT_TRUE(bus.attach(can0) && bus.attach(can1));
  auto& b = board_side.board();
  const auto period_ns = static_cast<std::uint64_t>(std::llround(1e9 * cfg.period_s()));
  const int ticks = static_cast<int>(8.0 / cfg.period_s());
  for (int k = 0; k < ticks; ++k) {
    clock.advance_ns(period_ns);
    bus.set_time_ns(clock.now_ns());
    b.tick();
    station.poll();
    ASSERT_NE(b.phase(), board::BoardPhase::kFault) << b.fault_reason_text() << " at " << k;
  }
  ASSERT_EQ(b.phase(), board::BoardPhase::kRunning);
  EXPECT_TRUE(station.started());
  EXPECT_GT(station.reflections(), 1000u);
  const auto F = b.mean_F_M_all(300);
  // The walls' force, from {M0} into the tool frame the arm holds now, is what the board measures
  // through the sensor (the ATI emulator's counts, the calibration, the sensor-to-tool transform),
  // within 1% of its norm: the FMA's 0.5 N deadband in {S} and the 0.9 s mean are the difference.
  // In {M0} it is not: the tool turns in contact (1.6 degrees here), and 1% of 145 N is less than
  // what that turn moves between the axes.
  const Vec3<double> F_wall_M = station.force_M_N();
  const double turned_deg = Eigen::AngleAxisd(station.T_B_M0().R.transpose() * station.T_B_M().R).angle() * 180.0 / M_PI;
  RecordProperty("tool_turned_since_start_deg", std::to_string(turned_deg));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(F(i), F_wall_M(i), 0.01 * F_wall_M.norm()) << "axis " << i;
    RecordProperty("wall_force_in_M_" + std::to_string(i) + "_N", std::to_string(F_wall_M(i)));
  }
  for (int i = 0; i < 3; ++i) {
    const double want = phys.v_mps[static_cast<std::size_t>(i)] / cfg.k_F[static_cast<std::size_t>(i)];  // as the 1P: F_M = xdot_C / K_F
    EXPECT_NEAR(F(i), want, 0.03 * std::fabs(want)) << "axis " << i << " wall force " << station.force_M0_N()(i);
    RecordProperty("steady_F_M_" + std::to_string(i) + "_N", std::to_string(F(i)) + " against " + std::to_string(want));
  }
}

}  // namespace
}  // namespace ntrfc
