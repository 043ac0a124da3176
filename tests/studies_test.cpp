// Studies (docs/STUDIES.md): spec validation, the NLopt adapter, evaluations, their cache keys
// and the cache policy (core/pipeline.h: a multibody design's linearisation is cached, a
// closed-form evaluation never looked up), the optimisation and the sweep of "Must show",
// determinism, cancellation, the API with its limits and errors, the CLI, and the kill -9 and
// restart of a real `bikestab serve`. References are computed independently by core
// (stability_band, check, the pipeline without a store), never copied in.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <regex>
#include <thread>

#include "core/design_key.h"
#include "core/input.h"
#include "core/pipeline.h"
#include "core/presets.h"
#include "core/results_json.h"
#include "server/api.h"
#include "server/server.h"
#include "store/result_cache.h"
#include "store/studies_store.h"
#include "studies/job.h"
#include "studies/runner.h"
#include "tests/serve_process.h"
#include "tests/study_checks.h"
#include "tests/temp_dir.h"
#include "tests/test_support.h"

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace bikestab::studies {
namespace {

using nlohmann::json;
using test::bits;
using test::expect_same_bits;
using test::expect_spec_error;
using test::spec_error;
using test::TempDir;

constexpr const char* kJson = "application/json";
constexpr const char* kProblem = "application/problem+json";

// test::eventually with this file's patience.
template <class F>
bool eventually(F&& ready, std::chrono::seconds limit = std::chrono::seconds(60)) {
  return test::eventually(std::forward<F>(ready), limit);
}

const Params& benchmark() {
  return *find_preset("benchmark")->bicycle.benchmark();
}

// The design of parameters `p` under `model`.
Design design_of(const Params& p, Model model) {
  return {{{}, p}, model};
}

json example(const std::string& name) {
  std::ifstream in(std::string(BIKESTAB_EXAMPLES_DIR) + "/" + name);
  return json::parse(in);
}

// The optimisation of "Must show" (examples/studies/wider-band.json): the benchmark bicycle over
// its geometry and mass centres within realistic bounds (docs/STUDIES.md).
json must_show_optimisation(int evaluations = 1000, int seed = 1) {
  json doc = example("wider-band.json");
  doc["optimise"]["max_evaluations"] = evaluations;
  doc["optimise"]["seed"] = seed;
  return doc;
}

// Trail against steer axis tilt, 50 x 50 (examples/studies/trail-by-tilt.json); tilts up to
// 1.6 rad include unrealisable designs (|lam| < pi/2).
json trail_by_tilt_sweep() {
  return example("trail-by-tilt.json");
}

// A study on the multibody model, whose linearisations (~30 us a design) the cache keeps: the
// one to test caching with (a closed-form evaluation is never looked up, core/pipeline.h).
json on_multibody(json doc) {
  doc["model"] = "multibody";
  return doc;
}

json without_statistics(json result) {
  result.erase("statistics");
  return result;
}

struct StudyRun {
  StudySpec spec;
  StudySummary summary;
  json result;
};

StudyRun run(const json& doc, store::ResultCache& cache, std::function<bool()> cancelled = {}) {
  StudyRun r{parse_study_spec(doc), {}, {}};
  StudyOptions o;
  o.cache = &cache;
  o.cancelled = std::move(cancelled);
  r.summary = run_study(r.spec, o);
  r.result = result_to_json(r.spec, r.summary);
  return r;
}

// The 26 numbers of a flat JSON object, read through the input boundary (which also applies
// the physical rules).
Params params_of(const json& j) {
  FieldErrors errors;
  const auto b = read_bicycle(j, "", errors);
  if (!b || !b->benchmark()) {
    ADD_FAILURE() << "not a benchmark bicycle: " << j.dump();
    return {};
  }
  return *b->benchmark();
}

// The matrices of a design by the pipeline without a store: computed, never cached.
Canonical computed_matrices(const Params& p, Model model) {
  Workspace ws;
  return linearise(design_of(p, model), ws);
}

double band_length(const Params& p, const SpeedRange& range, Model model = Model::closed_form) {
  return stable_length(stability_band(computed_matrices(p, model)).stable_intervals, range);
}

// The bits of two linearisations compare equal: every entry of the four matrices, and g.
bool same_bits(const Canonical& a, const Canonical& b) {
  for (const auto& [x, y] : {std::pair{&a.M, &b.M}, {&a.C1, &b.C1}, {&a.K0, &b.K0}, {&a.K2, &b.K2}})
    if (std::memcmp(x->data(), y->data(), 4 * sizeof(double)) != 0) return false;
  return std::bit_cast<std::uint64_t>(a.g) == std::bit_cast<std::uint64_t>(b.g);
}


// A ResultStore in memory that records what the pipeline asks of it.
class RecordingStore : public ResultStore {
 public:
  std::optional<std::string> find(const StoreKey& key) override {
    found.push_back(key);
    const auto it = values.find(key.bytes);
    return it == values.end() ? std::nullopt : std::optional(it->second);
  }
  void put(StoreKey key, std::string value) override {
    values[key.bytes] = value;
    put_keys.push_back(std::move(key));
  }
  std::vector<StoreKey> found, put_keys;
  std::map<std::string, std::string> values;
};

// ---- Spec ----

TEST(StudySpec, ErrorsNameTheFieldTheValueAndTheRule) {
  expect_spec_error({{"base", {{"preset", "benchmark"}}}}, "kind", "missing",
                    "required field (\"sweep\", \"optimise\", \"sample\" or \"multistart\")");
  expect_spec_error({{"kind", "grid"}, {"base", {{"preset", "benchmark"}}}}, "kind", "\"grid\"",
                    "must be \"sweep\", \"optimise\", \"sample\" or \"multistart\"");
  expect_spec_error(json::array(), "study", "[]", "must be a JSON object");

  json doc = must_show_optimisation();
  doc["colour"] = "red";
  expect_spec_error(doc, "colour", "\"red\"",
                    "unknown field (allowed: kind, name, base, model, speed_range, sweep, optimise, sample, multistart)");

  doc = must_show_optimisation();
  doc["optimise"]["variables"]["q"] = {{"min", 0}, {"max", 1}};
  expect_spec_error(doc, "optimise.variables.q", R"({"max":1,"min":0})",
                    "unknown parameter (expected one of the 26 benchmark parameters)");

  doc = must_show_optimisation();
  doc["optimise"]["variables"]["c"] = {{"min", 0.2}, {"max", 0.1}};
  expect_spec_error(doc, "optimise.variables.c.max", "0.1", "must be > optimise.variables.c.min (0.2)");

  doc = must_show_optimisation();
  doc["optimise"]["variables"]["c"] = {{"min", 0.1}, {"max", 0.2}};
  expect_spec_error(doc, "optimise.variables.c", R"({"max":0.2,"min":0.1})",
                    "the base design's value 0.08 must lie inside [min, max]: the optimisation starts there");

  doc = must_show_optimisation();
  doc["optimise"]["algorithm"] = "LN_FASTEST";
  expect_spec_error(doc, "optimise.algorithm", "\"LN_FASTEST\"",
                    "must be the name of an NLopt algorithm, e.g. \"LN_SBPLX\", \"LN_BOBYQA\", \"GN_CRS2_LM\", "
                    "\"GN_ISRES\" (docs/STUDIES.md lists them)");

  doc = must_show_optimisation();
  doc["optimise"]["max_evaluations"] = kMaxEvaluations + 1;
  expect_spec_error(doc, "optimise.max_evaluations", "100001", "must be in [1, 100000]");
  doc["optimise"]["max_evaluations"] = 2.5;
  expect_spec_error(doc, "optimise.max_evaluations", "2.5", "must be a whole number");

  doc = must_show_optimisation();
  doc["optimise"]["objective"] = "speed";
  expect_spec_error(doc, "optimise.objective", "\"speed\"",
                    "must be \"stable_range\", \"weave_speed\", \"capsize_speed\" or \"max_stable_lean\"");

  doc = must_show_optimisation();
  doc["optimise"]["constraints"] = {{"weave_speed", {{"min", 5}, {"max", 4}}}};
  expect_spec_error(doc, "optimise.constraints.weave_speed.max", "4", "must be >= optimise.constraints.weave_speed.min (5)");

  doc = must_show_optimisation();
  doc["speed_range"] = {3, 2};
  expect_spec_error(doc, "speed_range[1]", "2", "must be > speed_range[0] (3)");
  doc["speed_range"] = {0, 101};
  expect_spec_error(doc, "speed_range[1]", "101", "speed must be a finite number of m/s in [0, 100]");

  doc = must_show_optimisation();
  doc["base"] = {{"preset", "benchmark"}, {"overrides", {{"zB", 0.1}}}};
  expect_spec_error(doc, "base.overrides.zB", "0.1", "mass centre must be above the ground: z < 0 (z points down)");
  doc["base"] = {{"parameters", params_to_json(benchmark())}};
  doc["base"]["parameters"]["zB"] = 0.1;
  expect_spec_error(doc, "base.parameters.zB", "0.1", "mass centre must be above the ground: z < 0 (z points down)");

  doc = must_show_optimisation();
  doc["base"] = {{"preset", "sevilla-thesis"}};
  EXPECT_EQ(spec_error(doc).field, "base");

  doc = must_show_optimisation();
  doc["sweep"] = trail_by_tilt_sweep()["sweep"];
  expect_spec_error(doc, "sweep", doc["sweep"].dump(), "not allowed in a study of kind \"optimise\"");
}

TEST(StudySpec, SweepErrors) {
  json doc = trail_by_tilt_sweep();
  doc["sweep"]["axes"][0]["steps"] = 201;
  doc["sweep"]["axes"][1]["steps"] = 201;
  expect_spec_error(doc, "sweep.axes", "40401 grid points", "at most 40000 grid points per sweep");

  doc = trail_by_tilt_sweep();
  doc["sweep"]["axes"][1]["parameter"] = "c";
  expect_spec_error(doc, "sweep.axes[1].parameter", "\"c\"", "must differ from sweep.axes[0].parameter");

  doc = trail_by_tilt_sweep();
  doc["sweep"]["axes"][0]["values"] = {0.1};
  expect_spec_error(doc, "sweep.axes[0]", doc["sweep"]["axes"][0].dump(),
                    "give either \"values\" (a list) or \"from\", \"to\" and \"steps\"");

  doc = trail_by_tilt_sweep();
  doc["sweep"]["axes"][0]["steps"] = 1;
  expect_spec_error(doc, "sweep.axes[0].steps", "1", "must be in [2, 40000]");

  doc = trail_by_tilt_sweep();
  doc["sweep"]["axes"][0] = {{"parameter", "trail"}, {"values", {0.1}}};
  expect_spec_error(doc, "sweep.axes[0].parameter", "\"trail\"",
                    "must be the name of one of the 26 benchmark parameters (w, c, lam, ..., IFyy)");

  doc = trail_by_tilt_sweep();
  doc["sweep"]["axes"] = json::array();
  expect_spec_error(doc, "sweep.axes", "[]", "must be a list of 1 to 26 axes, one parameter each");
}

TEST(StudySpec, ReportsEveryIndependentErrorAtOnce) {
  json doc = must_show_optimisation();
  doc["model"] = "rigid";
  doc["optimise"]["seed"] = -1;
  doc["optimise"]["max_evaluations"] = 0;
  try {
    parse_study_spec(doc);
    FAIL() << "accepted";
  } catch (const ValidationError& e) {
    std::vector<std::string> fields;
    for (const auto& err : e.errors()) fields.push_back(err.field);
    EXPECT_EQ(fields, (std::vector<std::string>{"model", "optimise.max_evaluations", "optimise.seed"}));
  }
}

TEST(StudySpec, NormalisedFormRoundTrips) {
  for (const json& doc : {must_show_optimisation(), trail_by_tilt_sweep()}) {
    const StudySpec s = parse_study_spec(doc);
    const json canonical = spec_to_json(s);
    EXPECT_EQ(spec_to_json(parse_study_spec(canonical)), canonical);
  }
  const StudySpec s = parse_study_spec(must_show_optimisation());
  EXPECT_EQ(s.optimise.algorithm, default_algorithm());
  ASSERT_EQ(s.optimise.variables.size(), 7u);
  // Variables in the order of the 26 parameters, whatever the order of the document.
  for (std::size_t i = 1; i < s.optimise.variables.size(); ++i)
    EXPECT_LT(s.optimise.variables[i - 1].parameter, s.optimise.variables[i].parameter);
  const StudySpec sw = parse_study_spec(trail_by_tilt_sweep());
  EXPECT_EQ(sw.sweep.points(), 2500u);
  EXPECT_EQ(sw.sweep.axes[0].values.front(), -0.1);
  EXPECT_EQ(sw.sweep.axes[0].values.back(), 0.3);
}

// ---- NLopt adapter ----

// Every NLopt algorithm name is accepted, and runs, unless this build of NLopt lacks it; then
// the spec says so.
TEST(NloptAdapter, EveryAlgorithmRunsOrIsRefusedByName) {
  int ran = 0;
  for (const std::string& name : algorithm_names()) {
    json doc = must_show_optimisation(60);
    doc["optimise"]["variables"] = {{"c", {{"min", 0.0}, {"max", 0.15}}}, {"lam", {{"min", 0.2}, {"max", 0.45}}}};
    doc["optimise"]["algorithm"] = name;
    if (!is_available(name)) {
      const FieldError e = spec_error(doc);
      EXPECT_EQ(e.field, "optimise.algorithm");
      EXPECT_NE(e.message.find("does not provide"), std::string::npos) << name;
      continue;
    }
    TempDir dir;
    store::ResultCache cache(dir.file("a.db"));
    const StudyRun r = run(doc, cache);
    EXPECT_NE(r.summary.reason, StopReason::failed) << name << ": " << r.summary.message;
    EXPECT_GT(r.summary.evaluations, 0) << name;
    EXPECT_LE(r.summary.evaluations, 60) << name;
    ASSERT_TRUE(r.summary.best) << name;
    EXPECT_TRUE(r.summary.best->score.feasible) << name;
    ++ran;
  }
  EXPECT_GE(ran, 35);  // NLopt 2.7 has 43 names; Debian's C library lacks StoGO (2), AGS, LBFGS_NOCEDAL
  EXPECT_TRUE(is_available(default_algorithm()));
}

TEST(NloptAdapter, CountsEvaluationsAndStopsWhenAsked) {
  MinimiseOptions o;
  o.algorithm = "LN_NELDERMEAD";
  o.lower = {-1, -1};
  o.upper = {1, 1};
  o.x0 = {0.5, 0.5};
  o.max_evaluations = 50;
  int calls = 0;
  const MeritFn f = [&](std::span<const double> x) {
    ++calls;
    return x[0] * x[0] + x[1] * x[1];
  };
  MinimiseSummary s = minimise(o, f, {});
  EXPECT_EQ(s.reason, StopReason::max_evaluations);
  EXPECT_EQ(s.evaluations, 50);
  EXPECT_EQ(calls, 50);

  calls = 0;
  s = minimise(o, f, [&] { return calls == 7; });
  EXPECT_EQ(s.reason, StopReason::cancelled);
  EXPECT_EQ(calls, 7);

  // Gradient algorithms get forward differences, each counted as an evaluation.
  o.algorithm = "LD_MMA";
  calls = 0;
  s = minimise(o, f, {});
  EXPECT_EQ(s.evaluations, calls);
  EXPECT_GT(calls, 3);  // x, then x + h e_i for both variables, per gradient
  EXPECT_LE(calls, 50);
  EXPECT_NE(s.reason, StopReason::failed) << s.message;

  // The objective's exceptions come out of minimise() unchanged.
  o.algorithm = "LN_SBPLX";
  EXPECT_THROW(minimise(o, [](std::span<const double>) -> double { throw std::logic_error("boom"); }, {}),
               std::logic_error);

  o.x0 = {2, 0};
  s = minimise(o, f, {});
  EXPECT_EQ(s.reason, StopReason::failed);
  EXPECT_EQ(s.message, "variable 0: the starting point lies outside its bounds");
}

// ---- Evaluations, the cache policy, cache keys ----

// A workspace whose results worth caching (core/pipeline.h) go to, and come from, `store`.
Workspace using_store(ResultStore* store) {
  Workspace ws;
  ws.store = store;
  return ws;
}

// The cached part of an evaluation is the multibody linearisation (core/pipeline.h): an
// evaluation whose matrices come from the cache, from memory or from the file, is the computed
// one bit for bit, on the plateau (where the margin is computed from them) too. A closed-form
// evaluation asks the store nothing, and an unrealisable design is neither computed nor looked up.
TEST(StudyEvaluation, CachedLinearisationsGiveTheSameBits) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Params> designs;
  for (int k = 0; k < 100; ++k) {
    Params p = benchmark();
    p.c = 0.08 + 0.1 * u(rng);
    p.lam = 0.3 + 0.3 * u(rng);
    p.xH = 0.9 + 0.2 * u(rng);
    designs.push_back(p);
  }
  const SpeedRange range{0, 10};
  std::vector<Evaluation> computed;
  int plateau = 0;
  TempDir dir;
  {
    store::ResultCache cache(dir.file("e.db"));
    for (const Params& p : designs) {
      const Design d = design_of(p, Model::multibody);
      Workspace none;
      computed.push_back(evaluate_design(d, range, none));
      ASSERT_TRUE(computed.back().realisable);
      if (computed.back().margin) ++plateau;

      Workspace first = using_store(&cache);
      expect_same_bits(evaluate_design(d, range, first), computed.back(), "computed and stored");
      EXPECT_EQ(first.counts.misses, 1);
      EXPECT_EQ(first.counts.hits, 0);
      Workspace second = using_store(&cache);
      expect_same_bits(evaluate_design(d, range, second), computed.back(), "from memory");
      EXPECT_EQ(second.counts.hits, 1);
      EXPECT_EQ(second.counts.misses, 0);

      // The same numbers on the closed form: computed, the store never asked.
      Workspace closed = using_store(&cache);
      Workspace closed_none;
      expect_same_bits(evaluate_design(design_of(p, Model::closed_form), range, closed),
                       evaluate_design(design_of(p, Model::closed_form), range, closed_none), "closed form");
      EXPECT_EQ(closed.counts.hits, 0);
      EXPECT_EQ(closed.counts.misses, 0);
    }
    const auto st = cache.stats();
    EXPECT_EQ(st.hits, static_cast<std::int64_t>(designs.size()));
    EXPECT_EQ(st.misses, static_cast<std::int64_t>(designs.size()));
    cache.flush();
    EXPECT_EQ(cache.committed_rows(), static_cast<std::int64_t>(designs.size()));
  }
  EXPECT_GT(plateau, 0);  // the sample reaches the plateau, where the margin comes from the matrices too

  // From the file: the stored text reads back to the same bits.
  store::ResultCache reopened(dir.file("e.db"));
  for (std::size_t i = 0; i < designs.size(); ++i) {
    Workspace ws = using_store(&reopened);
    expect_same_bits(evaluate_design(design_of(designs[i], Model::multibody), range, ws), computed[i], "from the file");
    EXPECT_EQ(ws.counts.hits, 1);
    EXPECT_EQ(ws.counts.misses, 0);
  }
  EXPECT_EQ(reopened.stats().memory_hits, 0);

  Params bad = benchmark();
  bad.lam = 2.0;
  for (const Model model : {Model::closed_form, Model::multibody}) {
    Workspace ws = using_store(&reopened);
    const Evaluation e = evaluate_design(design_of(bad, model), range, ws);
    ASSERT_FALSE(e.realisable);
    EXPECT_EQ(e.errors.at(0).field, "lam");
    EXPECT_EQ(e.errors.at(0).message, "steer axis tilt must satisfy |lam| < pi/2");
    EXPECT_EQ(ws.counts.hits + ws.counts.misses, 0);
  }
}

// Every preset's multibody linearisation (benchmark and sevilla parametrisations) served by a
// ResultCache, from memory and from the file, is the freshly computed one, bit for bit.
TEST(StudyEvaluation, EveryPresetsCachedLinearisationIsTheComputedOne) {
  TempDir dir;
  ASSERT_FALSE(presets().empty());
  std::vector<Canonical> computed;
  {
    store::ResultCache cache(dir.file("p.db"));
    for (const Preset& preset : presets()) {
      const Design d = make_design(preset.bicycle, Model::multibody);
      Workspace none;
      computed.push_back(linearise(d, none));
      Workspace first = using_store(&cache);
      EXPECT_TRUE(same_bits(linearise(d, first), computed.back())) << preset.name;
      EXPECT_EQ(first.counts.misses, 1) << preset.name;
      EXPECT_EQ(first.counts.hits, 0) << preset.name;
      Workspace second = using_store(&cache);
      EXPECT_TRUE(same_bits(linearise(d, second), computed.back())) << preset.name;
      EXPECT_EQ(second.counts.hits, 1) << preset.name;
      EXPECT_EQ(second.counts.misses, 0) << preset.name;
    }
    cache.flush();
  }
  store::ResultCache reopened(dir.file("p.db"));
  for (std::size_t i = 0; i < presets().size(); ++i) {
    const Preset& preset = presets()[i];
    Workspace ws = using_store(&reopened);
    EXPECT_TRUE(same_bits(linearise(make_design(preset.bicycle, Model::multibody), ws), computed[i])) << preset.name;
    EXPECT_EQ(ws.counts.hits, 1) << preset.name;
  }
  EXPECT_EQ(reopened.stats().memory_hits, 0);  // every one of them read from the file
}

// The key of a design is its numbers exactly (core/design_key.h): keyed afresh from the same
// numbers (another Params, another name, or through the input boundary) it is the same key;
// any of the 26 parameters one ulp away, or 0 against -0, is another key.
TEST(StudyEvaluation, TheKeyOfADesignIsItsNumbersExactly) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::vector<double> speeds = {0, 10};
  int through_input = 0;
  for (int k = 0; k < 200; ++k) {
    Params p = benchmark();
    for (std::size_t i = 0; i < Params::kCount; ++i)
      if (k % 3 == 0 || i == k % Params::kCount) p[i] *= 1 + 0.3 * u(rng);
    if (k == 5) p.c = -0.0;
    if (k == 6) p.w = 1e-300;
    const Model model = k % 2 ? Model::multibody : Model::closed_form;
    const StoreKey key = design_key("linearisation", design_of(p, model), speeds);
    EXPECT_EQ(key.hash, key_hash(key.bytes));

    auto fresh_key = [&](const Params& numbers) {
      Params q;
      for (std::size_t i = 0; i < Params::kCount; ++i) q[i] = numbers[i];
      Design d{{"keyed afresh " + std::to_string(k), q}, model};
      return design_key("linearisation", d, std::vector<double>(speeds));
    };
    const StoreKey again = fresh_key(p);
    EXPECT_EQ(again.bytes, key.bytes) << k;
    EXPECT_EQ(again.hash, key.hash) << k;
    if (check(p).empty()) {
      const Params read = params_of(params_to_json(p));
      EXPECT_EQ(design_key("linearisation", design_of(read, model), speeds).bytes, key.bytes) << k;
      ++through_input;
    }

    for (std::size_t i = 0; i < Params::kCount; ++i) {
      Params q = p;
      q[i] = std::nextafter(q[i], INFINITY);
      const StoreKey changed = design_key("linearisation", design_of(q, model), speeds);
      EXPECT_NE(changed.bytes, key.bytes) << k << " " << kParamNames[i];
      EXPECT_NE(changed.hash, key.hash) << k << " " << kParamNames[i];
      const StoreKey changed_again = fresh_key(q);
      EXPECT_EQ(changed_again.bytes, changed.bytes) << k << " " << kParamNames[i];
      EXPECT_EQ(changed_again.hash, changed.hash) << k << " " << kParamNames[i];
    }
    if (k == 5) {
      Params plus = p;
      plus.c = 0.0;
      EXPECT_NE(design_key("linearisation", design_of(plus, model), speeds).bytes, key.bytes);
    }
  }
  EXPECT_GT(through_input, 100);
}

