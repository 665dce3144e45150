// ntrfc-bench: speed of the 1P simulation, the k_F sweep and one control tick.
//   tools/ntrfc bench            (all)
//   tools/ntrfc bench --benchmark_filter=Sweep
#include <benchmark/benchmark.h>

#include "ntrfc/controller.hpp"
#include "ntrfc/hal/control_tick.hpp"
#include "ntrfc/identity_kinematics.hpp"
#include "ntrfc/sim/devices_1p.hpp"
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

// One control tick: HAL reads, the NTRFC step, the HAL write (plant not advanced).
template <class S>
void BM_ControlTick(benchmark::State& state) {
  using Controller = ntrfc::NtrfcController<S, ntrfc::IdentityKinematics<S, 1>>;
  Plant1P plant(Plant1PParams{}, 1e-4);
  plant.set_state(0.105, 0.0);  // in contact: FMA active
  SimClock clock;
  clock.t_s = 2.0;
  ScriptedMaster1P<S> master(clock, RateProfile{});
  PlantForceSensor1P<S> ft(plant);
  PlantActuator1P<S> act(plant);
  Controller c;
  typename Controller::Params p;
  p.law.K_F(0) = S(-0.0225);
  p.servo.kP(0) = S(500);
  p.servo.kD(0) = S(75);
  c.configure(p);
  ntrfc::hal::ControlTick<Controller, S> tick(c, master, ft, act);
  tick.start();
  for (auto _ : state) benchmark::DoNotOptimize(tick.tick().effort(0));
}
BENCHMARK_TEMPLATE(BM_ControlTick, double);
BENCHMARK_TEMPLATE(BM_ControlTick, float);

}  // namespace

BENCHMARK_MAIN();
