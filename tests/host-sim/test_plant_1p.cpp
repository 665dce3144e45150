#include "ntrfc/sim/plant_1p.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace {

using ntrfc::sim::ContactModel;
using ntrfc::sim::Integrator;
using ntrfc::sim::Plant1P;
using ntrfc::sim::Plant1PParams;

Plant1PParams params(Integrator integ, ContactModel contact = ContactModel::kUnilateral) {
  Plant1PParams p;
  p.integrator = integ;
  p.contact = contact;
  return p;
}

class PlantBothIntegrators : public ::testing::TestWithParam<Integrator> {};
INSTANTIATE_TEST_SUITE_P(Integrators, PlantBothIntegrators,
                         ::testing::Values(Integrator::kExact, Integrator::kRk4),
                         [](const ::testing::TestParamInfo<Integrator>& i) {
                           return std::string(i.param == Integrator::kExact ? "exact" : "rk4");
                         });

TEST_P(PlantBothIntegrators, FreeMotionUnderConstantForceMatchesTheClosedForm) {
  // m L'' + c L' = F from rest: L'(t) = F/c (1 - e^{-ct/m}), L(t) = F/c (t - m/c (1 - e^{-ct/m})).
  Plant1PParams p = params(GetParam());
  p.L_0 = 100.0;  // no wall in reach
  Plant1P plant(p, 1e-4);
  plant.set_state(0, 0);
  const double F = 2.0, t = 1.5;
  for (int k = 0; k < 1500; ++k) plant.advance(F, 1e-3);
  const double e = std::exp(-p.c_A * t / p.m);
  EXPECT_NEAR(plant.Ldot_A(), F / p.c_A * (1 - e), 1e-9);
  EXPECT_NEAR(plant.L_A(), F / p.c_A * (t - p.m / p.c_A * (1 - e)), 1e-9);
  EXPECT_FALSE(plant.in_contact());
  EXPECT_EQ(plant.contact_force(), 0.0);
}

TEST_P(PlantBothIntegrators, StaticContactSettlesOnTheSpring) {
  Plant1PParams p = params(GetParam());
  Plant1P plant(p, 1e-4);
  plant.set_state(p.L_0 + 0.001, 0);
  // Contact damping (c_A + c_E)/2m = 0.7 1/s: after 40 s the transient is below 1e-12 m.
  for (int k = 0; k < 40000; ++k) plant.advance(5.0, 1e-3);
  EXPECT_TRUE(plant.in_contact());
  EXPECT_NEAR(plant.x(), 5.0 / p.k_E, 1e-9);
  EXPECT_NEAR(plant.contact_force(), -5.0, 1e-6);
}

TEST_P(PlantBothIntegrators, AWallPushesButNeverPulls) {
  // The device hits the wall at 0.5 m/s with no actuator force: it bounces off and leaves.
  Plant1PParams p = params(GetParam(), ContactModel::kUnilateral);
  Plant1P plant(p, 1e-4);
  plant.set_state(p.L_0 - 0.01, 0.5);
  double max_force = -1e9;
  for (int k = 0; k < 1000; ++k) {
    plant.advance(0.0, 1e-3);
    max_force = std::max(max_force, plant.contact_force());
  }
  EXPECT_LE(max_force, 0.0);
  EXPECT_EQ(plant.separations(), 1);
  EXPECT_FALSE(plant.in_contact());
  EXPECT_LT(plant.Ldot_A(), 0.0);         // rebounding
  EXPECT_GT(plant.Ldot_A(), -0.5);        // with energy lost to c_E and c_A
  EXPECT_LT(plant.x(), 0.0);
}

TEST_P(PlantBothIntegrators, AnAttachedEnvironmentPulls) {
  // The paper's linear analysis: the mass attaches at contact and the spring pulls it back.
  Plant1PParams p = params(GetParam(), ContactModel::kAttached);
  Plant1P plant(p, 1e-4);
  plant.set_state(p.L_0 - 0.01, 0.5);
  double max_force = -1e9, min_x = 1e9;
  for (int k = 0; k < 1000; ++k) {
    plant.advance(0.0, 1e-3);
    max_force = std::max(max_force, plant.contact_force());
    min_x = std::min(min_x, plant.x());
  }
  EXPECT_TRUE(plant.attached());
  EXPECT_EQ(plant.separations(), 0);
  EXPECT_GT(max_force, 1.0);  // pulling
  EXPECT_LT(min_x, 0.0);      // held to the environment on the far side of L_0
}

TEST(Plant1P, Rk4ConvergesToTheExactSolutionThroughABounce) {
  // RK4 is only first order across the contact kink; the exact integrator locates the kink.
  // RK4's error must fall with its step towards the exact trajectory.
  auto final_L = [](Integrator integ, double h, int* seps) {
    Plant1P p(params(integ), h);
    p.set_state(0.09, 0.3);  // hits the wall after ~33 ms and bounces
    for (int k = 0; k < 337; ++k) p.advance(3.0 * std::sin(0.01 * k), 1e-3);
    *seps = p.separations();
    return p.L_A();
  };
  int s_exact = 0, s_exact_fine = 0, s_coarse = 0, s_fine = 0;
  const double exact = final_L(Integrator::kExact, 1e-4, &s_exact);
  const double exact_fine = final_L(Integrator::kExact, 1e-5, &s_exact_fine);
  const double coarse = final_L(Integrator::kRk4, 1e-5, &s_coarse);
  const double fine = final_L(Integrator::kRk4, 1e-6, &s_fine);
  EXPECT_EQ(s_exact, 1);
  EXPECT_EQ(s_coarse, 1);
  EXPECT_EQ(s_fine, 1);
  EXPECT_NEAR(exact, exact_fine, 1e-11);  // the exact flow does not depend on its step
  EXPECT_LT(std::fabs(fine - exact), 2e-8);
  EXPECT_LT(std::fabs(fine - exact), 0.2 * std::fabs(coarse - exact));
}

TEST(Plant1P, SubstepsLandExactlyOnTheTick) {
  // A tick that is not a multiple of the step: the last step is shortened, no time is lost.
  Plant1PParams p = params(Integrator::kExact);
  p.L_0 = 100.0;
  Plant1P a(p, 3e-4), b(p, 1e-4);
  a.set_state(0, 0);
  b.set_state(0, 0);
  for (int k = 0; k < 100; ++k) {
    a.advance(1.0, 1e-3);
    b.advance(1.0, 1e-3);
  }
  EXPECT_NEAR(a.L_A(), b.L_A(), 1e-12);
}

}  // namespace
