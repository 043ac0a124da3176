// The cost of a load's field as a study variable (docs/BENCHMARKS.md, "Loads as study
// variables"), in the same run: a 100 x 100 sweep of a loaded benchmark bicycle over a child
// seat's mass and height (each point: the loads with the values set, add_loads, the pipeline)
// against the same sweep over two parameters of the same base (each point: two numbers set, the
// pipeline), and the point construction alone (StudySpec::params_at) of each. Run:
//   build/release/bench/load_studies_bench --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include "studies/runner.h"

namespace bikestab::studies {
namespace {

using nlohmann::json;

json sweep(const char* a, double a0, double a1, const char* b, double b0, double b1) {
  return {{"kind", "sweep"},
          {"base",
           {{"preset", "benchmark"},
            {"loads", {{{"body", "rear"}, {"shape", "point"}, {"mass", 15}, {"position", {-0.25, -0.95}}}}}}},
          {"sweep",
           {{"axes",
             {{{"parameter", a}, {"from", a0}, {"to", a1}, {"steps", 100}},
              {{"parameter", b}, {"from", b0}, {"to", b1}, {"steps", 100}}}}}}};
}

const StudySpec& load_spec() {
  static const StudySpec s = parse_study_spec(sweep("loads[0].mass", 0, 30, "loads[0].position.z", -1.2, -0.6));
  return s;
}
const StudySpec& parameter_spec() {
  static const StudySpec s = parse_study_spec(sweep("mB", 85, 115, "zB", -1.0, -0.8));
  return s;
}

void run_sweep(benchmark::State& state, const StudySpec& spec) {
  for (auto _ : state) benchmark::DoNotOptimize(run_study(spec, {}));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(spec.items()));
}

void BM_SweepOverLoadFields(benchmark::State& state) {
  run_sweep(state, load_spec());
}
void BM_SweepOverParameters(benchmark::State& state) {
  run_sweep(state, parameter_spec());
}

void points(benchmark::State& state, const StudySpec& spec) {
  const std::size_t n = spec.items();
  for (auto _ : state)
    for (std::size_t i = 0; i < n; ++i) {
      const std::vector<double> x = spec.sweep.point(i);
      benchmark::DoNotOptimize(spec.params_at(spec.sweep.axes, x));
    }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}

void BM_PointOfLoadFields(benchmark::State& state) {
  points(state, load_spec());
}
void BM_PointOfParameters(benchmark::State& state) {
  points(state, parameter_spec());
}

BENCHMARK(BM_SweepOverLoadFields)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SweepOverParameters)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PointOfLoadFields)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PointOfParameters)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace bikestab::studies

BENCHMARK_MAIN();
