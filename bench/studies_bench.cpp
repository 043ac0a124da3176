// Study throughput against the bare band computation of the core, in the same run
// (docs/BENCHMARKS.md, "Studies"). Run:
//   build/release/bench/studies_bench --benchmark_min_time=2
//
// The optimisation is the one of docs/STUDIES.md (examples/studies/wider-band.json: the
// benchmark bicycle over w, c, lam, xB, zB, xH, zH for stable_range on [0, 10] m/s, GN_CRS2_LM,
// seed 1) with xtol_rel = 0, so that it makes exactly the evaluations asked for. BM_BareBand computes stability_band()
// for exactly the designs that optimisation visits (recorded once through the NLopt adapter), so the ratio of the two
// rates is the cost of NLopt and the study's bookkeeping: by the cache policy (core/pipeline.h) a closed-form
// evaluation is never looked up in the cache. On the multibody model the linearisation is cached, and the ratio of
// BM_MultibodyBareBand to BM_MultibodyStudyCold includes the cache lookups and writes and the database.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/pipeline.h"
#include "core/presets.h"
#include "store/result_cache.h"
#include "studies/runner.h"

namespace bikestab::studies {
namespace {

using nlohmann::json;

json example(const std::string& name) {
  std::ifstream in(std::string(BIKESTAB_EXAMPLES_DIR) + "/" + name);
  return json::parse(in);
}

// examples/studies/wider-band.json with every evaluation made.
json optimisation(int evaluations) {
  json doc = example("wider-band.json");
  doc["optimise"]["max_evaluations"] = evaluations;
  doc["optimise"]["xtol_rel"] = 0;
  return doc;
}

json trail_by_tilt_sweep() {
  return example("trail-by-tilt.json");
}

// A database file of its own per benchmark, removed with its WAL.
class FreshDatabase {
 public:
  FreshDatabase() : path_("/tmp/bikestab-studies-bench-" + std::to_string(::getpid()) + ".db") { remove(); }
  ~FreshDatabase() { remove(); }
  const std::string& path() const { return path_; }
  void remove() {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
  }

 private:
  std::string path_;
};

// The designs the optimisation visits, in order.
std::vector<Params> visited_designs(const StudySpec& spec) {
  std::vector<Params> out;
  const OptimiseSpec& o = spec.optimise;
  Params p = spec.base_params();
  Workspace ws;  // no store: every evaluation computed
  minimise(minimise_options(spec),
           [&](std::span<const double> x) {
             for (std::size_t i = 0; i < x.size(); ++i) p[o.variables[i].parameter] = x[i];
             out.push_back(p);
             return score(evaluate_design(spec.design(p), spec.speed_range, ws), o, spec.speed_range).merit;
           },
           {});
  return out;
}

constexpr int kEvaluations = 2000;

void BM_BareBand(benchmark::State& state) {
  const auto designs = visited_designs(parse_study_spec(optimisation(kEvaluations)));
  for (auto _ : state)
    for (const Params& p : designs) benchmark::DoNotOptimize(stability_band(canonical_matrices(p)));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(designs.size()));
}
BENCHMARK(BM_BareBand)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same with core's validation of each design first (core's pipeline for one design: check,
// then the band).
void BM_CheckAndBand(benchmark::State& state) {
  const auto designs = visited_designs(parse_study_spec(optimisation(kEvaluations)));
  for (auto _ : state)
    for (const Params& p : designs) {
      benchmark::DoNotOptimize(check(p));
      benchmark::DoNotOptimize(stability_band(canonical_matrices(p)));
    }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(designs.size()));
}
BENCHMARK(BM_CheckAndBand)->Unit(benchmark::kMillisecond)->UseRealTime();

