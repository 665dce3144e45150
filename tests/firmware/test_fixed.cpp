// The fixed-point scalar: rounding, saturation and its counter, division, square root, the
// carried-remainder integration, and Eigen use.
#include "ntrfc/fixed.hpp"

#include "ntrfc/controller.hpp"
#include "ntrfc/identity_kinematics.hpp"

#include <cmath>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

namespace {

using ntrfc::Fixed;
using ntrfc::Q16;
using ntrfc::Q20;

struct Counter : ::testing::Test {
  void SetUp() override { ntrfc::reset_fixed_overflows(); }
};
using FixedTest = Counter;

TEST_F(FixedTest, ConvertsWithRoundToNearestAndResolution) {
  EXPECT_EQ(Q16(1.0).raw(), 65536);
  EXPECT_EQ(Q16(-1.5).raw(), -98304);
  EXPECT_EQ(Q16(0.4 / 65536.0).raw(), 0);   // below half a step
  EXPECT_EQ(Q16(0.6 / 65536.0).raw(), 1);   // above half a step
  EXPECT_EQ(Q16(-0.6 / 65536.0).raw(), -1);
  EXPECT_DOUBLE_EQ(static_cast<double>(Q20::from_raw(3)), 3.0 / 1048576.0);
  for (double v : {0.0, 1e-3, -0.0225, 3.14159, -2047.5, 1000.0}) EXPECT_NEAR(static_cast<double>(Q20(v)), v, 0.5 / 1048576.0) << v;
  EXPECT_EQ(ntrfc::fixed_overflows(), 0u);
}

TEST_F(FixedTest, SaturatesAndCountsEveryOverflow) {
  EXPECT_EQ(Q20(5000.0), Q20::max());     // range is +-2048
  EXPECT_EQ(Q20(-5000.0), Q20::lowest());
  EXPECT_EQ(ntrfc::fixed_overflows(), 2u);
  EXPECT_EQ(Q20(2000.0) + Q20(100.0), Q20::max());
  EXPECT_EQ(Q20(-2000.0) - Q20(100.0), Q20::lowest());
  EXPECT_EQ(Q20(100.0) * Q20(100.0), Q20::max());
  EXPECT_EQ(Q20(-100.0) * Q20(100.0), Q20::lowest());
  EXPECT_EQ(-Q20::lowest(), Q20::max());
  EXPECT_EQ(ntrfc::fixed_overflows(), 7u);
  EXPECT_EQ(Q20(1.0) / Q20(), Q20::max());
  EXPECT_EQ(Q20(-1.0) / Q20(), Q20::lowest());
  EXPECT_EQ(Q20(std::numeric_limits<double>::quiet_NaN()), Q20());
  EXPECT_EQ(ntrfc::fixed_overflows(), 10u);
  // In range: no count.
  EXPECT_NEAR(static_cast<double>(Q20(40.0) * Q20(50.0)), 2000.0, 1e-6);
  EXPECT_EQ(ntrfc::fixed_overflows(), 10u);
}

TEST_F(FixedTest, MultiplyAndDivideRoundToNearest) {
  // Exhaustive-ish sweep against double, within half a step.
  const double lsb = 1.0 / 65536.0;
  for (double a = -100; a <= 100; a += 3.7)
    for (double b = -50; b <= 50; b += 1.3) {
      const Q16 qa(a), qb(b);
      const double da = static_cast<double>(qa), db = static_cast<double>(qb);
      EXPECT_NEAR(static_cast<double>(qa * qb), da * db, 0.5 * lsb + 1e-12) << a << " * " << b;
      if (std::fabs(db) > 0.01 && std::fabs(da / db) < 30000) {
        EXPECT_NEAR(static_cast<double>(qa / qb), da / db, 0.5 * lsb + 1e-12) << a << " / " << b;
      }
    }
  EXPECT_EQ(ntrfc::fixed_overflows(), 0u);
}

TEST_F(FixedTest, SquareRootIsTheFloorOfTheExactRoot) {
  for (double v : {0.0, 1e-6, 0.25, 2.0, 1000.0, 2047.0}) {
    const Q20 q(v);
    const double r = static_cast<double>(ntrfc::sqrt(q));
    EXPECT_LE(r, std::sqrt(static_cast<double>(q)) + 1e-12) << v;
    EXPECT_GT(r + 1.0 / 1048576.0, std::sqrt(static_cast<double>(q))) << v;
  }
  EXPECT_EQ(ntrfc::sqrt(Q20(-1.0)), Q20());
  EXPECT_EQ(ntrfc::fixed_overflows(), 1u);
}

TEST_F(FixedTest, CarriedRemainderIntegratesRatesBelowOneStepPerTick) {
  // 0.3 mm/s at 1 kHz is 0.3 um per tick, a third of Q11.20's step: rounding each product
  // would never move; the carried remainder integrates it exactly.
  ntrfc::Vec<Q20, 1> theta = ntrfc::Vec<Q20, 1>::Zero(), naive = theta;
  ntrfc::Vec<Q20, 1> rate;
  rate(0) = Q20(0.0003);
  const Q20 dt(0.001);
  std::array<std::int64_t, 1> rem{};
  for (int k = 0; k < 10000; ++k) {
    theta = ntrfc::integrate_rate(theta, rate, dt, rem);
    naive(0) = naive(0) + rate(0) * dt;
  }
  const double exact = static_cast<double>(rate(0)) * static_cast<double>(dt) * 10000;
  EXPECT_NEAR(static_cast<double>(theta(0)), exact, 1.0 / 1048576.0);
  EXPECT_EQ(static_cast<double>(naive(0)), 0.0);
  // Negative rates too (the floor keeps the remainder in [0, 2^F)).
  rate(0) = Q20(-0.0003);
  for (int k = 0; k < 10000; ++k) theta = ntrfc::integrate_rate(theta, rate, dt, rem);
  EXPECT_NEAR(static_cast<double>(theta(0)), 0.0, 1.0 / 1048576.0);
}

TEST_F(FixedTest, WorksAsAnEigenScalar) {
  ntrfc::Vec<Q20, 3> a, b;
  a << Q20(1.0), Q20(-2.0), Q20(0.5);
  b << Q20(0.25), Q20(4.0), Q20(-1.0);
  const ntrfc::Vec<Q20, 3> c = a.cwiseProduct(b) + a * Q20(2.0);
  EXPECT_NEAR(static_cast<double>(c(0)), 2.25, 1e-6);
  EXPECT_NEAR(static_cast<double>(c(1)), -12.0, 1e-6);
  EXPECT_NEAR(static_cast<double>(a.dot(b)), 0.25 - 8.0 - 0.5, 1e-6);
  EXPECT_TRUE(ntrfc::all_finite(c));
  EXPECT_EQ(std::numeric_limits<Q20>::max(), Q20::max());
}

}  // namespace