// What the pipeline asks the store for a multibody design: one lookup under
// design_key("linearisation", design), and on a miss one put of the matrices under it. A
// malformed value stored there makes linearise() throw (a corrupted cache is never taken for a
// result, nor for an unrealisable design).
TEST(StudyEvaluation, AMalformedStoredLinearisationThrows) {
  const Design d = design_of(benchmark(), Model::multibody);
  const StoreKey key = design_key("linearisation", d);
  RecordingStore recording;
  Workspace ws = using_store(&recording);
  Workspace none;
  const Canonical computed = linearise(d, none);
  EXPECT_TRUE(same_bits(linearise(d, ws), computed));
  ASSERT_EQ(recording.found.size(), 1u);
  EXPECT_EQ(recording.found[0].bytes, key.bytes);
  EXPECT_EQ(recording.found[0].hash, key.hash);
  ASSERT_EQ(recording.put_keys.size(), 1u);
  EXPECT_EQ(recording.put_keys[0].bytes, key.bytes);
  EXPECT_TRUE(same_bits(linearise(d, ws), computed));  // answered by the store
  EXPECT_EQ(ws.counts.hits, 1);
  EXPECT_EQ(ws.counts.misses, 1);
  EXPECT_EQ(recording.put_keys.size(), 1u);
  const std::string good = recording.values.at(key.bytes);

  TempDir dir;
  store::ResultCache cache(dir.file("m.db"));
  std::string garbled = good;
  garbled[garbled.find(' ') + 1] = 'x';
  for (const std::string& bad :
       {std::string(), std::string("not a linearisation"), good.substr(0, good.rfind(' ')), good + " 1", garbled}) {
    cache.put(key, bad);
    Workspace w = using_store(&cache);
    try {
      linearise(d, w);
      ADD_FAILURE() << "read \"" << bad << "\" as a linearisation";
    } catch (const ValidationError& e) {
      ADD_FAILURE() << "a malformed value taken for a broken rule: " << e.what();
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("malformed"), std::string::npos) << e.what();
    }
    Workspace w2 = using_store(&cache);
    EXPECT_THROW(evaluate_design(d, {0, 10}, w2), std::runtime_error) << bad;
  }
  cache.put(key, good);
  Workspace w = using_store(&cache);
  EXPECT_TRUE(same_bits(linearise(d, w), computed));
}

