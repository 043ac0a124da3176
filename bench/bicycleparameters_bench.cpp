// BicycleParameters files (docs/BICYCLEPARAMETERS.md): a Measured.txt to the 26 parameters with
// their covariance, a Benchmark.txt read, and the band's first-order uncertainty. The peer's time
// for the same Measured.txt is measured by bench/bicycleparameters_bench.py in the same run.
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>

#include "core/band_uncertainty.h"
#include "core/canonical.h"
#include "core/files/bp_bicycle.h"

namespace {

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kBikes = BIKESTAB_DATA_DIR "/bicycleparameters/bicycles/";

void BM_MeasuredTxtBrowser(benchmark::State& st) {
  const std::string text = slurp(kBikes + "Browser/RawData/BrowserMeasured.txt");
  for (auto _ : st) benchmark::DoNotOptimize(bikestab::files::read_measured_txt(text, "BrowserMeasured.txt"));
}
BENCHMARK(BM_MeasuredTxtBrowser)->Unit(benchmark::kMicrosecond);

void BM_MeasuredTxtRigid(benchmark::State& st) {  // split fork, perpendicular-distance geometry
  const std::string text = slurp(kBikes + "Rigid/RawData/RigidMeasured.txt");
  for (auto _ : st) benchmark::DoNotOptimize(bikestab::files::read_measured_txt(text, "RigidMeasured.txt"));
}
BENCHMARK(BM_MeasuredTxtRigid)->Unit(benchmark::kMicrosecond);

void BM_BenchmarkTxt(benchmark::State& st) {
  const std::string text = slurp(kBikes + "Browser/Parameters/BrowserBenchmark.txt");
  for (auto _ : st) benchmark::DoNotOptimize(bikestab::files::read_benchmark_txt(text, "BrowserBenchmark.txt"));
}
BENCHMARK(BM_BenchmarkTxt)->Unit(benchmark::kMicrosecond);

void BM_BandFirstOrderUncertainty(benchmark::State& st) {
  using namespace bikestab;
  const auto u = files::read_measured_txt(slurp(kBikes + "Browser/RawData/BrowserMeasured.txt"), "x");
  const ParamUncertainty pu{u.std, u.covariance};
  for (auto _ : st) {
    const Band band = stability_band(canonical_matrices(u.realised));
    const Sensitivities s = band_sensitivities(u.realised, band);
    benchmark::DoNotOptimize(band_uncertainty(u.realised, band, s, pu, {}));
  }
}
BENCHMARK(BM_BandFirstOrderUncertainty)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