// Each controller counts the saturations of its own steps, per step and in total, and a
// controller on another thread (the tuner runs scenarios on several) sees none of them.
namespace sat {
using Controller = ntrfc::NtrfcController<Q20, ntrfc::IdentityKinematics<Q20, 1>>;

long run(double force_N, int steps, std::uint32_t* last_step) {
  Controller c;
  Controller::Params p;
  p.law.K_F(0) = Q20(-2.0);  // 2 m/(N s): 2000 N asks 4000 m/s, beyond Q11.20's 2048
  p.servo.kP(0) = Q20(500);
  p.servo.kD(0) = Q20(75);
  if (c.configure(p) != ntrfc::ConfigStatus::kOk || !c.reset(ntrfc::Joints<Q20, 1>::Zero())) return -1;
  Controller::Inputs in;
  Controller::Outputs out;
  in.master_ok = in.ft_ok = in.joints_ok = true;
  in.F_S(0) = Q20(force_N);
  for (int k = 0; k < steps; ++k) c.step(in, out);
  *last_step = out.saturations;
  return static_cast<long>(c.saturations());
}
}  // namespace sat

TEST(FixedController, SaturationsArePerStepPerControllerAndPerThread) {
  std::uint32_t last_a = 0, last_b = 0;
  long total_a = 0, total_b = 0;
  std::thread a([&] { total_a = sat::run(2000.0, 50, &last_a); });
  std::thread b([&] { total_b = sat::run(1.0, 50, &last_b); });
  a.join();
  b.join();
  EXPECT_GT(last_a, 0u) << "a saturating step reported no saturation";
  EXPECT_GE(total_a, 50);
  EXPECT_EQ(last_b, 0u);
  EXPECT_EQ(total_b, 0) << "a controller counted another thread's saturations";
}
