#include "ntrfc/sim/tune_1p.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

namespace ntrfc::sim {

double objective(const ResponseMetrics& m, const TuneOptions& opt) {
  if (!m.settled) return std::numeric_limits<double>::infinity();
  return opt.w_ts * m.ts_s + opt.w_po * m.overshoot_pct + opt.w_pw * m.wiggle_pct;
}

namespace {

void evaluate(const Scenario1P& base, const TuneOptions& opt, std::vector<TunePoint>& pts) {
  const Linear1PParams lp = base.linear();
  const double dt = base.dt_s();
  auto work = [&](size_t begin, size_t stride) {
    std::vector<double> f;
    for (size_t i = begin; i < pts.size(); i += stride) {
      TunePoint& p = pts[i];
      Scenario1P s = base;
      s.k_F = p.k_F;
      p.run = run_1p_force(s, f);
      p.objective = objective(p.run.metrics, opt);
      p.routh = routh_check(lp, p.k_F);
      double re = -std::numeric_limits<double>::infinity();
      for (const auto& r : roots(contact_char_poly(lp, p.k_F))) re = std::max(re, r.real());
      p.max_pole_re = re;
      const int n = static_cast<int>(std::lround(s.duration_s / dt));
      p.linear = response_metrics(linear_contact_step(lp, p.k_F, s.op.rate_mps, dt, n), dt, 0);
    }
  };
  const size_t nt = static_cast<size_t>(std::max(1, opt.threads));
  std::vector<std::thread> pool;
  for (size_t t = 1; t < nt; ++t) pool.emplace_back(work, t, nt);
  work(0, nt);
  for (auto& th : pool) th.join();
}

std::vector<double> log_grid(double from, double to, int n) {
  std::vector<double> g;
  const double a = std::log(-from), b = std::log(-to);
  for (int i = 0; i < n; ++i) {
    const double u = n == 1 ? 0.0 : static_cast<double>(i) / (n - 1);
    g.push_back(-std::exp(a + (b - a) * u));
  }
  return g;
}

int argmin(const std::vector<TunePoint>& pts) {
  int best = -1;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!std::isfinite(pts[i].objective)) continue;
    if (best < 0 || pts[i].objective < pts[static_cast<size_t>(best)].objective) best = static_cast<int>(i);
  }
  return best;
}

}  // namespace

TuneResult tune_1p(const Scenario1P& base_in, const TuneOptions& opt) {
  Scenario1P base = base_in;
  if (opt.duration_s > 0) base.duration_s = opt.duration_s;
  TuneResult res;
  res.stable_set = stable_kF_set(base.linear());

  for (double k : log_grid(opt.kF_from, opt.kF_to, opt.count)) res.points.push_back({k, {}, {}, 0, {}, 0});
  evaluate(base, opt, res.points);
  for (const auto& p : res.points) {
    const bool routh_ok = p.routh == RouthViolation::kNone;
    if (routh_ok != (p.max_pole_re < 0)) ++res.routh_root_disagreements;
  }

  // Refine between the best grid point's neighbours.
  int best = argmin(res.points);
  if (best >= 0 && opt.refine > 0) {
    const size_t b = static_cast<size_t>(best);
    const double lo = res.points[b > 0 ? b - 1 : b].k_F;
    const double hi = res.points[b + 1 < res.points.size() ? b + 1 : b].k_F;
    std::vector<TunePoint> extra;
    for (double k : log_grid(lo, hi, opt.refine + 2)) {
      if (k != lo && k != hi) extra.push_back({k, {}, {}, 0, {}, 0});
    }
    evaluate(base, opt, extra);
    res.points.insert(res.points.end(), extra.begin(), extra.end());
    std::sort(res.points.begin(), res.points.end(),
              [](const TunePoint& x, const TunePoint& y) { return x.k_F < y.k_F; });
  }
  res.best = argmin(res.points);
  return res;
}

}  // namespace ntrfc::sim
