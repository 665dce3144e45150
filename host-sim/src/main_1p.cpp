// ntrfc-1p: the paper's 1-dof 1P device under NTRFC, on the host.
//
//   ntrfc-1p run SCENARIO [--json] [--csv FILE] [--section.field=value ...]
//   ntrfc-1p tune SCENARIO [--kF-from=K] [--kF-to=K] [--count=N] [--refine=N]
//                 [--weights=TS,PO,PW] [--duration=S] [--threads=N] [--csv FILE] [--json]
//                 [--section.field=value ...]
//   ntrfc-1p paper --scenarios DIR --out DIR [--json]
//   ntrfc-1p envsweep SCENARIO [--csv FILE] [--traces FILE] [--json] [--section.field=value ...]
//                 the scenario against walls from k_E = 1e2 to 1e5 N/m (c_E = k_E/1000): a table
//
// Exit status: 0 done, 2 bad input (one line on stderr naming the file, the field and the
// reason; no output file written), 1 an output could not be written.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ntrfc/config/cli.hpp"
#include "ntrfc/sim/envsweep_1p.hpp"
#include "ntrfc/sim/report_io.hpp"
#include "ntrfc/sim/run_1p.hpp"
#include "ntrfc/sim/scenario_1p.hpp"
#include "ntrfc/sim/stability_1p.hpp"
#include "ntrfc/sim/tune_1p.hpp"

using namespace ntrfc::sim;
using ntrfc::FmaLaw;
using json = nlohmann::ordered_json;  // the keys in the order written

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitIo = 1;

struct Args {
  std::string command, scenario, csv, out_dir, scenarios_dir, weights, traces;
  bool json = false;
  std::vector<std::string> overrides;
  TuneOptions tune;
};

/// A JSON number, or null for NaN/Inf.
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string trace_csv(const Trace1P& tr) {
  std::string s = "t_s,xdot_C_mps,xdot_F_mps,xdot_M_mps,L_C_m,L_A_m,f_M_N,f_A_N,contact\n";
  char b[256];
  for (size_t i = 0; i < tr.t_s.size(); ++i) {
    std::snprintf(b, sizeof b, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d\n", tr.t_s[i], tr.xdot_C[i],
                  tr.xdot_F[i], tr.xdot_M[i], tr.L_C[i], tr.L_A[i], tr.f_M[i], tr.f_A[i], tr.contact[i]);
    s += b;
  }
  return s;
}

json summary_json(const Scenario1P& s, const Summary1P& r) {
  return json{{"scenario", s.source},
              {"scalar", to_string(s.scalar)},
              {"k_F", num(s.k_F)},
              {"contacted", r.contacted},
              {"t_contact_s", num(r.contacted ? r.t_contact_s : NAN)},
              {"f_Mss_N", num(r.contacted ? r.f_Mss_N : NAN)},
              {"f_Mss_theory_N", num(r.f_Mss_theory_N)},
              {"x_ss_m", num(r.contacted ? r.x_ss_m : NAN)},
              {"x_ss_theory_m", num(r.x_ss_theory_m)},
              {"L_A_final_m", num(r.L_A_final_m)},
              {"ts_s", num(r.metrics.settled ? r.metrics.ts_s : NAN)},
              {"overshoot_pct", num(r.contacted ? r.metrics.overshoot_pct : NAN)},
              {"wiggle_pct", num(r.contacted ? r.metrics.wiggle_pct : NAN)},
              {"settled", r.metrics.settled},
              {"stable", r.stable},
              {"separations", r.separations},
              {"max_pull_N", num(r.max_pull_N)},
              {"held_ticks", r.held_ticks},
              {"fixed_overflows", r.fixed_overflows}};
}

void print_summary(const Scenario1P& s, const Summary1P& r) {
  std::printf("scenario          %s (%s core)\n", s.source.c_str(), to_string(s.scalar));
  std::printf("k_F               %.6g m/(N s)\n", s.k_F);
  if (!r.contacted) {
    std::printf("contact           none in %.3g s (final L_A %.6g m)\n", s.duration_s, r.L_A_final_m);
    return;
  }
  std::printf("contact at        %.3f s\n", r.t_contact_s);
  std::printf("f_Mss             %.6g N   (Eq. 8: %.6g N)\n", r.f_Mss_N, r.f_Mss_theory_N);
  std::printf("x_ss              %.6g m   (Eq. 8: %.6g m)\n", r.x_ss_m, r.x_ss_theory_m);
  std::printf("L_A final         %.6g m\n", r.L_A_final_m);
  if (r.metrics.settled) std::printf("TS (+-2%%)         %.3f s after contact\n", r.metrics.ts_s);
  else std::printf("TS (+-2%%)         not settled within the run\n");
  std::printf("overshoot         %.2f %%\n", r.metrics.overshoot_pct);
  std::printf("wiggle            %.2f %%\n", r.metrics.wiggle_pct);
  std::printf("stable            %s; separations %d; max pull %.3g N\n", r.stable ? "yes" : "NO",
              r.separations, r.max_pull_N);
}