TEST(StudyEvaluation, PlateauMarginIsTheLeastUnstableGrowthRate) {
  // Zero trail, steep head, front mass centre far back: no self-stable speed up to 10 m/s.
  Params p = benchmark();
  p.c = 0;
  p.lam = 0.2;
  p.zB = -0.8;
  p.xH = 0.8;
  const SpeedRange range{0, 10};
  Workspace ws;
  const Evaluation e = evaluate_design(design_of(p, Model::closed_form), range, ws);
  ASSERT_TRUE(e.realisable);
  EXPECT_EQ(stable_length(e.stable_intervals, range), 0);
  ASSERT_TRUE(e.margin);
  // The margin is the least, over the grid of speeds, of the largest real part of the
  // eigenvalues (core's eigen-analysis, an independent route to the same numbers).
  const Canonical m = canonical_matrices(p);
  double least = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kMarginSpeeds; ++k) {
    const EigenResult r = eigen_at(m, 10.0 * k / (kMarginSpeeds - 1));
    double largest = -std::numeric_limits<double>::infinity();
    for (const auto& mode : r.modes) largest = std::max(largest, mode.s.real());
    least = std::min(least, largest);
  }
  EXPECT_NEAR(*e.margin, least, 1e-9);
  EXPECT_GT(*e.margin, 0);

  // The merit there is positive and falls as the design nears stability (more trail).
  const OptimiseSpec spec = parse_study_spec(must_show_optimisation()).optimise;
  const Score on_plateau = score(e, spec, range);
  EXPECT_GT(on_plateau.merit, 0);
  p.c = 0.005;
  const Evaluation closer = evaluate_design(design_of(p, Model::closed_form), range, ws);
  ASSERT_TRUE(closer.margin);
  EXPECT_LT(score(closer, spec, range).merit, on_plateau.merit);
}

