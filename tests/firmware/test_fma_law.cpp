// The FMA laws (firmware/include/ntrfc/ntrfc_law.hpp): the shaped law keeps the NTRFC's promises
// (free motion exactly the operator's rate, steady contact exactly s xdot_C / K_F, continuity, the
// damping within its cap) in double, float and Q11.20; its parameters are refused out of range;
// the controller reads the measured twist only when the law needs it, and a hold forgets the
// last wrench (no force-rate kick after it).
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ntrfc/controller.hpp"
#include "ntrfc/fixed.hpp"
#include "ntrfc/identity_kinematics.hpp"
#include "ntrfc/ntrfc_law.hpp"

namespace {

using namespace ntrfc;

template <class S>
NtrfcLawParams<S, 3> shaped() {
  NtrfcLawParams<S, 3> p;
  p.K_F << S(-0.0225), S(-0.01), S(-0.05);
  p.rate_scale << S(1), S(2), S(0.5);
  p.law = FmaLaw::kShaped;
  p.boost = S(2);
  p.boost_rate.setConstant(S(0.01));
  p.tau_d_s = S(0.01);
  p.damping_cap = S(10);
  return p;
}

template <class S>
double d(S x) { return static_cast<double>(x); }

template <class S>
class FmaLawT : public ::testing::Test {};
using Scalars = ::testing::Types<double, float, Q20>;
TYPED_TEST_SUITE(FmaLawT, Scalars);

TYPED_TEST(FmaLawT, FreeMotionIsTheOperatorsRateExactly) {
  using S = TypeParam;
  using V = Cartesian<S, 3>;
  NtrfcLaw<S, 3> law;
  ASSERT_TRUE(law.configure(shaped<S>(), S(0.001)));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int k = 0; k < 200; ++k) {
    V xdot_C, xdot_A;
    for (int i = 0; i < 3; ++i) {
      xdot_C(i) = S(u(rng));
      xdot_A(i) = S(u(rng));  // whatever the arm does, no force: no FMA
    }
    const auto r = law.step(xdot_C, V::Zero(), xdot_A);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(d(r.xdot_M(i)), d(shaped<S>().rate_scale(i) * xdot_C(i))) << k << " " << i;
      EXPECT_EQ(d(r.xdot_F(i)), 0.0);
    }
  }
}

TYPED_TEST(FmaLawT, SteadyContactRestsAtTheRateOverK_F) {
  using S = TypeParam;
  using V = Cartesian<S, 3>;
  NtrfcLaw<S, 3> law;
  const auto p = shaped<S>();
  ASSERT_TRUE(law.configure(p, S(0.001)));
  V xdot_C(S(0.1), S(-0.05), S(0.02));
  V F;  // the steady force of Eq. 8: s xdot_C / K_F
  for (int i = 0; i < 3; ++i) F(i) = S(d(p.rate_scale(i)) * d(xdot_C(i)) / d(p.K_F(i)));
  for (int k = 0; k < 5; ++k) {
    const auto r = law.step(xdot_C, F, V::Zero());
    const double tol = std::is_same_v<S, double> ? 1e-15 : std::is_same_v<S, float> ? 1e-7 : 4e-6;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(d(r.xdot_M(i)), 0.0, tol) << k << " " << i;
  }
}

TYPED_TEST(FmaLawT, ContinuousAndTheDampingWithinItsCap) {
  using S = TypeParam;
  using V = Cartesian<S, 3>;
  const auto p = shaped<S>();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 300; ++k) {
    V xdot_C, F0, F1, xdot_A;
    for (int i = 0; i < 3; ++i) {
      xdot_C(i) = S(0.1 * u(rng));
      F0(i) = S(5 * u(rng));
      F1(i) = S(d(F0(i)) + 0.5 * u(rng));
      xdot_A(i) = S(0.05 * u(rng));
    }
    NtrfcLaw<S, 3> a, b;
    a.configure(p, S(0.001));
    b.configure(p, S(0.001));
    a.step(xdot_C, F0, xdot_A);
    b.step(xdot_C, F0, xdot_A);
    const auto ra = a.step(xdot_C, F1, xdot_A);
    // The damping alone is the difference between the law with and without the last wrench's memory.
    NtrfcLaw<S, 3> fresh;
    fresh.configure(p, S(0.001));
    const auto r0 = fresh.step(xdot_C, F1, xdot_A);
    for (int i = 0; i < 3; ++i) {
      const double damping = d(r0.xdot_M(i)) - d(ra.xdot_M(i));
      EXPECT_LE(std::fabs(damping), d(p.damping_cap) * std::fabs(d(xdot_A(i))) + 1e-5) << k << " " << i;
    }
    // Lipschitz in the wrench: a small change of F moves xdot_M by a bounded amount.
    V F2 = F1;
    F2(0) = S(d(F1(0)) + 1e-3);
    const auto rb = b.step(xdot_C, F2, xdot_A);
    // |d xdot_M / d F| <= |K_F| (1 + beta) (1 + tau_d/T (1 + beta)) + beta |K_F e| / v_0 with e bounded here.
    EXPECT_LT(std::fabs(d(rb.xdot_M(0)) - d(ra.xdot_M(0))), 1e-3 * 30) << k;
  }
}