std::string tune_csv(const TuneResult& t) {
  std::string s =
      "k_F,ts_s,overshoot_pct,wiggle_pct,settled,objective,f_Mss_N,stable,routh_stable,max_pole_re,"
      "linear_ts_s,linear_overshoot_pct,linear_wiggle_pct\n";
  char b[512];
  for (const auto& p : t.points) {
    std::snprintf(b, sizeof b, "%.9g,%s,%.6g,%.6g,%d,%s,%.9g,%d,%d,%.6g,%s,%.6g,%.6g\n", p.k_F,
                  csv_number(p.run.metrics.settled ? p.run.metrics.ts_s : NAN).c_str(),
                  p.run.metrics.overshoot_pct, p.run.metrics.wiggle_pct, p.run.metrics.settled ? 1 : 0,
                  csv_number(p.objective).c_str(), p.run.f_Mss_N, p.run.stable ? 1 : 0,
                  p.routh == RouthViolation::kNone ? 1 : 0, p.max_pole_re,
                  csv_number(p.linear.settled ? p.linear.ts_s : NAN).c_str(), p.linear.overshoot_pct,
                  p.linear.wiggle_pct);
    s += b;
  }
  return s;
}

ScenarioLoad load_or_report(const std::string& path, const std::vector<std::string>& overrides) {
  ScenarioLoad l = load_scenario_1p(path, overrides);
  if (!l.ok) std::fprintf(stderr, "%s\n", l.error.c_str());
  return l;
}

int cmd_run(const Args& a) {
  const ScenarioLoad l = load_or_report(a.scenario, a.overrides);
  if (!l.ok) return kExitBadInput;
  Trace1P tr;
  const Summary1P r = run_1p(l.scenario, a.csv.empty() ? nullptr : &tr);
  if (!a.csv.empty()) {
    const std::string err = write_file_atomic(a.csv, trace_csv(tr));
    if (!err.empty()) { std::fprintf(stderr, "%s\n", err.c_str()); return kExitIo; }
  }
  if (a.json) std::printf("%s\n", summary_json(l.scenario, r).dump().c_str());
  else print_summary(l.scenario, r);
  return 0;
}

void print_tune(const Scenario1P& s, const TuneResult& t) {
  std::printf("scenario          %s: k_E = %g N/m, c_E = %g N s/m\n", s.source.c_str(), s.plant.k_E, s.plant.c_E);
  std::printf("Routh-Hurwitz     stable for k_F in %s\n", format_intervals(t.stable_set).c_str());
  std::printf("cross-check       %d of %zu sweep points where Eq. 9 and the roots of Eq. 6 disagree\n",
              t.routh_root_disagreements, t.points.size());
  if (t.best < 0) { std::printf("optimum           none settled\n"); return; }
  const TunePoint& b = t.points[static_cast<size_t>(t.best)];
  std::printf("optimum k_F       %.5g m/(N s): TS %.3f s, overshoot %.2f %%, wiggle %.2f %%, f = %.2f\n", b.k_F,
              b.run.metrics.ts_s, b.run.metrics.overshoot_pct, b.run.metrics.wiggle_pct, b.objective);
}