// ---- Must show: the optimisation ----

TEST(StudyOptimisation, WidensTheBenchmarkBandAndIsNeverLookedUpInTheCache) {
  TempDir dir;
  store::ResultCache cache(dir.file("cache.db"));
  const json doc = must_show_optimisation();
  const StudyRun first = run(doc, cache);
  const StudySummary& s = first.summary;
  const SpeedRange range = first.spec.speed_range;

  // The base: the benchmark's band, as core computes it (4.29 to 6.02 m/s).
  ASSERT_TRUE(s.base && s.best);
  const double base_length = band_length(benchmark(), range);
  EXPECT_NEAR(base_length, 1.73, 0.005);
  EXPECT_EQ(*s.base->score.objective, base_length);

  // The best design: realisable by core's own check, inside the bounds, the other 19
  // parameters those of the base, and its band, recomputed by core, as reported.
  const Params best = params_of(first.result["best"]["parameters"]);
  EXPECT_TRUE(check(best).empty());
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    const auto& vars = first.spec.optimise.variables;
    const auto v = std::find_if(vars.begin(), vars.end(), [&](const Variable& x) { return x.parameter == i; });
    if (v == vars.end()) {
      EXPECT_EQ(best[i], benchmark()[i]) << kParamNames[i];
    } else {
      EXPECT_GE(best[i], v->min) << kParamNames[i];
      EXPECT_LE(best[i], v->max) << kParamNames[i];
    }
  }
  const double best_length = band_length(best, range);
  EXPECT_EQ(first.result["best"]["objective"].get<double>(), best_length);
  EXPECT_TRUE(first.result["best"]["feasible"].get<bool>());
  EXPECT_GT(best_length, base_length + 1.0) << "the band should widen by well over a metre per second";
  EXPECT_EQ(first.result["improvement"].get<double>(), best_length - base_length);
  const Band band = stability_band(canonical_matrices(best));
  const Sensitivities sens = band_sensitivities(best, band);
  EXPECT_EQ(first.result["best"]["band"], to_json(band, &sens));
  // History: one entry per evaluation, the best so far never getting worse.
  ASSERT_EQ(first.result["history"]["objective"].size(), static_cast<std::size_t>(s.evaluations));
  double running = -1;
  for (const json& b : first.result["history"]["best"]) {
    if (b.is_null()) continue;
    EXPECT_GE(b.get<double>(), running);
    running = b.get<double>();
  }
  EXPECT_EQ(running, best_length);
  EXPECT_EQ(s.evaluations, 1000);
  EXPECT_EQ(first.result["stop"]["reason"], "max_evaluations");
  // The cache policy (core/pipeline.h): a closed-form evaluation costs less than a lookup, so
  // the study asks the store nothing and stores nothing.
  EXPECT_EQ(first.result["statistics"]["cache_hits"], 0);
  EXPECT_EQ(first.result["statistics"]["cache_misses"], 0);
  EXPECT_EQ(first.result["statistics"]["not_computed"], 0);
  // The base's and the best's eigenvalues over the speed range, from core's sweep.
  EXPECT_EQ(first.result["best"]["eigenvalues"]["speeds"].size(), static_cast<std::size_t>(kResultSpeeds));

  // The same spec and seed again: every evaluation computed again, the same result.
  cache.flush();
  const StudyRun again = run(doc, cache);
  EXPECT_EQ(again.summary.cache.hits, 0);
  EXPECT_EQ(again.summary.cache.misses, 0);
  EXPECT_EQ(again.result, first.result);
  const auto st = cache.stats();
  EXPECT_EQ(st.hits + st.misses, 0);
  EXPECT_EQ(cache.committed_rows(), 0);
}

// The optimisation of "Must show" on the multibody model, whose linearisations the cache keeps:
// the first run computes and stores them, a rerun with the same spec and seed is answered from
// the cache, evaluation for evaluation, with the same result.
TEST(StudyOptimisation, OnTheMultibodyModelARerunComesFromTheCache) {
  TempDir dir;
  store::ResultCache cache(dir.file("cache.db"));
  const json doc = on_multibody(must_show_optimisation(300));
  const StudyRun first = run(doc, cache);
  const StudySummary& s = first.summary;
  const SpeedRange range = first.spec.speed_range;
  ASSERT_EQ(first.spec.model, Model::multibody);

  // The base and the best as the multibody model computes them (to round-off, the closed form's).
  ASSERT_TRUE(s.base && s.best);
  const double base_length = band_length(benchmark(), range, Model::multibody);
  EXPECT_EQ(*s.base->score.objective, base_length);
  EXPECT_NEAR(base_length, band_length(benchmark(), range), 1e-9);
  const Params best = params_of(first.result["best"]["parameters"]);
  EXPECT_EQ(first.result["best"]["objective"].get<double>(), band_length(best, range, Model::multibody));
  EXPECT_TRUE(first.result["best"]["feasible"].get<bool>());
  EXPECT_GT(first.result["best"]["objective"].get<double>(), base_length);
  EXPECT_EQ(s.evaluations, 300);

  // Every evaluation, and the base design, looked its linearisation up once; all but the
  // designs met twice were computed (and stored).
  EXPECT_EQ(s.cache.not_computed, 0);
  EXPECT_EQ(s.cache.hits + s.cache.misses, s.evaluations + 1);  // + the base design
  EXPECT_GT(s.cache.misses, 270);
  EXPECT_EQ(first.result["statistics"]["cache_hits"], s.cache.hits);
  EXPECT_EQ(first.result["statistics"]["cache_misses"], s.cache.misses);

  // The same spec and seed again: every evaluation from the cache, the same result.
  cache.flush();
  EXPECT_EQ(cache.committed_rows(), s.cache.misses);
  const StudyRun again = run(doc, cache);
  EXPECT_EQ(again.summary.cache.misses, 0);
  EXPECT_EQ(again.summary.cache.hits, again.summary.evaluations + 1);  // + the base design
  EXPECT_EQ(without_statistics(again.result), without_statistics(first.result));

  // And from the file, in a cache opened afresh.
  store::ResultCache reopened(dir.file("cache.db"));
  const StudyRun third = run(doc, reopened);
  EXPECT_EQ(third.summary.cache.misses, 0);
  EXPECT_EQ(third.summary.cache.hits, third.summary.evaluations + 1);
  EXPECT_EQ(without_statistics(third.result), without_statistics(first.result));
}

TEST(StudyOptimisation, SameSeedSameHistoryEvenInParallel) {
  auto fresh_run = [](const json& doc) {
    TempDir dir;
    store::ResultCache cache(dir.file("c.db"));
    return run(doc, cache).summary;
  };
  const StudySummary a = fresh_run(must_show_optimisation(400, 3));
  const StudySummary b = fresh_run(must_show_optimisation(400, 3));
  EXPECT_EQ(a.history_merit, b.history_merit);
  EXPECT_EQ(a.history_objective, b.history_objective);
  const StudySummary other = fresh_run(must_show_optimisation(400, 4));
  EXPECT_NE(other.history_merit, a.history_merit);  // the seed drives the stochastic default

  // Two studies at once on two threads (NLopt's generator is per thread).
  StudySummary c, d;
  std::thread t1([&] { c = fresh_run(must_show_optimisation(400, 3)); });
  std::thread t2([&] { d = fresh_run(must_show_optimisation(400, 4)); });
  t1.join();
  t2.join();
  EXPECT_EQ(c.history_merit, a.history_merit);
  EXPECT_EQ(d.history_merit, other.history_merit);
}

