// Multibody linearisation against the closed form, in the same run (docs/BENCHMARKS.md). Run:
//   build/mb/bench/multibody_bench --benchmark_min_time=1
// One "design" is everything a study pays per evaluation on the multibody model: the bodies
// from the parameters, the equilibrium pitch (Newton), and M, C1, K0, K2 by one AD pass.
#include <benchmark/benchmark.h>

#include <variant>

#include "core/canonical.h"
#include "core/multibody/convert.h"
#include "core/multibody/linearise.h"
#include "core/multibody/sevilla.h"
#include "core/presets.h"

namespace bikestab {
namespace {

const multibody::SevillaParams& sevilla_thesis() {
  return std::get<multibody::SevillaParams>(find_preset("sevilla-thesis")->bicycle.params);
}

void BM_ClosedForm(benchmark::State& state) {
  const Params p = *find_preset("benchmark")->bicycle.benchmark();
  for (auto _ : state) benchmark::DoNotOptimize(canonical_matrices(p));
}
BENCHMARK(BM_ClosedForm);

void BM_MultibodyFromBenchmark(benchmark::State& state) {
  const Params p = *find_preset("benchmark")->bicycle.benchmark();
  for (auto _ : state) benchmark::DoNotOptimize(multibody::linearise(multibody::model_from_benchmark(p)));
}
BENCHMARK(BM_MultibodyFromBenchmark)->Unit(benchmark::kMicrosecond);

void BM_MultibodyFromSevilla(benchmark::State& state) {
  const auto& s = sevilla_thesis();
  for (auto _ : state) benchmark::DoNotOptimize(multibody::linearise(multibody::model_from_sevilla(s)));
}
BENCHMARK(BM_MultibodyFromSevilla)->Unit(benchmark::kMicrosecond);

// The sevilla -> benchmark converter (equilibrium pitch and rotations), for reference.
void BM_ConvertSevilla(benchmark::State& state) {
  const auto& s = sevilla_thesis();
  for (auto _ : state) benchmark::DoNotOptimize(multibody::benchmark_from_sevilla(s));
}
BENCHMARK(BM_ConvertSevilla);

}  // namespace
}  // namespace bikestab

BENCHMARK_MAIN();