int cmd_tune(const Args& a) {
  const ScenarioLoad l = load_or_report(a.scenario, a.overrides);
  if (!l.ok) return kExitBadInput;
  const TuneResult t = tune_1p(l.scenario, a.tune);
  if (!a.csv.empty()) {
    const std::string err = write_file_atomic(a.csv, tune_csv(t));
    if (!err.empty()) { std::fprintf(stderr, "%s\n", err.c_str()); return kExitIo; }
  }
  if (a.json) {
    json o{{"scenario", l.scenario.source},
           {"stable_set", format_intervals(t.stable_set)},
           {"routh_root_disagreements", t.routh_root_disagreements},
           {"points", t.points.size()}};
    if (t.best >= 0) {
      const TunePoint& b = t.points[static_cast<size_t>(t.best)];
      o["best_k_F"] = num(b.k_F);
      o["best_ts_s"] = num(b.run.metrics.ts_s);
      o["best_overshoot_pct"] = num(b.run.metrics.overshoot_pct);
      o["best_wiggle_pct"] = num(b.run.metrics.wiggle_pct);
      o["best_objective"] = num(b.objective);
    }
    std::printf("%s\n", o.dump().c_str());
  } else {
    print_tune(l.scenario, t);
  }
  return 0;
}

// ---- paper: the Sec. 3 reproduction ---------------------------------------------------------

struct Row {
  std::string quantity, paper, measured, note;
};