TEST(StudyOptimisation, LeavesThePlateau) {
  // A base with no self-stable speed in [0, 10] m/s; a deterministic local method climbs the
  // least-unstable margin onto the plateau's edge and beyond.
  json doc = must_show_optimisation(300);
  doc["base"] = {{"preset", "benchmark"}, {"overrides", {{"c", 0.0}, {"lam", 0.2}, {"zB", -0.8}, {"xH", 0.8}}}};
  doc["optimise"]["algorithm"] = "LN_NELDERMEAD";
  TempDir dir;
  store::ResultCache cache(dir.file("c.db"));
  const StudyRun r = run(doc, cache);
  EXPECT_EQ(*r.summary.base->score.objective, 0);
  EXPECT_TRUE(r.summary.base->evaluation.margin);
  const double best = band_length(params_of(r.result["best"]["parameters"]), r.spec.speed_range);
  EXPECT_GT(best, 1.0);
}

TEST(StudyOptimisation, ConstraintsAndUnrealisableDesigns) {
  json doc = must_show_optimisation(600);
  doc["optimise"]["constraints"] = {{"capsize_speed", {{"max", 8}}}};
  // zB may reach above 0: designs with the mass centre below the ground are checked, reported
  // as not realisable and never computed.
  doc["optimise"]["variables"]["zB"] = {{"min", -1.1}, {"max", 0.3}};
  TempDir dir;
  store::ResultCache cache(dir.file("c.db"));
  const StudyRun r = run(doc, cache);
  EXPECT_GT(r.summary.cache.not_computed, 0);
  int unrealisable = 0;
  for (const auto& x : r.summary.history_objective) unrealisable += !x;
  EXPECT_EQ(unrealisable, r.summary.cache.not_computed);
  const Params best = params_of(r.result["best"]["parameters"]);
  EXPECT_TRUE(check(best).empty());
  EXPECT_TRUE(r.result["best"]["feasible"].get<bool>());
  const Band band = stability_band(canonical_matrices(best));
  ASSERT_TRUE(band.capsize_speed);
  EXPECT_LE(*band.capsize_speed, 8.0);
  EXPECT_GT(r.result["best"]["objective"].get<double>(), *r.summary.base->score.objective);
}

TEST(StudyOptimisation, CancellationIsPolledBeforeEveryEvaluation) {
  TempDir dir;
  store::ResultCache cache(dir.file("c.db"));
  int asked = 0;
  const StudyRun r = run(must_show_optimisation(1000), cache, [&] { return ++asked > 123; });
  EXPECT_EQ(r.summary.reason, StopReason::cancelled);
  EXPECT_EQ(r.summary.evaluations, 123);
  EXPECT_EQ(r.result["history"]["objective"].size(), 123u);
  EXPECT_EQ(r.result["stop"]["reason"], "cancelled");
  EXPECT_TRUE(r.result["best"].is_object());  // it keeps what it computed

  const StudyRun sweep = run(trail_by_tilt_sweep(), cache, [n = 0]() mutable { return ++n > 77; });
  EXPECT_EQ(sweep.summary.reason, StopReason::cancelled);
  EXPECT_EQ(sweep.result["points"].size(), 77u);
}

// ---- Must show: the 50 x 50 sweep ----

TEST(StudySweep, TrailByTiltMapMatchesCore) {
  TempDir dir;
  store::ResultCache cache(dir.file("c.db"));
  const StudyRun r = run(trail_by_tilt_sweep(), cache);
  const auto& axes = r.spec.sweep.axes;
  ASSERT_EQ(r.result["points"].size(), 2500u);
  EXPECT_EQ(r.result["stop"]["reason"], "completed");
  EXPECT_EQ(r.summary.evaluations, 2500);

  // Unrealisable points (|lam| >= pi/2) are reported with the broken rule, not computed.
  std::size_t unrealisable = 0;
  for (std::size_t i = 0; i < 50; ++i)
    for (std::size_t j = 0; j < 50; ++j) {
      const json& pt = r.result["points"][i * 50 + j];
      EXPECT_EQ(pt["values"]["c"].get<double>(), axes[0].values[i]);
      EXPECT_EQ(pt["values"]["lam"].get<double>(), axes[1].values[j]);
      const bool realisable = axes[1].values[j] < std::numbers::pi / 2;
      ASSERT_EQ(pt["realisable"].get<bool>(), realisable) << pt.dump();
      if (!realisable) {
        ++unrealisable;
        EXPECT_EQ(pt["errors"][0]["field"], "lam");
        EXPECT_EQ(pt["errors"][0]["message"], "steer axis tilt must satisfy |lam| < pi/2");
        EXPECT_FALSE(pt.contains("stable_intervals"));
      }
    }
  EXPECT_EQ(unrealisable, 50u);
  EXPECT_EQ(r.summary.cache.not_computed, 50);
  // The closed form is never looked up (core/pipeline.h): no hits, no misses, nothing stored.
  EXPECT_EQ(r.summary.cache.hits, 0);
  EXPECT_EQ(r.summary.cache.misses, 0);
  cache.flush();
  EXPECT_EQ(cache.committed_rows(), 0);

  // Spot checks against core's band, computed directly.
  for (const auto& [i, j] : std::vector<std::pair<std::size_t, std::size_t>>{
           {0, 0}, {0, 48}, {49, 0}, {49, 48}, {22, 9}, {25, 15}, {30, 20}, {12, 33}, {40, 5}, {7, 44}}) {
    Params p = benchmark();
    p.c = axes[0].values[i];
    p.lam = axes[1].values[j];
    const Band band = stability_band(canonical_matrices(p));
    const json& pt = r.result["points"][i * 50 + j];
    json intervals = json::array();
    for (const auto& iv : band.stable_intervals) intervals.push_back({iv.lo, iv.hi ? json(*iv.hi) : json(nullptr)});
    EXPECT_EQ(pt["stable_intervals"], intervals) << "c = " << p.c << ", lam = " << p.lam;
    EXPECT_EQ(pt["weave_speed"], band.weave_speed ? json(*band.weave_speed) : json(nullptr));
    EXPECT_EQ(pt["capsize_speed"], band.capsize_speed ? json(*band.capsize_speed) : json(nullptr));
    EXPECT_EQ(pt["stable_range"].get<double>(), stable_length(band.stable_intervals, r.spec.speed_range));
  }
  // The map's best point is one of its points, and at least as good as every other.
  double longest = 0;
  for (const json& pt : r.result["points"])
    if (pt["realisable"].get<bool>()) longest = std::max(longest, pt["stable_range"].get<double>());
  EXPECT_GT(longest, 0);
  EXPECT_EQ(r.result["best"]["stable_range"].get<double>(), longest);
}

// The same map on the multibody model: each of the 2450 realisable designs' linearisations
// computed and stored once (the 50 unrealisable ones never computed nor looked up), the points
// those of the multibody pipeline, and the map again answered from the cache.
TEST(StudySweep, TrailByTiltOnTheMultibodyModelIsCached) {
  TempDir dir;
  store::ResultCache cache(dir.file("c.db"));
  const json doc = on_multibody(trail_by_tilt_sweep());
  const StudyRun r = run(doc, cache);
  const auto& axes = r.spec.sweep.axes;
  ASSERT_EQ(r.result["points"].size(), 2500u);
  EXPECT_EQ(r.result["stop"]["reason"], "completed");
  std::size_t unrealisable = 0;
  for (std::size_t i = 0; i < 50; ++i)
    for (std::size_t j = 0; j < 50; ++j) {
      const json& pt = r.result["points"][i * 50 + j];
      const bool realisable = axes[1].values[j] < std::numbers::pi / 2;
      ASSERT_EQ(pt["realisable"].get<bool>(), realisable) << pt.dump();
      unrealisable += !realisable;
    }
  EXPECT_EQ(unrealisable, 50u);
  EXPECT_EQ(r.summary.cache.not_computed, 50);
  EXPECT_EQ(r.summary.cache.misses, 2450);
  EXPECT_EQ(r.summary.cache.hits, 0);
  EXPECT_EQ(r.result["statistics"]["cache_misses"], 2450);

  for (const auto& [i, j] : std::vector<std::pair<std::size_t, std::size_t>>{{0, 0}, {49, 48}, {25, 15}, {7, 44}}) {
    Params p = benchmark();
    p.c = axes[0].values[i];
    p.lam = axes[1].values[j];
    const Band band = stability_band(computed_matrices(p, Model::multibody));
    const json& pt = r.result["points"][i * 50 + j];
    json intervals = json::array();
    for (const auto& iv : band.stable_intervals) intervals.push_back({iv.lo, iv.hi ? json(*iv.hi) : json(nullptr)});
    EXPECT_EQ(pt["stable_intervals"], intervals) << "c = " << p.c << ", lam = " << p.lam;
    EXPECT_EQ(pt["weave_speed"], band.weave_speed ? json(*band.weave_speed) : json(nullptr));
    EXPECT_EQ(pt["capsize_speed"], band.capsize_speed ? json(*band.capsize_speed) : json(nullptr));
  }

  cache.flush();
  EXPECT_EQ(cache.committed_rows(), 2450);
  const StudyRun again = run(doc, cache);
  EXPECT_EQ(again.summary.cache.hits, 2450);
  EXPECT_EQ(again.summary.cache.misses, 0);
  EXPECT_EQ(again.summary.cache.not_computed, 50);
  EXPECT_EQ(without_statistics(again.result), without_statistics(r.result));
}

