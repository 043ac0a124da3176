// Steady turns (core/turns, docs/TURNS.md): one turn solve-and-linearise, and the whole map of
// the benchmark bicycle (boundaries, BT point, extrema, hands-free curve), with its count of
// turn evaluations as a counter.
#include <benchmark/benchmark.h>

#include "core/canonical.h"
#include "core/multibody/convert.h"
#include "core/multibody/equilibrium.h"
#include "core/presets.h"
#include "core/turns/map.h"
#include "core/turns/turn.h"

namespace {

using namespace bikestab;

const Params& benchmark_params() { return std::get<Params>(find_preset("benchmark")->bicycle.params); }

void BM_TurnAt(benchmark::State& state) {
  const auto m = multibody::model_from_benchmark(benchmark_params());
  const turns::Turn guess = turns::solve_turn(m, 5.0, 0.1);
  for (auto _ : state) benchmark::DoNotOptimize(turns::turn_at(m, 5.0, 0.1, guess.steer * 1.01, guess.pitch));
}
BENCHMARK(BM_TurnAt)->Unit(benchmark::kMicrosecond);

void BM_TurnMap(benchmark::State& state) {
  const auto m = multibody::model_from_benchmark(benchmark_params());
  const Canonical c = canonical_matrices(benchmark_params());
  long evaluations = 0;
  for (auto _ : state) {
    const turns::TurnMap map = turns::turn_map(m, c, turns::MapRequest{});
    evaluations = map.evaluations;
    benchmark::DoNotOptimize(map);
  }
  state.counters["evaluations"] = static_cast<double>(evaluations);
}
BENCHMARK(BM_TurnMap)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