// The floor d_0 and the window n (the 6-dof corner's damping): on a standing arm (xdot_A = 0) the
// damping acts on a force ramp, as mu K_F tau_d times the rate over the last n ticks, clamped at
// d_0; free motion and steady contact stay exact once the window has seen them.
template <class S>
NtrfcLawParams<S, 3> floored() {
  auto p = shaped<S>();
  p.damping_cap = S(0);  // nothing from the measured speed: the floor alone
  p.damping_floor << S(0.01), S(0.001), S(0);
  p.tau_d_s = S(0.5);
  p.rate_window_ticks = 20;
  return p;
}

TYPED_TEST(FmaLawT, TheFloorDampsAStandingArmOverTheWindow) {
  using S = TypeParam;
  using V = Cartesian<S, 3>;
  const auto p = floored<S>();
  NtrfcLaw<S, 3> law, undamped;
  ASSERT_TRUE(law.configure(p, S(0.001)));
  auto q = p;
  q.damping_floor.setZero();
  ASSERT_TRUE(undamped.configure(q, S(0.001)));
  EXPECT_FALSE(law.uses_measured_twist());  // the floor needs no twist
  const V xdot_C(S(0.05), S(0.05), S(0.05));
  const double ramp_N_per_tick = 0.0002;  // 0.2 N/s: the floor binds on axis 1, not on axis 0
  int clamped_ticks = 0, free_ticks = 0;  // the floor binding, and not
  for (int k = 0; k < 60; ++k) {
    const V F = V::Constant(S(-1.0 - ramp_N_per_tick * k));  // pushing back harder each tick
    const auto r = law.step(xdot_C, F, V::Zero());
    const auto r0 = undamped.step(xdot_C, F, V::Zero());
    const int seen = k < p.rate_window_ticks ? k : p.rate_window_ticks;  // ticks of history the window has
    for (int i = 0; i < 3; ++i) {
      const double damping = d(r0.xdot_M(i)) - d(r.xdot_M(i));
      const double fma = std::fabs(d(p.K_F(i)) * d(F(i)));
      const double mu = 1 + d(p.boost) * fma / (fma + d(p.boost_rate(i)));
      // mu K_F tau_d (F[k] - F[k-n]) / (n T), the rate over what the window has seen
      const double want = mu * d(p.K_F(i)) * d(p.tau_d_s) * (-ramp_N_per_tick * seen) / (p.rate_window_ticks * 0.001);
      const double cap = d(p.damping_floor(i));
      const double clamped = want > cap ? cap : (want < -cap ? -cap : want);
      if (cap > 0 && seen > 0) ++(std::fabs(want) > cap ? clamped_ticks : free_ticks);
      // Q11.20 holds K_F (F[k] - F[k-n]) here in some 100 LSBs of 2^-20: a few per cent.
      const double tol = std::is_same_v<S, Q20> ? 0.08 * std::fabs(clamped) + 2e-5 : 1e-6;
      EXPECT_NEAR(damping, clamped, tol) << k << " " << i;
    }
  }
  EXPECT_GT(clamped_ticks, 0);  // both cases were exercised
  EXPECT_GT(free_ticks, 0);
}

TYPED_TEST(FmaLawT, WithTheFloorFreeMotionAndSteadyContactStayExact) {
  using S = TypeParam;
  using V = Cartesian<S, 3>;
  const auto p = floored<S>();
  NtrfcLaw<S, 3> law;
  ASSERT_TRUE(law.configure(p, S(0.001)));
  const V xdot_C(S(0.1), S(-0.05), S(0.02));
  V F;
  for (int i = 0; i < 3; ++i) F(i) = S(d(p.rate_scale(i)) * d(xdot_C(i)) / d(p.K_F(i)));
  // A contact, then its release: once the window holds only zero force, free motion is exact.
  for (int k = 0; k < 30; ++k) law.step(xdot_C, F, V::Zero());
  for (int k = 0; k < 3 * p.rate_window_ticks; ++k) {
    const auto r = law.step(xdot_C, V::Zero(), V::Zero());
    if (k < p.rate_window_ticks) continue;  // the release is still in the window (F_M n ticks ago)
    for (int i = 0; i < 3; ++i) EXPECT_EQ(d(r.xdot_M(i)), d(p.rate_scale(i) * xdot_C(i))) << k << " " << i;
  }
  // Steady contact: once the window holds only the steady force, xdot_M = 0.
  for (int k = 0; k < 3 * p.rate_window_ticks; ++k) {
    const auto r = law.step(xdot_C, F, V::Zero());
    if (k < p.rate_window_ticks) continue;
    const double tol = std::is_same_v<S, double> ? 1e-15 : std::is_same_v<S, float> ? 1e-7 : 4e-6;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(d(r.xdot_M(i)), 0.0, tol) << k << " " << i;
  }
}

