// Transient metrics of a contact-force response (docs/metrics.md gives the exact definitions).
//
// The response y(t) is read from t0 (the time of contact) on and normalised by its final value:
// r(t) = y(t) / y_final, so r rises from 0 towards 1 whatever the sign of the force.
//   y_final      mean of y over the final window (the last `final_window_s` of the record)
//   settled      max |r - 1| over the final window <= band
//   TS           time from t0 until r last leaves the band 1 +- band (+-2%), s
//   overshoot    100 max(0, max r - 1), %
//   wiggle       100 max |r(e_i) - r(e_i+1)| over consecutive local extrema e_i, e_i+1 of r:
//                the largest one-cycle peak-to-peak amplitude over the final value, % (the
//                paper's definition); 0 for a monotone response. An extremum counts once r
//                has reversed from it by more than 0.1% of the final value (hysteresis).
#pragma once

#include <cstddef>
#include <vector>

namespace ntrfc::sim {

struct ResponseMetrics {
  bool settled = false;
  double final_value = 0;
  double ts_s = 0;
  double overshoot_pct = 0;
  double wiggle_pct = 0;
};

struct MetricOptions {
  double band = 0.02;
  double final_window_s = 0.1;
  double wiggle_hysteresis = 1e-3;  ///< reversal (fraction of the final value) that makes an extremum
};

/// y sampled every dt_s, y[0] at t = 0; the response starts at sample i0 (the contact).
ResponseMetrics response_metrics(const std::vector<double>& y, double dt_s, std::size_t i0,
                                 const MetricOptions& opt = {});

/// Decay check: the largest |y - y_target| over the last quarter of the response (from i0) is
/// below `ratio` times the largest over its first quarter. A growing or sustained oscillation
/// fails it.
bool decays(const std::vector<double>& y, std::size_t i0, double y_target, double ratio = 0.5);

}  // namespace ntrfc::sim
