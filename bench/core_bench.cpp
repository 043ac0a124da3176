// Core engine timings (docs/BENCHMARKS.md). Run:
//   build/release/bench/core_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <Eigen/Eigenvalues>

#include "core/presets.h"
#include "core/stability.h"
#include "core/sweep.h"

namespace bikestab {
namespace {

const Params& benchmark_params() {
  return *find_preset("benchmark")->bicycle.benchmark();
}

const Canonical& benchmark_matrices() {
  static const Canonical m = canonical_matrices(benchmark_params());
  return m;
}

void BM_CanonicalMatrices(benchmark::State& state) {
  const Params p = benchmark_params();
  for (auto _ : state) benchmark::DoNotOptimize(canonical_matrices(p));
}
BENCHMARK(BM_CanonicalMatrices);

// Baseline: a general 4x4 eigensolver on the state matrix (eigenvalues only, no labels).
void BM_GeneralEigenSolver4x4(benchmark::State& state) {
  const Canonical& m = benchmark_matrices();
  const double v = 5.0;
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  const Eigen::Matrix2d Minv = m.M.inverse();
  A.block<2, 2>(0, 2) = Eigen::Matrix2d::Identity();
  A.block<2, 2>(2, 0) = -Minv * (m.g * m.K0 + v * v * m.K2);
  A.block<2, 2>(2, 2) = -Minv * (v * m.C1);
  Eigen::EigenSolver<Eigen::Matrix4d> es;
  for (auto _ : state) {
    es.compute(A, false);
    benchmark::DoNotOptimize(es.eigenvalues());
  }
}
BENCHMARK(BM_GeneralEigenSolver4x4);

// Eigenvalues, eigenvectors and labels at one speed, the design's mode structure given.
void BM_EigenAtOneSpeed(benchmark::State& state) {
  const Canonical& m = benchmark_matrices();
  const CharPoly p = char_poly(m);
  const ModeStructure st = mode_structure(m);
  double v = 5.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(eigen_at(m, p, v, &st));
    v = (v == 5.0) ? 5.0000001 : 5.0;
  }
}
BENCHMARK(BM_EigenAtOneSpeed);

// The quartic roots alone.
void BM_QuarticRoots(benchmark::State& state) {
  const CharPoly p = char_poly(benchmark_matrices());
  const auto a = p.at(5.0);
  for (auto _ : state) benchmark::DoNotOptimize(quartic_roots(a));
}
BENCHMARK(BM_QuarticRoots);

// The once-per-design structure that the labels lean on.
void BM_ModeStructure(benchmark::State& state) {
  const Canonical& m = benchmark_matrices();
  for (auto _ : state) benchmark::DoNotOptimize(mode_structure(m));
}
BENCHMARK(BM_ModeStructure);

// The exact band of one design from its parameters: matrices, structure, Routh-Hurwitz roots,
// crossings (no sensitivities).
void BM_ExactBand(benchmark::State& state) {
  const Params p = benchmark_params();
  for (auto _ : state) benchmark::DoNotOptimize(stability_band(canonical_matrices(p)));
}
BENCHMARK(BM_ExactBand);

void BM_BandSensitivities(benchmark::State& state) {
  const Params p = benchmark_params();
  const Band b = stability_band(canonical_matrices(p));
  for (auto _ : state) benchmark::DoNotOptimize(band_sensitivities(p, b));
}
BENCHMARK(BM_BandSensitivities);

// A tracked 1000-speed sweep, 0 to 10 m/s, structure included.
void BM_Sweep1000(benchmark::State& state) {
  const Canonical& m = benchmark_matrices();
  const auto speeds = speed_range(0, 9.99, 0.01);
  for (auto _ : state) benchmark::DoNotOptimize(sweep(m, speeds));
}
BENCHMARK(BM_Sweep1000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace bikestab

BENCHMARK_MAIN();