TYPED_TEST(FmaLawT, ThePaperLawIsTheFreeFunction) {
  using S = TypeParam;
  using V = Cartesian<S, 3>;
  auto p = shaped<S>();
  p.law = FmaLaw::kPaper;
  NtrfcLaw<S, 3> law;
  ASSERT_TRUE(law.configure(p, S(0.001)));
  EXPECT_FALSE(law.uses_measured_twist());
  const V xdot_C(S(0.1), S(0.02), S(-0.03)), F(S(-3), S(1), S(0.5));
  const auto r = law.step(xdot_C, F, V::Constant(S(0.1)));
  const auto e = ntrfc_law(p, xdot_C, F);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(d(r.xdot_M(i)), d(e.xdot_M(i)));
}

TEST(FmaLaw, ParametersOutOfRangeAreRefused) {
  using P = NtrfcLawParams<double, 3>;
  EXPECT_TRUE(shaped<double>().valid());
  const struct {
    const char* what;
    void (*mutate)(P&);
  } cases[] = {
      {"negative boost", [](P& p) { p.boost = -1; }},
      {"zero boost rate", [](P& p) { p.boost_rate(1) = 0; }},
      {"NaN boost rate", [](P& p) { p.boost_rate(2) = std::nan(""); }},
      {"negative tau_d", [](P& p) { p.tau_d_s = -0.01; }},
      {"negative cap", [](P& p) { p.damping_cap = -1; }},
      {"infinite cap", [](P& p) { p.damping_cap = INFINITY; }},
      {"unknown law", [](P& p) { p.law = static_cast<FmaLaw>(7); }},
      {"negative floor", [](P& p) { p.damping_floor(1) = -0.01; }},
      {"NaN floor", [](P& p) { p.damping_floor(0) = std::nan(""); }},
      {"zero window", [](P& p) { p.rate_window_ticks = 0; }},
      {"window beyond the history", [](P& p) { p.rate_window_ticks = P::kMaxRateWindow + 1; }},
  };
  for (const auto& c : cases) {
    P p = shaped<double>();
    c.mutate(p);
    EXPECT_FALSE(p.valid()) << c.what;
    NtrfcLaw<double, 3> law;
    EXPECT_FALSE(law.configure(p, 0.001)) << c.what;
  }
}

TEST(FmaLaw, AHoldForgetsTheLastWrench) {
  // Through the controller: a step in F across a supervisor hold gives no force-rate kick.
  using C = NtrfcController<double, IdentityKinematics<double, 1>>;
  C::Params p;
  p.dt_s = 0.001;
  p.law.K_F(0) = -0.0225;
  p.law.law = FmaLaw::kShaped;
  p.law.boost = 2;
  p.law.tau_d_s = 0.01;
  p.law.damping_cap = 10;
  p.servo.kP(0) = 500;
  p.servo.kD(0) = 75;
  auto run = [&](bool hold_between) {
    C c;
    EXPECT_EQ(c.configure(p), ConfigStatus::kOk);
    c.reset(C::JointVec::Zero());
    C::Inputs in;
    in.master_ok = in.ft_ok = in.joints_ok = true;
    in.xdot_C(0) = 0.1;
    in.thetadot_A(0) = 0.1;
    C::Outputs out;
    in.F_S(0) = 0;
    c.step(in, out);
    if (hold_between) {
      in.hold = true;
      c.step(in, out);
      in.hold = false;
    }
    in.F_S(0) = -4;
    c.step(in, out);
    return out.xdot_M(0);
  };
  const double mu = 1 + 2 * (0.0225 * 4) / (0.0225 * 4 + 0.01);
  EXPECT_NEAR(run(true), mu * (0.1 - 0.0225 * 4), 1e-12);  // no damping term after the hold
  EXPECT_LT(run(false), run(true) - 0.1);                  // without one, the rise of F is damped
}

}  // namespace
