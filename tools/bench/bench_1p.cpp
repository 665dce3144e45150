// ntrfc-bench: speed of the 1P simulation, the k_F sweep and one tick of the board runtime.
//   tools/ntrfc bench            (all)
//   tools/ntrfc bench --benchmark_filter=Sweep
#include <benchmark/benchmark.h>

#include "ntrfc/sim/lab_1p.hpp"
#include "ntrfc/sim/run_1p.hpp"
#include "ntrfc/sim/scenario_1p.hpp"
#include "ntrfc/sim/tune_1p.hpp"

namespace {

using namespace ntrfc::sim;

Scenario1P paper() {
  return load_scenario_1p(std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/1p_paper.toml", {}).scenario;
}

// The paper's scenario (5 s simulated, 1 kHz control, 10 plant steps per tick), end to end.
// real_time_factor = simulated seconds per wall-clock second.
void BM_Scenario1P(benchmark::State& state) {
  Scenario1P s = paper();
  s.scalar = state.range(0) ? ScalarKind::kFloat : ScalarKind::kDouble;
  std::vector<double> f;
  for (auto _ : state) {
    const Summary1P r = run_1p_force(s, f);
    benchmark::DoNotOptimize(r.f_Mss_N);
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(s.duration_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(state.range(0) ? "float core" : "double core");
}
BENCHMARK(BM_Scenario1P)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A 1000-value k_F sweep, 20 s runs each (the tune default), on 1 and 2 threads.
void BM_Sweep1000(benchmark::State& state) {
  TuneOptions opt;
  opt.count = 1000;
  opt.refine = 0;
  opt.duration_s = 20;
  opt.threads = static_cast<int>(state.range(0));
  const Scenario1P s = paper();
  for (auto _ : state) {
    const TuneResult t = tune_1p(s, opt);
    benchmark::DoNotOptimize(t.best);
  }
  state.SetLabel(std::to_string(opt.threads) + " thread(s), 1000 x 20 s runs");
}
BENCHMARK(BM_Sweep1000)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

// One tick of the board runtime in contact: the devices read, the supervisor, the NTRFC step,
// the command and the reflection written (the plant not advanced).
template <class S>
void BM_BoardTick(benchmark::State& state) {
  Lab1P<S> lab(paper());
  lab.plant().set_state(0.105, 0.0);  // in contact: FMA active
  for (auto _ : state) {
    lab.runtime().tick();
    benchmark::DoNotOptimize(lab.out().effort(0));
  }
}
BENCHMARK_TEMPLATE(BM_BoardTick, double);
BENCHMARK_TEMPLATE(BM_BoardTick, float);

}  // namespace

BENCHMARK_MAIN();
