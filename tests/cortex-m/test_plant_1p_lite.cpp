// The Cortex-M self-test's 1P plant (board/cortex-m/include/ntrfc/cm/plant_1p_lite.hpp) against
// host-sim's Plant1P, in a PD loop that drives the device into the wall and holds it there.
#include <cmath>

#include <gtest/gtest.h>

#include "ntrfc/cm/plant_1p_lite.hpp"
#include "ntrfc/sim/plant_1p.hpp"

namespace {

struct Max {
  double dL = 0, df = 0;
  bool contacted = false;
};

Max compare(ntrfc::sim::Integrator integrator) {
  ntrfc::sim::Plant1PParams hp;  // the paper's device and wall (the defaults of both)
  hp.integrator = integrator;
  ntrfc::sim::Plant1P host(hp, 1e-4);
  ntrfc::cm::Plant1PLite lite(ntrfc::cm::Plant1PLiteParams{}, 1e-4);
  host.set_state(0.0, 0.0);
  lite.set_state(0.0, 0.0);
  Max m;
  for (int k = 0; k < 3000; ++k) {
    // PD towards 0.11 m, 1 cm into the wall; each plant's force from its own state.
    const double f_host = 500.0 * (0.11 - host.L_A()) - 75.0 * host.Ldot_A();
    const double f_lite = 500.0 * (0.11 - lite.L_A()) - 75.0 * lite.Ldot_A();
    host.advance(f_host, 1e-3);
    lite.advance(f_lite, 1e-3);
    m.dL = std::fmax(m.dL, std::fabs(host.L_A() - lite.L_A()));
    m.df = std::fmax(m.df, std::fabs(host.contact_force() - lite.contact_force()));
    m.contacted = m.contacted || lite.in_contact();
    EXPECT_EQ(host.in_contact(), lite.in_contact()) << "tick " << k;
  }
  return m;
}

TEST(Plant1PLite, MatchesHostSimRk4) {
  const Max m = compare(ntrfc::sim::Integrator::kRk4);
  EXPECT_TRUE(m.contacted);
  EXPECT_LT(m.dL, 1e-12);
  EXPECT_LT(m.df, 1e-9);
}

TEST(Plant1PLite, MatchesTheExactIntegrator) {
  const Max m = compare(ntrfc::sim::Integrator::kExact);
  EXPECT_TRUE(m.contacted);
  EXPECT_LT(m.dL, 1e-6);   // m, over 3 s with contact
  EXPECT_LT(m.df, 1e-3);   // N, of ~4.5 N
}

TEST(Plant1PLite, RestsAgainstTheWallAtTheSpringForce) {
  ntrfc::cm::Plant1PLite lite(ntrfc::cm::Plant1PLiteParams{}, 1e-4);
  lite.set_state(0.1, 0.0);
  for (int k = 0; k < 40000; ++k) lite.advance(5.0, 1e-3);  // push 5 N for 40 s (zeta = 0.02: slow to ring down)
  EXPECT_NEAR(lite.contact_force(), -5.0, 1e-6);
  EXPECT_NEAR(lite.L_A(), 0.1 + 5.0 / 1000.0, 1e-9);
}

}  // namespace