// ---- Stored jobs ----

TEST(StudyJobs, TransitionsAndResumeFromTheStore) {
  TempDir dir;
  const std::string db = dir.file("s.db");
  store::ResultCache cache(db);
  store::StudiesStore studies(db);
  // On the multibody model, whose linearisations the cache keeps (core/pipeline.h).
  const json doc = on_multibody(must_show_optimisation(300));
  const StudySpec spec = parse_study_spec(doc);
  const std::int64_t id = studies.create("optimise", spec.name, spec_to_json(spec).dump(), 300);
  EXPECT_EQ(studies.get(id)->status, "queued");

  // An attempt interrupted after 120 evaluations goes back to the queue...
  JobOptions o;
  o.studies = &studies;
  o.cache = &cache;
  o.persist_every = std::chrono::milliseconds(0);
  int n = 0;
  o.interrupted = [&] { return ++n > 120; };
  EXPECT_EQ(run_stored_study(id, o).outcome, JobOutcome::requeued);
  auto row = studies.get(id);
  EXPECT_EQ(row->status, "queued");
  EXPECT_EQ(row->done, 120);
  EXPECT_TRUE(row->best);
  EXPECT_FALSE(row->has_result);
  const std::int64_t first_misses = cache.stats().misses;  // the distinct designs of its 121 lookups
  EXPECT_EQ(cache.stats().hits + first_misses, 121);       // + the base design

  // ... and the next attempt replays the 120 from the cache and ends as an uninterrupted run.
  o.interrupted = {};
  EXPECT_EQ(run_stored_study(id, o).outcome, JobOutcome::succeeded);
  row = studies.get(id);
  EXPECT_EQ(row->status, "succeeded");
  EXPECT_EQ(row->attempts, 2);
  const json result = json::parse(*studies.result(id));
  EXPECT_GE(result["statistics"]["cache_hits"].get<int>(), 121);  // the base and the 120 at least
  EXPECT_EQ(result["statistics"]["cache_hits"].get<int>() + result["statistics"]["cache_misses"].get<int>(), 301);
  TempDir other;
  store::ResultCache fresh(other.file("f.db"));
  const StudyRun uninterrupted = run(doc, fresh);
  EXPECT_EQ(without_statistics(result), without_statistics(uninterrupted.result));
  // It computed exactly the designs the first attempt had not: the uninterrupted run's less the
  // first attempt's.
  EXPECT_EQ(result["statistics"]["cache_misses"].get<std::int64_t>(),
            uninterrupted.summary.cache.misses - first_misses);

  // Ended studies stay ended.
  EXPECT_EQ(run_stored_study(id, o).outcome, JobOutcome::not_queued);
  EXPECT_FALSE(studies.cancel(id));
  const std::int64_t second = studies.create("optimise", "", spec_to_json(spec).dump(), 300);
  EXPECT_TRUE(studies.cancel(second));
  EXPECT_EQ(studies.get(second)->status, "cancelled");
  EXPECT_EQ(run_stored_study(second, o).outcome, JobOutcome::not_queued);
}

// A server starting on a database requeues the running studies whose process is gone, and leaves
// those of a live process (a `bikestab study run` on the same file) to it.
TEST(StudyJobs, ARunningStudyOfALiveProcessIsNotTakenOver) {
  TempDir dir;
  const std::string db = dir.file("o.db");
  store::StudiesStore studies(db);
  const StudySpec spec = parse_study_spec(must_show_optimisation(10));
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 6; ++i) {
    ids.push_back(studies.create("optimise", "", spec_to_json(spec).dump(), 10));
    ASSERT_TRUE(studies.start(ids.back()));
  }
  const std::string& me = store::StudiesStore::this_process();
  const std::string host = me.substr(0, me.rfind(' '));
  const pid_t live = fork();
  if (live == 0) {
    sleep(60);
    _exit(0);
  }
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  waitpid(dead, nullptr, 0);
  // Ended but not reaped: kill(pid, 0) still succeeds on it, yet it runs nothing.
  const pid_t zombie = fork();
  if (zombie == 0) _exit(0);
  siginfo_t info{};
  waitid(P_PID, static_cast<id_t>(zombie), &info, WEXITED | WNOWAIT);
  {
    store::Database d(db);
    auto set = [&](std::int64_t id, const std::string& owner, const char* updated) {
      d.prepare(std::string("UPDATE studies SET owner = ?, updated = strftime('%Y-%m-%dT%H:%M:%fZ', 'now', '") +
                updated + "') WHERE id = ?")
          .bind(1, owner)
          .bind(2, ids[static_cast<std::size_t>(id)])
          .step();
    };
    set(0, host + " " + std::to_string(live), "+0 seconds");  // alive here: left running
    set(1, host + " " + std::to_string(dead), "+0 seconds");  // gone: requeued
    set(2, "elsewhere 123", "+0 seconds");                    // another host, updated now: left
    set(3, "elsewhere 123", "-120 seconds");                  // another host, silent 2 min: requeued
    d.exec("UPDATE studies SET owner = NULL WHERE id = " + std::to_string(ids[4]));  // before migration 4
    set(5, host + " " + std::to_string(zombie), "+0 seconds");                       // a zombie here: requeued
  }
  EXPECT_EQ(studies.requeue_running(), 4);
  EXPECT_EQ(studies.get(ids[5])->status, "queued");
  waitpid(zombie, nullptr, 0);
  EXPECT_EQ(studies.get(ids[0])->status, "running");
  EXPECT_EQ(studies.get(ids[1])->status, "queued");
  EXPECT_EQ(studies.get(ids[2])->status, "running");
  EXPECT_EQ(studies.get(ids[3])->status, "queued");
  EXPECT_EQ(studies.get(ids[4])->status, "queued");
  kill(live, SIGKILL);
  waitpid(live, nullptr, 0);
  EXPECT_EQ(studies.requeue_running(), 1);  // its process ended: now it is taken over
  EXPECT_EQ(studies.get(ids[0])->status, "queued");
}

// ---- The API ----

class StudyApi : public ::testing::Test {
 protected:
  void start(server::StudyWorkerOptions w) {
    server::Options o;
    o.port = 0;
    o.db_path = dir.file("api.db");
    o.log = [](const std::string&) {};
    o.studies = w;
    srv = std::make_unique<server::Server>(o);
    srv->start();
    client = std::make_unique<httplib::Client>("127.0.0.1", srv->port());
  }
  void TearDown() override {
    client.reset();
    srv.reset();
  }
  httplib::Result post(const json& body) { return client->Post("/api/v1/studies", body.dump(), kJson); }
  json status(std::int64_t id) {
    auto r = client->Get(("/api/v1/studies/" + std::to_string(id)).c_str());
    EXPECT_TRUE(r && r->status == 200);
    return r ? json::parse(r->body) : json();
  }
  json wait_until_ended(std::int64_t id) {
    json s;
    EXPECT_TRUE(eventually([&] {
      s = status(id);
      const std::string st = s.value("status", "");
      return st == "succeeded" || st == "failed" || st == "cancelled";
    }));
    return s;
  }
  TempDir dir;
  std::unique_ptr<server::Server> srv;
  std::unique_ptr<httplib::Client> client;
};

