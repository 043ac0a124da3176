// The nonlinear simulation's costs in one run (docs/BENCHMARKS.md, "Simulation"). Run:
//   build/release/bench/simulation_bench --benchmark_min_time=1
// BM_RightHandSide is one evaluation of the integrator's right-hand side (the motion at u' = 0,
// the mass matrix, the solve); BM_Linearisation one AD linearisation of the same design
// (multibody::linearise, the model built once); BM_FreeRolling5s a whole 5 s run of Meijaard's
// example (4.6 m/s, roll rate 0.5 rad/s), without the linear response, with its number of
// right-hand sides and of samples (each sample evaluates the state once more for the pitch,
// the energy and the front contact) as counters: the integrator's overhead is
// time / ((evaluations + samples) x BM_RightHandSide).
#include <benchmark/benchmark.h>

#include "core/multibody/convert.h"
#include "core/multibody/linearise.h"
#include "core/presets.h"
#include "core/simulation/simulate.h"

namespace bikestab {
namespace {

multibody::Whipple benchmark_model() { return multibody::model_from_benchmark(*find_preset("benchmark")->bicycle.benchmark()); }

void BM_RightHandSide(benchmark::State& state) {
  const auto rhs = simulation::right_hand_side(benchmark_model(), simulation::Setting::free_rolling);
  simulation::StateVector y = {0.05, -0.03, 0.2, -0.1, 4.6 / 0.3, 0.1, 1.0, 0.2}, dy{};
  for (auto _ : state) {
    rhs(y, dy);
    benchmark::DoNotOptimize(dy);
    y[0] = 0.05 + 1e-12 * dy[2];  // a new state each time, near the first
  }
}
BENCHMARK(BM_RightHandSide)->Unit(benchmark::kMicrosecond);

void BM_Linearisation(benchmark::State& state) {
  const multibody::Whipple m = benchmark_model();
  for (auto _ : state) benchmark::DoNotOptimize(multibody::linearise(m));
}
BENCHMARK(BM_Linearisation)->Unit(benchmark::kMicrosecond);

void BM_FreeRolling5s(benchmark::State& state) {
  const multibody::Whipple m = benchmark_model();
  simulation::Request r;
  r.initial.speed = 4.6;
  r.initial.roll_rate = 0.5;
  r.duration = 5;
  r.interval = 0.01;
  r.linear = false;
  long evaluations = 0, samples = 0;
  for (auto _ : state) {
    const simulation::Result out = simulation::simulate(m, r);
    evaluations = out.rhs_evaluations;
    samples = static_cast<long>(out.samples.size());
    benchmark::DoNotOptimize(out.samples.back().roll);
  }
  state.counters["evaluations"] = static_cast<double>(evaluations);
  state.counters["samples"] = static_cast<double>(samples);
}
BENCHMARK(BM_FreeRolling5s)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bikestab

BENCHMARK_MAIN();
