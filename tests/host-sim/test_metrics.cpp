#include "ntrfc/sim/metrics.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace {

using ntrfc::sim::decays;
using ntrfc::sim::response_metrics;

std::vector<double> sample(double (*f)(double), double dt, double T, double scale = 1.0) {
  std::vector<double> y;
  for (int i = 0; i * dt < T; ++i) y.push_back(scale * f(i * dt));
  return y;
}

TEST(Metrics, FirstOrderSettlesAtLn50Tau) {
  // 1 - e^{-t/tau} enters the 2% band at tau ln 50 and never overshoots or wiggles.
  const auto y = sample([](double t) { return 1 - std::exp(-t / 0.2); }, 1e-4, 5);
  const auto m = response_metrics(y, 1e-4, 0);
  EXPECT_TRUE(m.settled);
  EXPECT_NEAR(m.ts_s, 0.2 * std::log(50.0), 2e-4);
  EXPECT_LT(m.overshoot_pct, 1e-6);  // the final-window mean sits a hair below 1
  EXPECT_EQ(m.wiggle_pct, 0.0);
}

TEST(Metrics, SecondOrderOvershootAndWiggleMatchTheClosedForm) {
  // Underdamped step, zeta = 0.5: overshoot e^{-pi zeta/sqrt(1-zeta^2)}, first trough
  // 1 - overshoot^2; the largest one-cycle peak-to-peak is peak - trough.
  auto f = [](double t) {
    const double z = 0.5, wn = 10, wd = wn * std::sqrt(1 - z * z);
    return 1 - std::exp(-z * wn * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t));
  };
  const auto y = sample(f, 1e-4, 5, -4.0);  // a negative force, as f_M in contact
  const auto m = response_metrics(y, 1e-4, 0);
  const double os = std::exp(-M_PI * 0.5 / std::sqrt(0.75));
  EXPECT_NEAR(m.final_value, -4.0, 1e-9);
  EXPECT_NEAR(m.overshoot_pct, 100 * os, 1e-3);
  EXPECT_NEAR(m.wiggle_pct, 100 * (os + os * os), 1e-3);
}

TEST(Metrics, WiggleWithoutOvershoot) {
  // Rises to 0.6, dips to 0.5, rises to 1 and holds: 0% overshoot, 10% wiggle.
  std::vector<double> y;
  for (int i = 0; i <= 600; ++i) y.push_back(i / 1000.0);
  for (int i = 1; i <= 100; ++i) y.push_back(0.6 - i / 1000.0);
  for (int i = 1; i <= 500; ++i) y.push_back(0.5 + i / 1000.0);
  for (int i = 0; i < 2000; ++i) y.push_back(1.0);
  const auto m = response_metrics(y, 1e-3, 0);
  EXPECT_EQ(m.overshoot_pct, 0.0);
  EXPECT_NEAR(m.wiggle_pct, 10.0, 1e-9);
  EXPECT_NEAR(m.ts_s, 1.181, 1.5e-3);  // r reaches 0.98 at sample 1180 (0.5 + 0.48)
}

TEST(Metrics, NoiseBelowTheHysteresisIsNotACycle) {
  auto y = sample([](double t) { return 1 - std::exp(-t / 0.2); }, 1e-3, 5);
  for (size_t i = 0; i < y.size(); ++i) y[i] += (i % 2 ? 1e-5 : -1e-5);
  EXPECT_EQ(response_metrics(y, 1e-3, 0).wiggle_pct, 0.0);
}

TEST(Metrics, StartsAtTheContactSample) {
  std::vector<double> y(1000, 0.0);  // free motion: no force
  for (int i = 0; i < 4000; ++i) y.push_back(1 - std::exp(-i * 1e-3 / 0.2));
  const auto m = response_metrics(y, 1e-3, 1000);
  EXPECT_NEAR(m.ts_s, 0.2 * std::log(50.0), 2e-3);
}

TEST(Metrics, GrowingOscillationNeitherSettlesNorDecays) {
  const auto y = sample([](double t) { return 1 + 0.1 * std::exp(t) * std::sin(20 * t); }, 1e-3, 5);
  EXPECT_FALSE(response_metrics(y, 1e-3, 0).settled);
  EXPECT_FALSE(decays(y, 0, 1.0));
  const auto d = sample([](double t) { return 1 + std::exp(-t) * std::sin(20 * t); }, 1e-3, 5);
  EXPECT_TRUE(decays(d, 0, 1.0));
}

}  // namespace