TEST_F(StudyApi, RunsAStudyAndAnswersARepeatFromTheCache) {
  start({.workers = 1, .max_queued = 4});
  // On the multibody model, whose linearisations the cache keeps (core/pipeline.h).
  const json doc = on_multibody(must_show_optimisation(300));
  auto r = post(doc);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), kJson);
  const json created = json::parse(r->body);
  const std::int64_t id = created["id"];
  EXPECT_EQ(r->get_header_value("Location"), "/api/v1/studies/" + std::to_string(id));
  EXPECT_EQ(created["kind"], "optimise");
  EXPECT_EQ(created["progress"]["total"], 300);

  const json ended = wait_until_ended(id);
  EXPECT_EQ(ended["status"], "succeeded");
  EXPECT_EQ(ended["attempts"], 1);
  EXPECT_EQ(ended["spec"], spec_to_json(parse_study_spec(doc)));
  auto res = client->Get(ended["links"]["result"].get<std::string>().c_str());
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  const json result = json::parse(res->body);
  TempDir other;
  store::ResultCache fresh(other.file("f.db"));
  EXPECT_EQ(without_statistics(result), without_statistics(run(doc, fresh).result));

  // The same study again: answered from the server's cache, hit count reported.
  auto again = post(doc);
  ASSERT_TRUE(again && again->status == 202);
  const std::int64_t id2 = json::parse(again->body)["id"];
  EXPECT_EQ(wait_until_ended(id2)["cache_hits"], 301);
  const json result2 = json::parse(client->Get(("/api/v1/studies/" + std::to_string(id2) + "/result").c_str())->body);
  EXPECT_EQ(result2["statistics"]["cache_misses"], 0);
  EXPECT_EQ(without_statistics(result2), without_statistics(result));

  // The list, newest first.
  auto list = client->Get("/api/v1/studies");
  ASSERT_TRUE(list && list->status == 200);
  const json studies = json::parse(list->body);
  ASSERT_EQ(studies.size(), 2u);
  EXPECT_EQ(studies[0]["id"], id2);
  EXPECT_EQ(studies[1]["id"], id);
  EXPECT_FALSE(studies[0].contains("spec"));

  // The same optimisation on the closed form: never looked up in the cache, however often run.
  for (int k = 0; k < 2; ++k) {
    auto closed = post(must_show_optimisation(300));
    ASSERT_TRUE(closed && closed->status == 202);
    const std::int64_t cid = json::parse(closed->body)["id"];
    EXPECT_EQ(wait_until_ended(cid)["cache_hits"], 0);
    const json cres = json::parse(client->Get(("/api/v1/studies/" + std::to_string(cid) + "/result").c_str())->body);
    EXPECT_EQ(cres["statistics"]["cache_hits"], 0);
    EXPECT_EQ(cres["statistics"]["cache_misses"], 0);
  }
}

TEST_F(StudyApi, ErrorsAreProblemDocuments) {
  start({.workers = 0, .max_queued = 2});
  auto problem = [](const httplib::Result& r) {
    EXPECT_EQ(r->get_header_value("Content-Type"), kProblem);
    return json::parse(r->body);
  };
  json doc = must_show_optimisation();
  doc["optimise"]["max_evaluations"] = 200'000;
  auto r = post(doc);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422);
  json p = problem(r);
  EXPECT_EQ(p["type"], "/problems/invalid-input");
  EXPECT_EQ(p["errors"][0]["field"], "optimise.max_evaluations");
  EXPECT_EQ(p["errors"][0]["value"], "200000");
  EXPECT_EQ(p["errors"][0]["message"], "must be in [1, 100000]");

  json sweep = trail_by_tilt_sweep();
  sweep["sweep"]["axes"][0]["steps"] = 1000;
  r = post(sweep);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422);
  p = problem(r);
  EXPECT_EQ(p["errors"][0]["field"], "sweep.axes");
  EXPECT_EQ(p["errors"][0]["value"], "50000 grid points");

  r = client->Post("/api/v1/studies", "{\"kind\":", kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(problem(r)["type"], "/problems/malformed-json");

  // No workers here: studies wait, up to the limit; the next is refused with 429.
  ASSERT_EQ(post(must_show_optimisation())->status, 202);
  ASSERT_EQ(post(must_show_optimisation())->status, 202);
  r = post(must_show_optimisation());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 429);
  p = problem(r);
  EXPECT_EQ(p["type"], "/problems/too-many-studies");
  EXPECT_EQ(p["status"], 429);
  EXPECT_EQ(p["detail"],
            "2 studies are waiting, the limit is 2; retry when one has started, or cancel one (DELETE "
            "/api/v1/studies/{id})");

  // A queued study has no result yet; cancelling it frees a place.
  r = client->Get("/api/v1/studies/1/result");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 409);
  EXPECT_EQ(problem(r)["type"], "/problems/result-not-ready");
  r = client->Delete("/api/v1/studies/1");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body)["status"], "cancelled");
  // A second DELETE deletes the cancelled study; a third finds nothing.
  r = client->Delete("/api/v1/studies/1");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body), json({{"id", 1}, {"deleted", true}}));
  EXPECT_EQ(client->Delete("/api/v1/studies/1")->status, 404);
  EXPECT_EQ(post(must_show_optimisation())->status, 202);

  for (const char* path :
       {"/api/v1/studies/99", "/api/v1/studies/abc", "/api/v1/studies/0", "/api/v1/studies/99/result"}) {
    r = client->Get(path);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 404) << path;
    EXPECT_EQ(problem(r)["type"], "/problems/not-found");
  }
  r = client->Delete("/api/v1/studies/99");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
  r = client->Put("/api/v1/studies/1", "{}", kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  EXPECT_EQ(r->get_header_value("Allow"), "GET, HEAD, DELETE, OPTIONS");
}

TEST_F(StudyApi, CancelStopsARunningStudyAndKeepsWhatItComputed) {
  start({.workers = 1, .max_queued = 4});
  json doc = must_show_optimisation(kMaxEvaluations);
  doc["optimise"]["xtol_rel"] = 0;
  const std::int64_t id = json::parse(post(doc)->body)["id"];
  ASSERT_TRUE(eventually([&] {
    const json s = status(id);
    return s["status"] == "running" && s["progress"]["done"].get<int>() > 0;
  }));
  auto r = client->Delete(("/api/v1/studies/" + std::to_string(id)).c_str());
  ASSERT_TRUE(r);
  // 200, not 202: the worker stopped and stored its result within the second DELETE waits.
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(json::parse(r->body)["status"], "cancelled");
  auto res = client->Get(("/api/v1/studies/" + std::to_string(id) + "/result").c_str());
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  const json result = json::parse(res->body);
  EXPECT_EQ(result["stop"]["reason"], "cancelled");
  const int done = result["evaluations"];
  EXPECT_GT(done, 0);
  EXPECT_LT(done, kMaxEvaluations);
  EXPECT_EQ(result["history"]["objective"].size(), static_cast<std::size_t>(done));
  EXPECT_TRUE(result["best"].is_object());
  EXPECT_EQ(status(id)["progress"]["done"], done);
  // A finished study is deleted, its result with it.
  const std::int64_t small = json::parse(post(must_show_optimisation(20))->body)["id"];
  wait_until_ended(small);
  r = client->Delete(("/api/v1/studies/" + std::to_string(small)).c_str());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body), json({{"id", small}, {"deleted", true}}));
  EXPECT_EQ(client->Get(("/api/v1/studies/" + std::to_string(small) + "/result").c_str())->status, 404);
}

TEST_F(StudyApi, DocumentedExampleIsAccepted) {
  start({.workers = 1, .max_queued = 4});
  const json doc = json::parse(std::string(server::openapi_document()));
  const json& op = doc["paths"]["/api/v1/studies"]["post"];
  auto r = post(op["requestBody"]["content"][kJson]["example"]);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const json body = json::parse(r->body);
  const json& schema = doc["components"]["schemas"]["StudyStatus"];
  for (const auto& field : schema["required"]) EXPECT_TRUE(body.contains(field.get<std::string>())) << field;
  for (const auto& [key, value] : body.items()) EXPECT_TRUE(schema["properties"].contains(key)) << key;
  const json ended = wait_until_ended(body["id"]);
  EXPECT_EQ(ended["status"], "succeeded");
  for (const auto& [key, value] : ended.items()) EXPECT_TRUE(schema["properties"].contains(key)) << key;
  const json result =
      json::parse(client->Get(("/api/v1/studies/" + std::to_string(body["id"].get<int>()) + "/result").c_str())->body);
  for (const auto& field : doc["components"]["schemas"]["StudyResult"]["required"])
    EXPECT_TRUE(result.contains(field.get<std::string>())) << field;
}

// ---- The CLI ----

// stdout, and stderr unless `quiet`.
std::string run_cli(const std::string& args, int* status = nullptr, bool quiet = false) {
  const test::CliRun r = test::run_cli(args, !quiet);
  if (status) *status = r.status;
  return r.out;
}