std::string f3(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// The most negative k_F of the sweep such that every swept k_F between it and 0 settles with
/// overshoot below 1%: the "useful" range (k_F*, 0). The paper does not define its useful range;
/// this is ours (docs/metrics.md).
double useful_kF_limit(const TuneResult& t) {
  double limit = 0;
  for (size_t i = t.points.size(); i-- > 0;) {  // from the k_F closest to 0 downwards
    const TunePoint& p = t.points[i];
    if (!p.run.metrics.settled || p.run.metrics.overshoot_pct >= 1.0) break;
    limit = p.k_F;
  }
  return limit;
}

int cmd_paper(const Args& a) {
  const std::string soft_path = a.scenarios_dir + "/1p_paper.toml";
  const std::string stiff_path = a.scenarios_dir + "/1p_stiff.toml";
  const ScenarioLoad soft = load_or_report(soft_path, a.overrides);
  if (!soft.ok) return kExitBadInput;
  const ScenarioLoad stiff = load_or_report(stiff_path, a.overrides);
  if (!stiff.ok) return kExitBadInput;

  // Figs. 6: the example run, and the same for the stiff environment.
  Trace1P tr_soft, tr_stiff;
  const Summary1P r_soft = run_1p(soft.scenario, &tr_soft);
  const Summary1P r_stiff = run_1p(stiff.scenario, &tr_stiff);

  // Figs. 5: the sweeps (20 s runs, so that the slowest k_F of the sweep settles).
  TuneOptions topt = a.tune;
  if (topt.duration_s <= 0) topt.duration_s = 20;
  const TuneResult t_soft = tune_1p(soft.scenario, topt);
  const TuneResult t_stiff = tune_1p(stiff.scenario, topt);

  // Free motion: what kP = 500, kD = 75 give for a step of L_C (Eq. 3 and the firmware loop).
  const Scenario1P& s = soft.scenario;
  const double dt = s.dt_s(), step = 0.01, t_free = 3.0;
  const int n_free = static_cast<int>(std::lround(t_free / dt));
  const std::vector<double> y_lin = free_motion_step_linear(s.linear(), step, dt, n_free);
  const std::vector<double> y_fw = free_motion_step_firmware(s, step, t_free);
  MetricOptions fm;
  fm.final_window_s = 0.01;
  const ResponseMetrics m_lin = response_metrics(y_lin, dt, 0, fm);
  const ResponseMetrics m_fw = response_metrics(y_fw, dt, 0, fm);

  // Write every output before printing, so a failed write leaves no partial report.
  std::string free_csv = "t_s,L_A_linear_m,L_A_firmware_m\n";
  for (int i = 0; i < n_free && static_cast<size_t>(i) < y_fw.size(); ++i) {
    char b[128];
    std::snprintf(b, sizeof b, "%.6f,%.9g,%.9g\n", i * dt, y_lin[static_cast<size_t>(i)], y_fw[static_cast<size_t>(i)]);
    free_csv += b;
  }
  const std::pair<std::string, std::string> files[] = {
      {"fig6_soft.csv", trace_csv(tr_soft)}, {"fig6_stiff.csv", trace_csv(tr_stiff)},
      {"fig5_soft.csv", tune_csv(t_soft)},   {"fig5_stiff.csv", tune_csv(t_stiff)},
      {"free_motion.csv", free_csv},
  };
  for (const auto& [name, content] : files) {
    const std::string err = write_file_atomic(a.out_dir + "/" + name, content);
    if (!err.empty()) { std::fprintf(stderr, "%s\n", err.c_str()); return kExitIo; }
  }

  const TunePoint* bs = t_soft.best >= 0 ? &t_soft.points[static_cast<size_t>(t_soft.best)] : nullptr;
  const TunePoint* bh = t_stiff.best >= 0 ? &t_stiff.points[static_cast<size_t>(t_stiff.best)] : nullptr;
  const double u_soft = useful_kF_limit(t_soft), u_stiff = useful_kF_limit(t_stiff);
  auto ts = [](const ResponseMetrics& m) { return m.settled ? f3("%.2f s", m.ts_s) : std::string("not settled"); };
  auto pct = [](double v) { return f3("%.1f%%", v); };

  std::vector<Row> rows = {
      {"free motion, step of L_C: overshoot / TS", "6% / 0.25 s (spec)",
       pct(m_lin.overshoot_pct) + " / " + ts(m_lin), "Eq. 3 with kP = 500, kD = 75 (continuous)"},
      {"", "", pct(m_fw.overshoot_pct) + " / " + ts(m_fw), "firmware PD at 1 kHz"},
      {"f_Mss at k_F = -0.0225", "-4.44 N", f3("%.4f N", r_soft.f_Mss_N), "Eq. 8: " + f3("%.4f N", r_soft.f_Mss_theory_N)},
      {"x_ss at k_F = -0.0225", "0.00444 m", f3("%.6f m", r_soft.x_ss_m), "Eq. 8: " + f3("%.6f m", r_soft.x_ss_theory_m)},
      {"k_E = 1000: TS / PO / PW at k_F = -0.0225", "0.82 s / 0% / 0%",
       ts(r_soft.metrics) + " / " + pct(r_soft.metrics.overshoot_pct) + " / " + pct(r_soft.metrics.wiggle_pct),
       "the paper's optimum, run here"},
      {"k_E = 1000: optimum k_F (75 TS + PO + 3 PW)", "-0.0225", bs ? f3("%.4f", bs->k_F) : "none",
       bs ? "TS " + ts(bs->run.metrics) + ", PO " + pct(bs->run.metrics.overshoot_pct) + ", PW " +
                pct(bs->run.metrics.wiggle_pct) + ", f = " + f3("%.1f", bs->objective)
          : ""},
      {"k_E = 10000: TS / PO / PW at k_F = -0.0041", "2.30 s / 0% / 24.1%",
       ts(r_stiff.metrics) + " / " + pct(r_stiff.metrics.overshoot_pct) + " / " + pct(r_stiff.metrics.wiggle_pct),
       "the paper's optimum, run here"},
      {"k_E = 10000: optimum k_F", "-0.0041", bh ? f3("%.4f", bh->k_F) : "none",
       bh ? "TS " + ts(bh->run.metrics) + ", PO " + pct(bh->run.metrics.overshoot_pct) + ", PW " +
                pct(bh->run.metrics.wiggle_pct) + ", f = " + f3("%.1f", bh->objective)
          : ""},
      {"stable k_F (Routh-Hurwitz, Eq. 9)", "k_F < 0", format_intervals(t_soft.stable_set),
       "k_E = 1000; k_E = 10000: " + format_intervals(t_stiff.stable_set)},
      {"Eq. 9 vs roots of Eq. 6", "-", f3("%.0f disagreements", t_soft.routh_root_disagreements + t_stiff.routh_root_disagreements),
       f3("over %.0f sweep points", static_cast<double>(t_soft.points.size() + t_stiff.points.size()))},
      {"useful k_F range, soft / stiff", "7.3x", u_stiff < 0 ? f3("%.1fx", u_soft / u_stiff) : "-",
       "ours: widest (k_F*, 0) with PO < 1%: k_F* = " + f3("%.4f", u_soft) + " / " + f3("%.4f", u_stiff)},
      {"optimum k_F ratio, soft / stiff", "5.5x", bs && bh ? f3("%.1fx", bs->k_F / bh->k_F) : "-", ""},
  };

  if (a.json) {
    json rows_json = json::array();
    for (const Row& r : rows)
      rows_json.push_back({{"quantity", r.quantity}, {"paper", r.paper}, {"measured", r.measured}, {"note", r.note}});
    const json o{{"rows", rows_json}, {"soft", summary_json(soft.scenario, r_soft)}, {"stiff", summary_json(stiff.scenario, r_stiff)}};
    std::printf("%s\n", o.dump().c_str());
    return 0;
  }
  std::printf("NTRFC 1P device, paper Sec. 3 vs measured (outputs in %s/)\n\n", a.out_dir.c_str());
  std::printf("%-46s %-22s %-26s %s\n", "quantity", "paper", "measured", "note");
  std::printf("%-46s %-22s %-26s %s\n", std::string(46, '-').c_str(), std::string(22, '-').c_str(),
              std::string(26, '-').c_str(), "----");
  for (const Row& r : rows)
    std::printf("%-46s %-22s %-26s %s\n", r.quantity.c_str(), r.paper.c_str(), r.measured.c_str(), r.note.c_str());
  return 0;
}

/// The tune options' --weights=TS,PO,PW.
// The scenario against walls from soft to rigid, under both FMA laws (the paper's and the shaped
// law with the scenario's parameters): one row per law and k_E, the metrics after contact, the
// stability of the linear contact loop and the goals of issue 15.
int cmd_envsweep(const Args& a) {
  const ScenarioLoad l = load_or_report(a.scenario, a.overrides);
  if (!l.ok) return kExitBadInput;
  const Scenario1P& s = l.scenario;
  struct Sweep {
    FmaLaw law;
    std::vector<EnvSweepPoint> pts;
    std::vector<std::vector<double>> traces;
  };
  std::vector<Sweep> sweeps = {{FmaLaw::kPaper, {}, {}}, {FmaLaw::kShaped, {}, {}}};
  int disagreements = 0;
  for (Sweep& w : sweeps) {
    Scenario1P sl = s;
    sl.law = w.law;
    for (double k : envsweep_stiffnesses()) {
      w.traces.emplace_back();
      w.pts.push_back(envsweep_point(sl, k, &w.traces.back()));
      const ContactStability& st = w.pts.back().stability;
      disagreements += !st.continuous_agrees() + !st.discrete_agrees();
    }
  }
  auto law_name = [](FmaLaw law) { return law == FmaLaw::kPaper ? "paper" : "shaped"; };
  std::ostringstream csv;
  csv.precision(9);
  csv << "law,k_E,c_E,branch,kappa,routh,max_re_s,jury,max_abs_z,contacted,t_contact_s,ts_s,overshoot_pct,wiggle_pct,peak_force_N,"
         "impact_reference_N,first_force_N,wiggle_bound_pct,separations,f_ss_N,f_ss_theory_N,steady_error_pct,settled,goals_met\n";
  json rows = json::array();
  for (const Sweep& w : sweeps) {
    for (const auto& p : w.pts) {
      const auto& r = p.run;
      const auto& st = p.stability;
      csv << law_name(w.law) << ',' << p.k_E_N_per_m << ',' << p.c_E_Ns_per_m << ',' << to_string(st.law.branch) << ',' << p.kappa
          << ',' << st.routh << ',' << st.max_re_s << ',' << st.jury << ',' << st.max_abs_z << ',' << r.contacted << ','
          << r.t_contact_s << ',' << r.metrics.ts_s << ',' << r.metrics.overshoot_pct << ',' << r.metrics.wiggle_pct << ','
          << p.peak_force_N << ',' << p.impact_reference_N << ',' << p.first_force_N << ',' << p.wiggle_bound_pct << ','
          << r.separations << ',' << r.f_Mss_N << ',' << r.f_Mss_theory_N << ',' << p.steady_error_pct << ',' << r.metrics.settled
          << ',' << p.goals.met() << "\n";
      rows.push_back({{"law", law_name(w.law)}, {"k_E", p.k_E_N_per_m}, {"c_E", p.c_E_Ns_per_m}, {"branch", to_string(st.law.branch)},
                      {"kappa", num(p.kappa)}, {"routh", st.routh}, {"max_re_s", num(st.max_re_s)}, {"jury", st.jury},
                      {"max_abs_z", num(st.max_abs_z)}, {"contacted", r.contacted}, {"ts_s", num(r.metrics.ts_s)},
                      {"overshoot_pct", num(r.metrics.overshoot_pct)}, {"wiggle_pct", num(r.metrics.wiggle_pct)},
                      {"peak_force_N", num(p.peak_force_N)}, {"impact_reference_N", num(p.impact_reference_N)},
                      {"first_force_N", num(p.first_force_N)}, {"wiggle_bound_pct", num(p.wiggle_bound_pct)},
                      {"separations", r.separations}, {"f_ss_N", num(r.f_Mss_N)}, {"f_ss_theory_N", num(r.f_Mss_theory_N)},
                      {"steady_error_pct", num(p.steady_error_pct)}, {"settled", r.metrics.settled}, {"goals_met", p.goals.met()},
                      {"goals_missed", p.goals.missed()}});
    }
  }
  if (!a.csv.empty()) {
    const std::string err = write_file_atomic(a.csv, csv.str());
    if (!err.empty()) { std::fprintf(stderr, "%s\n", err.c_str()); return kExitIo; }
  }
  if (!a.traces.empty()) {  // t, then f_M per law and k_E (the plot's traces)
    std::ostringstream tr;
    tr.precision(9);
    tr << "t_s";
    for (const Sweep& w : sweeps)
      for (const auto& p : w.pts) tr << ",f_M_" << law_name(w.law) << "_kE_" << p.k_E_N_per_m;
    tr << "\n";
    const std::size_t n = sweeps.front().traces.front().size();
    for (std::size_t i = 0; i < n; ++i) {
      tr << static_cast<double>(i) * s.dt_s();
      for (const Sweep& w : sweeps)
        for (const auto& t : w.traces) tr << ',' << (i < t.size() ? t[i] : 0.0);
      tr << "\n";
    }
    const std::string err = write_file_atomic(a.traces, tr.str());
    if (!err.empty()) { std::fprintf(stderr, "%s\n", err.c_str()); return kExitIo; }
  }
  const json shaped_params = {{"boost", s.boost}, {"boost_rate", s.boost_rate_mps}, {"tau_d", s.tau_d_s}, {"damping_cap", s.damping_cap}};
  if (a.json) {
    std::printf("%s\n", json{{"scenario", s.source}, {"k_F", s.k_F}, {"shaped", shaped_params}, {"stability_disagreements", disagreements},
                             {"points", rows}}
                            .dump()
                            .c_str());
    return 0;
  }
  std::printf("1P against walls from soft to rigid (%s): k_F = %g m/(N s), approach %.3g m/s, c_E = k_E/1000, %g Hz\n", s.source.c_str(),
              s.k_F, s.op.rate_mps, s.control_rate_hz);
  for (const Sweep& w : sweeps) {
    if (w.law == FmaLaw::kPaper)
      std::printf("law paper: xdot_M = xdot_C - k_F f_M\n");
    else
      std::printf("law shaped: beta %g, v_0 %g m/s, tau_d %g s, gamma %g (docs/contact-transients.md)\n", s.boost, s.boost_rate_mps,
                  s.tau_d_s, s.damping_cap);
    std::printf("%9s %6s %6s %6s %9s %6s %7s %7s %7s %8s %7s %8s %9s %4s %9s %7s  %s\n", "k_E N/m", "branch", "kappa", "Routh", "Re s max",
                "Jury", "|z|max", "TS s", "PO %", "PW %", "peak N", "1-samp N", "PW bnd %", "sep", "f_ss N", "err %", "goals");
    for (const auto& p : w.pts) {
      const auto& r = p.run;
      const auto& st = p.stability;
      const std::string missed = p.goals.missed();
      std::printf("%9.0f %6s %6.2f %6s %9.3f %6s %7.5f %7.3f %7.2f %8.2f %7.3f %8.3f %9.2f %4d %9.4f %7.3f  %s\n", p.k_E_N_per_m,
                  to_string(st.law.branch), p.kappa, st.routh ? "stable" : "UNST", st.max_re_s, st.jury ? "stable" : "UNST",
                  st.max_abs_z, r.metrics.ts_s, r.metrics.overshoot_pct, r.metrics.wiggle_pct, p.peak_force_N, p.impact_reference_N,
                  p.wiggle_bound_pct, r.separations, r.f_Mss_N, p.steady_error_pct, missed.empty() ? "met" : ("missed: " + missed).c_str());
    }
  }
  std::printf("stability: %zu points, the continuous (Routh-Hurwitz) and discrete (Jury, %g Hz) verdicts against the roots: %d disagreements\n",
              2 * envsweep_stiffnesses().size(), s.control_rate_hz, disagreements);
  return 0;
}

bool parse_weights(const std::string& w, TuneOptions& t) {
  double v[3];
  std::stringstream ss(w);
  std::string part;
  int k = 0;
  while (std::getline(ss, part, ',') && k < 3) {
    char* end = nullptr;
    v[k] = std::strtod(part.c_str(), &end);
    if (part.empty() || !end || *end || !std::isfinite(v[k]) || v[k] < 0) return false;
    ++k;
  }
  if (k != 3 || std::getline(ss, part, ',')) return false;
  t.w_ts = v[0];
  t.w_po = v[1];
  t.w_pw = v[2];
  return true;
}

int bad_input(const std::string& why) {
  std::fprintf(stderr, "ntrfc-1p: %s (ntrfc-1p --help for usage)\n", why.c_str());
  return kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  ntrfc::config::CommandLine cli("ntrfc-1p", "ntrfc-1p: the paper's 1-dof 1P device under NTRFC, on the host");
  cli.at_most_one_subcommand();
  bool help_config = false;
  cli.program().flag("--help-config", help_config, "every field of a 1P scenario: type, unit, range, default, doc");
  auto& run = cli.subcommand("run", "one scenario: a summary, --json, --csv FILE (a row per tick)");
  auto& tune = cli.subcommand("tune", "sweep k_F and minimise Eq. 10");
  auto& paper = cli.subcommand("paper", "the paper's Sec. 3: every run and sweep, a table, CSVs");
  auto& envsweep = cli.subcommand("envsweep", "the scenario against walls from k_E = 1e2 to 1e5 N/m: a table, --csv, --traces");
  for (auto* sub : {&run, &tune, &envsweep}) {
    sub->option("scenario", a.scenario, "the scenario file (TOML)").required();
    sub->option("--csv", a.csv, "write the trace (run) or the sweep (tune) here");
    sub->flag("--json", a.json, "print one JSON object");
    sub->allow_extras();
    sub->footer("Any scenario field: --section.field=value (ntrfc-1p --help-config lists them).");
  }
  tune.option("--kF-from", a.tune.kF_from, "sweep start (most negative)")
      .option("--kF-to", a.tune.kF_to, "sweep end (closest to 0)")
      .option("--count", a.tune.count, "grid points")
      .option("--refine", a.tune.refine, "extra points around the best")
      .option("--weights", a.weights, "TS,PO,PW weights of Eq. 10")
      .option("--duration", a.tune.duration_s, "run length (s); 0 keeps the scenario's")
      .option("--threads", a.tune.threads, "threads");
  envsweep.option("--traces", a.traces, "write f_M of every point here (a column per k_E)");
  paper.option("--scenarios", a.scenarios_dir, "the folder of 1p_paper.toml and 1p_stiff.toml").required()
      .option("--out", a.out_dir, "where the CSVs go").required()
      .flag("--json", a.json, "print one JSON object")
      .allow_extras();
  const int rc = cli.parse(argc, argv);
  if (rc >= 0) return rc == 0 ? 0 : kExitBadInput;
  if (help_config) {
    std::printf("%s", scenario_1p_schema().help().c_str());
    return 0;
  }
  auto* sub = run.parsed() ? &run : tune.parsed() ? &tune : paper.parsed() ? &paper : envsweep.parsed() ? &envsweep : nullptr;
  if (!sub) return bad_input("a command is needed: run, tune, paper or envsweep");
  const std::string why = ntrfc::config::take_overrides(sub->remaining(), a.overrides);
  if (!why.empty()) return bad_input(why);
  if (!a.weights.empty() && !parse_weights(a.weights, a.tune))
    return bad_input("--weights: expected three non-negative numbers TS,PO,PW: " + a.weights);
  if (a.tune.count < 2) return bad_input("--count: must be >= 2");
  if (!(std::isfinite(a.tune.kF_from) && std::isfinite(a.tune.kF_to) && a.tune.kF_from < a.tune.kF_to && a.tune.kF_to < 0))
    return bad_input("--kF-from, --kF-to: need kF-from < kF-to < 0");
  if (a.tune.threads < 1 || a.tune.threads > 64) return bad_input("--threads: must be 1..64");
  if (a.tune.refine < 0) return bad_input("--refine: must be >= 0");
  if (!std::isfinite(a.tune.duration_s) || a.tune.duration_s < 0) return bad_input("--duration: must be a number of seconds >= 0");
  if (sub == &run) return cmd_run(a);
  if (sub == &tune) return cmd_tune(a);
  if (sub == &envsweep) return cmd_envsweep(a);
  return cmd_paper(a);
}
