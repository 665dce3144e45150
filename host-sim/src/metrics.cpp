#include "ntrfc/sim/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace ntrfc::sim {

ResponseMetrics response_metrics(const std::vector<double>& y, double dt_s, size_t i0,
                                 const MetricOptions& opt) {
  ResponseMetrics m;
  const size_t n = y.size();
  if (i0 + 2 >= n) return m;
  const size_t win = std::max<size_t>(1, static_cast<size_t>(std::lround(opt.final_window_s / dt_s)));
  const size_t w0 = n > win && n - win > i0 ? n - win : i0;
  double sum = 0;
  for (size_t i = w0; i < n; ++i) sum += y[i];
  m.final_value = sum / static_cast<double>(n - w0);
  if (!std::isfinite(m.final_value) || m.final_value == 0.0) return m;

  const double f = m.final_value;
  double max_dev_final = 0;
  for (size_t i = w0; i < n; ++i) max_dev_final = std::max(max_dev_final, std::fabs(y[i] / f - 1.0));
  m.settled = max_dev_final <= opt.band;

  // TS: the first sample after the last one outside the band.
  size_t last_out = i0;
  bool any_out = false;
  double r_max = -INFINITY;
  for (size_t i = i0; i < n; ++i) {
    const double r = y[i] / f;
    if (!std::isfinite(r)) return ResponseMetrics{};
    r_max = std::max(r_max, r);
    if (std::fabs(r - 1.0) > opt.band) {
      last_out = i;
      any_out = true;
    }
  }
  m.ts_s = any_out ? static_cast<double>(last_out + 1 - i0) * dt_s : 0.0;
  m.overshoot_pct = 100.0 * std::max(0.0, r_max - 1.0);

  // Extrema of r with hysteresis: a peak (trough) counts once r has fallen (risen) from it by
  // more than opt.wiggle_hysteresis, so numerical noise cannot register as a cycle.
  int dir = 1;  // the response starts rising from 0
  double cand = y[i0] / f;
  double prev_extremum = NAN;
  double wiggle = 0;
  for (size_t i = i0 + 1; i < n; ++i) {
    const double r = y[i] / f;
    const bool reversed = dir > 0 ? cand - r > opt.wiggle_hysteresis : r - cand > opt.wiggle_hysteresis;
    if (reversed) {
      if (std::isfinite(prev_extremum)) wiggle = std::max(wiggle, std::fabs(cand - prev_extremum));
      prev_extremum = cand;
      dir = -dir;
      cand = r;
    } else if (dir > 0 ? r > cand : r < cand) {
      cand = r;
    }
  }
  m.wiggle_pct = 100.0 * wiggle;
  return m;
}

bool decays(const std::vector<double>& y, size_t i0, double y_target, double ratio) {
  const size_t n = y.size();
  if (i0 + 8 > n) return false;
  const size_t q = (n - i0) / 4;
  double first = 0, last = 0;
  for (size_t i = i0; i < i0 + q; ++i) first = std::max(first, std::fabs(y[i] - y_target));
  for (size_t i = n - q; i < n; ++i) {
    if (!std::isfinite(y[i])) return false;
    last = std::max(last, std::fabs(y[i] - y_target));
  }
  return last < ratio * first;
}

}  // namespace ntrfc::sim