TEST(StudyCli, RunListShow) {
  TempDir dir;
  const std::string spec = dir.file("spec.json");
  // On the multibody model, whose linearisations the cache keeps (core/pipeline.h).
  std::ofstream(spec) << on_multibody(must_show_optimisation(200)).dump(2);
  const std::string db = dir.file("cli.db");
  int rc = -1;
  const std::string out = run_cli("study run " + spec + " --db " + db, &rc);
  EXPECT_EQ(rc, 0) << out;
  // Not a terminal: plain progress lines, no bar.
  EXPECT_NE(out.find("progress 20/200 evaluations (10%)"), std::string::npos) << out;
  EXPECT_EQ(out.find('\r'), std::string::npos);
  EXPECT_NE(out.find("study 1 (optimise) succeeded"), std::string::npos) << out;
  EXPECT_NE(out.find("base: self-stable from 4.2924 to 6.0243 m/s; stable_range 1.7319 m/s"), std::string::npos) << out;

  const std::string js = run_cli("study run " + spec + " --db " + db + " --json", &rc, true);
  EXPECT_EQ(rc, 0);
  const json result = json::parse(js);
  EXPECT_EQ(result["statistics"]["cache_misses"], 0);
  EXPECT_EQ(result["statistics"]["cache_hits"], 201);  // every evaluation and the base design

  const std::string list = run_cli("study list --db " + db, &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(list.find("     2  optimise  succeeded  200/200"), std::string::npos) << list;
  EXPECT_NE(list.find("     1  optimise  succeeded  200/200"), std::string::npos) << list;
  const json shown = json::parse(run_cli("study show 2 --db " + db + " --json", &rc, true));
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(shown["result"], result);
  EXPECT_EQ(shown["status"], "succeeded");

  run_cli("study show 7 --db " + db, &rc);
  EXPECT_EQ(rc, 2);
  std::ofstream(spec) << R"({"kind": "optimise", "base": {"preset": "benchmark"}})";
  const std::string bad = run_cli("study run " + spec + " --db " + db, &rc);
  EXPECT_EQ(rc, 3);
  EXPECT_NE(bad.find("optimise = missing: required for a study of kind \"optimise\""), std::string::npos) << bad;
}

// Text from users reaches the terminal escaped: a study named with escape sequences (clear the
// screen, set the window title, a C1 CSI, a right-to-left override, a byte that is not UTF-8)
// is listed with each of them written out, and ordinary UTF-8 as it is.
TEST(StudyCli, ControlCharactersInUserTextArePrintedEscaped) {
  TempDir dir;
  const std::string db = dir.file("names.db");
  const std::string name =
      "\x1b[2J\x1b]0;pwned\x07 \xc2\x9b"
      "31m \xe2\x80\xae txt \xff caf\xc3\xa9 \\x1b";
  {
    store::StudiesStore studies(db);
    const StudySpec spec = parse_study_spec(must_show_optimisation(10));
    studies.create("optimise", name, spec_to_json(spec).dump(), 10);
  }
  const std::string escaped = "\\x1b[2J\\x1b]0;pwned\\x07 \\u009b31m \\u202e txt \\xff caf\xc3\xa9 \\x1b";
  int rc = -1;
  for (const std::string flags : {"", " --csv"}) {
    const std::string list = run_cli("study list --db " + db + flags, &rc);
    EXPECT_EQ(rc, 0) << list;
    EXPECT_NE(list.find(escaped), std::string::npos) << list;
    EXPECT_EQ(list.find('\x1b'), std::string::npos) << flags;
    EXPECT_EQ(list.find('\x07'), std::string::npos) << flags;
    EXPECT_EQ(list.find("\xc2\x9b"), std::string::npos) << flags;
    EXPECT_EQ(list.find("\xe2\x80\xae"), std::string::npos) << flags;
  }
  // An error message that quotes a key of the user's file.
  const std::string bike = dir.file("bike.json");
  std::ofstream(bike) << R"({"preset": "benchmark", "overrides": {"\u001b[31mc": 0.08}})";
  const std::string err = test::run_cli("band --bike " + bike, true).out;
  EXPECT_NE(err.find("\\x1b[31mc"), std::string::npos) << err;
  EXPECT_EQ(err.find('\x1b'), std::string::npos) << err;
}

// ---- Must show: kill -9 of a real server in mid-study, restart, same result ----

// The linearisations committed to the result cache (the part of a multibody evaluation it keeps).
std::int64_t committed_evaluations(const std::string& db) {
  store::Database d(db);
  auto st =
      d.prepare("SELECT count(*) FROM results WHERE instr(canonical, char(10) || 'kind linearisation' || char(10))");
  return st.step() ? st.integer(0) : 0;
}

// The study of the restart tests, on the multibody model, whose linearisations the cache keeps
// (core/pipeline.h), so that a resumed run has something to replay; big enough to be caught
// running (~30 us an evaluation), every evaluation made.
constexpr int kRestartEvaluations = 10'000;
json restart_study() {
  json doc = on_multibody(must_show_optimisation(kRestartEvaluations, 5));
  doc["optimise"]["xtol_rel"] = 0;
  return doc;
}

// The status document of study `id` on the server at `port` (null when it does not answer 200).
json study_status(httplib::Client& client, std::int64_t id) {
  auto s = client.Get(("/api/v1/studies/" + std::to_string(id)).c_str());
  return s && s->status == 200 ? json::parse(s->body) : json();
}

// Submits `doc` and waits until `caught(status)` holds: the study's id, or 0 when either fails.
std::int64_t submit_and_catch(int port, const json& doc, const std::function<bool(const json&)>& caught) {
  httplib::Client client("127.0.0.1", port);
  auto r = client.Post("/api/v1/studies", doc.dump(), kJson);
  if (!r || r->status != 202) {
    ADD_FAILURE() << (r ? r->body : "no answer");
    return 0;
  }
  const std::int64_t id = json::parse(r->body)["id"];
  return eventually([&] {
    const json status = study_status(client, id);
    return !status.is_null() && caught(status);
  })
             ? id
             : 0;
}

// Waits (up to 120 s) for study `id` to succeed: its last status document.
json wait_until_succeeded(int port, std::int64_t id) {
  httplib::Client client("127.0.0.1", port);
  json ended;
  EXPECT_TRUE(eventually(
      [&] {
        ended = study_status(client, id);
        return !ended.is_null() && ended["status"] == "succeeded";
      },
      std::chrono::seconds(120)))
      << ended.dump();
  return ended;
}

TEST(StudyServeProcess, KillMinus9InMidStudyThenRestartGivesTheUninterruptedResult) {
  TempDir dir;
  const std::string db = dir.file("studies.db");
  const json doc = restart_study();

  test::ServeProcess first(db, dir.file("serve1.log"));
  ASSERT_GT(first.port(), 0) << "bikestab serve did not start";
  const std::int64_t id = submit_and_catch(first.port(), doc, [&](const json& j) {
    return j["status"] == "running" && j["progress"]["done"] > 0 && committed_evaluations(db) > 0;
  });
  ASSERT_GT(id, 0);
  const int wstatus = first.signal_and_wait(SIGKILL);
  ASSERT_TRUE(WIFSIGNALED(wstatus) && WTERMSIG(wstatus) == SIGKILL);
  std::int64_t committed = 0;
  {
    store::StudiesStore studies(db);
    const auto row = studies.get(id);
    ASSERT_TRUE(row);
    ASSERT_EQ(row->status, "running") << "the study ended before the kill: make it bigger";
    EXPECT_FALSE(row->has_result);
    committed = committed_evaluations(db);
    EXPECT_GT(committed, 0);
  }

  // A new server on the same file resumes the study and finishes it.
  test::ServeProcess second(db, dir.file("serve2.log"));
  ASSERT_GT(second.port(), 0);
  const json ended = wait_until_succeeded(second.port(), id);
  json result;
  {
    httplib::Client client("127.0.0.1", second.port());
    auto r = client.Get(("/api/v1/studies/" + std::to_string(id) + "/result").c_str());
    ASSERT_TRUE(r && r->status == 200);
    result = json::parse(r->body);
  }
  second.signal_and_wait(SIGTERM);

  EXPECT_EQ(ended["attempts"], 2);
  // The resumed run replayed from the cache every evaluation the first had committed...
  EXPECT_GE(result["statistics"]["cache_hits"].get<std::int64_t>(), committed);
  // ... and its result is that of a run never interrupted.
  TempDir other;
  store::ResultCache fresh(other.file("fresh.db"));
  const StudyRun uninterrupted = run(doc, fresh);
  EXPECT_EQ(result["evaluations"], kRestartEvaluations);
  EXPECT_EQ(without_statistics(result), without_statistics(uninterrupted.result));
}

// The killed server is still a zombie (its parent has not reaped it) when the new one starts:
// its pid still answers kill(pid, 0), yet the study it ran is taken over and finishes.
TEST(StudyServeProcess, ARestartWhileTheKilledServerIsAnUnreapedZombieResumesItsStudy) {
  TempDir dir;
  const std::string db = dir.file("zombie.db");

  test::ServeProcess first(db, dir.file("serve1.log"));
  ASSERT_GT(first.port(), 0) << "bikestab serve did not start";
  const std::int64_t id =
      submit_and_catch(first.port(), restart_study(), [](const json& j) { return j["status"] == "running"; });
  ASSERT_GT(id, 0);
  ASSERT_EQ(first.signal_and_leave_zombie(SIGKILL), SIGKILL);
  ASSERT_EQ(store::StudiesStore(db).get(id)->status, "running") << "the study ended before the kill";

  test::ServeProcess second(db, dir.file("serve2.log"));
  ASSERT_GT(second.port(), 0);
  const json ended = wait_until_succeeded(second.port(), id);
  EXPECT_EQ(ended["attempts"], 2);
  EXPECT_EQ(ended["progress"]["done"], kRestartEvaluations);
  second.signal_and_wait(SIGTERM);
  first.signal_and_wait(SIGKILL);  // reaps the zombie
}

}  // namespace
}  // namespace bikestab::studies