// NLopt and the study's evaluation (band, plateau margin, merit), no cache: NLopt's share.
void BM_NloptAndEvaluation(benchmark::State& state) {
  const StudySpec spec = parse_study_spec(optimisation(kEvaluations));
  for (auto _ : state) benchmark::DoNotOptimize(visited_designs(spec));
  state.SetItemsProcessed(state.iterations() * kEvaluations);
}
BENCHMARK(BM_NloptAndEvaluation)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole study on an empty database: every evaluation computed; on the multibody model its
// linearisation also looked up and written (the writes committed before the clock stops, unless
// `flush` is false: then the clock stops when the study has its result, as a user waits for it,
// and the cache's writer is still committing). A closed-form study asks the cache nothing
// (core/pipeline.h).
void run_cold(benchmark::State& state, const json& doc, bool flush = true) {
  const StudySpec spec = parse_study_spec(doc);
  FreshDatabase db;
  std::int64_t evaluations = 0;
  for (auto _ : state) {
    state.PauseTiming();
    db.remove();
    auto cache = std::make_unique<store::ResultCache>(db.path());
    state.ResumeTiming();
    StudyOptions o;
    o.cache = cache.get();
    const StudySummary s = run_study(spec, o);
    if (flush) cache->flush();
    evaluations += s.evaluations;
    state.PauseTiming();
    cache.reset();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(evaluations);
}

void BM_StudyCold(benchmark::State& state) {
  run_cold(state, optimisation(kEvaluations));
}
BENCHMARK(BM_StudyCold)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_StudyColdUntilResult(benchmark::State& state) {
  run_cold(state, optimisation(kEvaluations), false);
}
BENCHMARK(BM_StudyColdUntilResult)->Unit(benchmark::kMillisecond)->UseRealTime();
// CPU time of the whole process: the study's thread and the cache's writer thread.
BENCHMARK(BM_StudyCold)
    ->Name("BM_StudyCold/process_cpu")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// The same optimisation on the multibody model (500 evaluations): the linearisation costs
// about 33 us a design, so the cache and the database weigh less.
json multibody_optimisation() {
  json doc = optimisation(500);
  doc["model"] = "multibody";
  return doc;
}

void BM_MultibodyBareBand(benchmark::State& state) {
  const StudySpec spec = parse_study_spec(multibody_optimisation());
  const auto designs = visited_designs(spec);
  Workspace ws;  // no store: every linearisation computed
  for (auto _ : state)
    for (const Params& p : designs) benchmark::DoNotOptimize(stability_band(linearise(spec.design(p), ws)));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(designs.size()));
}
BENCHMARK(BM_MultibodyBareBand)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MultibodyStudyCold(benchmark::State& state) {
  run_cold(state, multibody_optimisation());
}
BENCHMARK(BM_MultibodyStudyCold)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same study again on the same cache. Closed form: every evaluation computed again (the
// cache is never asked, core/pipeline.h); multibody: every linearisation answered by the cache.
void run_repeated(benchmark::State& state, const json& doc) {
  const StudySpec spec = parse_study_spec(doc);
  FreshDatabase db;
  store::ResultCache cache(db.path());
  StudyOptions o;
  o.cache = &cache;
  run_study(spec, o);
  cache.flush();
  std::int64_t evaluations = 0;
  for (auto _ : state) {
    const StudySummary s = run_study(spec, o);
    if (spec.model == Model::multibody && s.cache.misses != 0) state.SkipWithError("a repeat missed the cache");
    evaluations += s.evaluations;
  }
  state.SetItemsProcessed(evaluations);
}

void BM_StudyRepeated(benchmark::State& state) {
  run_repeated(state, optimisation(kEvaluations));
}
BENCHMARK(BM_StudyRepeated)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MultibodyStudyRepeated(benchmark::State& state) {
  run_repeated(state, multibody_optimisation());
}
BENCHMARK(BM_MultibodyStudyRepeated)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Study10000Evaluations(benchmark::State& state) {
  run_cold(state, optimisation(10'000));
}
BENCHMARK(BM_Study10000Evaluations)->Unit(benchmark::kMillisecond)->UseRealTime();

// The sweep's baseline: core's band for its 2450 realisable designs.
void BM_Sweep50x50BareBand(benchmark::State& state) {
  const StudySpec spec = parse_study_spec(trail_by_tilt_sweep());
  std::vector<Params> designs;
  for (const double c : spec.sweep.axes[0].values)
    for (const double lam : spec.sweep.axes[1].values) {
      Params p = spec.base_params();
      p.c = c;
      p.lam = lam;
      if (check(p).empty()) designs.push_back(p);
    }
  for (auto _ : state)
    for (const Params& p : designs) benchmark::DoNotOptimize(stability_band(canonical_matrices(p)));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(designs.size()));
}
BENCHMARK(BM_Sweep50x50BareBand)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Sweep50x50TrailByTilt(benchmark::State& state) {
  run_cold(state, trail_by_tilt_sweep());
}
BENCHMARK(BM_Sweep50x50TrailByTilt)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace bikestab::studies

BENCHMARK_MAIN();
