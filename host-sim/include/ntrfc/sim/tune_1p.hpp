// k_F tuning for the 1P device (paper Sec. 3.2, Figs. 5 and Eq. 10): sweep k_F, measure the
// contact-force response of the closed loop, minimise f = w_TS TS + w_PO PO + w_PW PW.
#pragma once

#include <vector>

#include "ntrfc/sim/run_1p.hpp"
#include "ntrfc/sim/stability_1p.hpp"

namespace ntrfc::sim {

struct TuneOptions {
  double kF_from = -0.2;    ///< sweep start (most negative)
  double kF_to = -0.001;    ///< sweep end (closest to zero); both < 0, log-spaced
  int count = 300;
  int refine = 40;          ///< extra points between the best grid point's neighbours
  double w_ts = 75, w_po = 1, w_pw = 3;  ///< Eq. 10 weights
  double duration_s = 0;    ///< run length; 0 keeps the scenario's
  int threads = 2;
};

struct TunePoint {
  double k_F = 0;
  Summary1P run;                 ///< firmware closed loop, the scenario's input
  ResponseMetrics linear;        ///< Eq. 6 linear model, step input from rest in contact
  double objective = 0;          ///< Eq. 10 on `run`; +inf if it did not settle
  RouthViolation routh = RouthViolation::kNone;
  double max_pole_re = 0;        ///< largest real part of the Eq. 6 roots
};

struct TuneResult {
  std::vector<TunePoint> points;  ///< the grid, then the refinement, sorted by k_F
  int best = -1;                  ///< index of the minimum objective
  std::vector<Interval> stable_set;  ///< Routh-Hurwitz, closed form
  int routh_root_disagreements = 0;  ///< grid points where Eq. 9 and the roots disagree
};

TuneResult tune_1p(const Scenario1P& base, const TuneOptions& opt);

double objective(const ResponseMetrics& m, const TuneOptions& opt);

}  // namespace ntrfc::sim
