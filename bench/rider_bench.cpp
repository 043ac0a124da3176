// A Yeadon rider seated on a measured bicycle and lumped into its rear frame (core/rider/), the
// work of BicycleParameters' Bicycle.add_rider(reCalc=True): build the 40 solids from the 95
// measurements, solve the posture on the bicycle, transform and combine (docs/BENCHMARKS.md).
#include <benchmark/benchmark.h>

#include "core/files/bp_bicycle.h"
#include "core/files/bp_text.h"
#include "core/rider/dataset.h"
#include "core/band_uncertainty.h"
#include "core/canonical.h"
#include "core/presets.h"
#include "core/rider/combination_uncertainty.h"

using namespace bikestab;
using namespace bikestab::rider;

namespace {

// From the files' text to the 26 parameters with the rider, as add_rider does from its files.
void BM_RiderOnBicycle(benchmark::State& state) {
  const std::string meas(*dataset_text("riders/Jason/RawData/JasonYeadonMeas.txt"));
  const std::string cfg(*dataset_text("riders/Jason/RawData/JasonBrowserYeadonCFG.txt"));
  const std::string measured(*dataset_text("bicycles/Browser/RawData/BrowserMeasured.txt"));
  const std::string bench(*dataset_text("bicycles/Browser/Parameters/BrowserBenchmark.txt"));
  for (auto _ : state) {
    FieldErrors errors;
    const auto m = read_measurements(meas, "m");
    const auto c = read_configuration(cfg, "c");
    const auto g = read_seat_geometry(files::parse_text_file(measured, "g"), errors);
    const Params bike = files::read_benchmark_txt(bench, "b").value;
    benchmark::DoNotOptimize(rider_on_bicycle(bike, g, m, c, "x"));
  }
}
BENCHMARK(BM_RiderOnBicycle)->Unit(benchmark::kMicrosecond);

// The model alone: the solids, the posture solve and the lumping.
void BM_RiderPlacementOnly(benchmark::State& state) {
  const auto r = dataset_rider("jason");
  const auto b = dataset_bicycle("browser");
  const auto c = read_configuration(*dataset_text("riders/Jason/RawData/JasonBrowserYeadonCFG.txt"), "c");
  for (auto _ : state) benchmark::DoNotOptimize(rider_on_bicycle(*b->benchmark, b->geometry, r->measurements, c, "x"));
}
BENCHMARK(BM_RiderPlacementOnly)->Unit(benchmark::kMicrosecond);

// How sure the bicycle with the rider is: the rider's body recovered from the two parameter sets,
// the 26 x 26 Jacobian of the lumping and J Sigma J^T (core/rider/combination_uncertainty.h).
void BM_RiderCombinationUncertainty(benchmark::State& state) {
  const auto b = dataset_bicycle("browser");
  const Params& with_rider = std::get<Params>(find_preset("browser+jason")->bicycle.params);
  for (auto _ : state) benchmark::DoNotOptimize(combined_uncertainty(*b->benchmark, with_rider, b->uncertainty));
}
BENCHMARK(BM_RiderCombinationUncertainty)->Unit(benchmark::kMicrosecond);

// The band's Monte Carlo of a rider preset, 10,000 samples (each the bicycle drawn and the rider
// combined), against the same of the bicycle's own parameters drawn from the combination's
// covariance (arg 0): the cost of combining the rider in every sample.
void BM_RiderPresetBandMonteCarlo(benchmark::State& state) {
  const Bicycle& b = find_preset("browser+jason")->bicycle;
  const Params& p = std::get<Params>(b.params);
  ParamUncertainty u = *b.uncertainty;
  if (state.range(0) == 0) u.fixed_bodies.reset();
  const Band band = stability_band(canonical_matrices(p));
  const Sensitivities sens = band_sensitivities(p, band);
  for (auto _ : state)
    benchmark::DoNotOptimize(band_uncertainty(p, band, sens, u, {UncertaintyMethod::monte_carlo, 10000, 1}));
}
BENCHMARK(BM_RiderPresetBandMonteCarlo)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
