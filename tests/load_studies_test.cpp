// Loads as study variables (docs/STUDIES.md, "Loads as study variables"): a sweep axis or a
// variable naming a field of one of the base's added loads ("loads[0].mass",
// "loads[1].position.x"). References are computed independently: each point's design read again
// through the design input (core/input.h's read_bicycle with the load's field changed in the
// JSON) and evaluated by the pipeline without a store; the optimum of a 1-D case by a fine grid
// and golden-section search over such direct evaluations. Also: the names' errors, the cache
// rows of designs that differ only in a load, samples, multi-starts, the CLI with shards, and the
// API on a real loopback server.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "core/input.h"
#include "core/pipeline.h"
#include "server/server.h"
#include "store/result_cache.h"
#include "store/studies_store.h"
#include "studies/runner.h"
#include "studies/sampled.h"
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

// The benchmark bicycle with a child seat (loads[0], on the rear frame), a front basket
// (loads[1]) and a pair of panniers (loads[2], loads[3], either side: off the centre plane).
json loaded_base() {
  return {{"preset", "benchmark"},
          {"loads",
           {{{"body", "rear"}, {"shape", "point"}, {"mass", 10}, {"position", {-0.2, -0.8}}},
            {{"body", "front"},
             {"shape", "cuboid"},
             {"mass", 3},
             {"sides", {0.3, 0.25, 0.2}},
             {"position", {1.0, -0.85}}},
            {{"body", "rear"}, {"shape", "point"}, {"mass", 4}, {"position", {-0.15, 0.2, -0.4}}},
            {{"body", "rear"}, {"shape", "point"}, {"mass", 4}, {"position", {-0.15, -0.2, -0.4}}}}}};
}

json sweep_doc(const json& base, const json& axes, const char* model = "closed-form") {
  return {{"kind", "sweep"}, {"base", base}, {"model", model}, {"sweep", {{"axes", axes}}}};
}

// The base JSON with one load field changed, as a user would write it.
void set_field(json& base, const std::string& name, double x) {
  const std::size_t i = std::stoul(name.substr(6));
  json& l = base["loads"][i];
  if (name.ends_with(".mass")) {
    l["mass"] = x;
  } else {
    json& p = l["position"];
    const bool two = p.size() == 2;
    if (name.ends_with(".position.x")) p[0] = x;
    if (name.ends_with(".position.z")) p[two ? 1 : 2] = x;
  }
}

// A design read through the input boundary.
Params params_of(const json& bicycle) {
  return std::get<Params>(parse_bicycle(bicycle, "bicycle").params);
}

Evaluation direct(const Params& p, Model model, const SpeedRange& range) {
  Workspace ws;  // no store: computed
  return evaluate_design({{{}, p}, model}, range, ws);
}


void expect_same_params(const Params& a, const Params& b, const std::string& what) {
  for (std::size_t i = 0; i < Params::kCount; ++i) EXPECT_EQ(bits(a[i]), bits(b[i])) << what << " " << kParamNames[i];
}

struct StudyRun {
  StudySpec spec;
  StudySummary summary;
  json result;
};

StudyRun run(const json& doc, ResultStore* cache = nullptr) {
  StudyRun r{parse_study_spec(doc), {}, {}};
  StudyOptions o;
  o.cache = cache;
  r.summary = run_study(r.spec, o);
  r.result = result_to_json(r.spec, r.summary);
  return r;
}

json without_statistics(json result) {
  result.erase("statistics");
  return result;
}

// ---- Names ----

TEST(LoadStudySpec, NamesAreReadAgainstTheBaseLoads) {
  const std::string rule =
      "must be one of the 26 benchmark parameters or a field of one of the base's loads: loads[<i>].mass, "
      "loads[<i>].position.x or loads[<i>].position.z";
  auto axis_doc = [](const json& base, const char* name) {
    return sweep_doc(base, {{{"parameter", name}, {"values", {1, 2}}}});
  };
  expect_spec_error(axis_doc(loaded_base(), "loads[4].mass"), "sweep.axes[0].parameter", "\"loads[4].mass\"",
                    "no such load: the base design has 4 loads: loads[0] to loads[3]");
  expect_spec_error(axis_doc({{"preset", "benchmark"}}, "loads[0].mass"), "sweep.axes[0].parameter", "\"loads[0].mass\"",
                    "no such load: the base design has no loads (give them in base.loads)");
  for (const char* bad : {"loads[0].colour", "loads[x].mass", "loads[01].mass", "loads[0]mass", "loads[0].position",
                          "loads[-1].mass", "loads[].mass"})
    expect_spec_error(axis_doc(loaded_base(), bad), "sweep.axes[0].parameter", json(bad).dump(), rule);
  expect_spec_error(axis_doc(loaded_base(), "loads[0].position.y"), "sweep.axes[0].parameter", "\"loads[0].position.y\"",
                    "a load's y cannot be a study variable: the loads of a frame must stay symmetric about the x-z plane "
                    "(vary mass, position.x or position.z)");
  // A pannier: one of a pair off the centre plane; varied alone it would break the symmetry.
  json opt = {{"kind", "optimise"},
              {"base", loaded_base()},
              {"optimise", {{"variables", {{"loads[2].mass", {{"min", 0}, {"max", 8}}}}}}}};
  expect_spec_error(opt, "optimise.variables.loads[2].mass", "\"loads[2].mass\"",
                    "loads[2] is not symmetric about the x-z plane by itself (y = 0.2 m, or a rotation that tilts it "
                    "sideways): varied alone it would make the bicycle asymmetric; only a load on the centre plane can "
                    "be a study variable");
  // A rotation about x tilts the basket sideways: its products of inertia Ixy, Iyz.
  json tilted = loaded_base();
  tilted["loads"][1]["rotation"] = {0.3, 0, 0};
  tilted["loads"].erase(2);
  tilted["loads"].erase(2);
  tilted["loads"].push_back(tilted["loads"][1]);  // its mirror image: together symmetric
  tilted["loads"][2]["rotation"] = {-0.3, 0, 0};
  ASSERT_NO_THROW(parse_bicycle(tilted, "base"));
  expect_spec_error(axis_doc(tilted, "loads[1].mass"), "sweep.axes[0].parameter", "\"loads[1].mass\"",
                    "loads[1] is not symmetric about the x-z plane by itself (y = 0 m, or a rotation that tilts it "
                    "sideways): varied alone it would make the bicycle asymmetric; only a load on the centre plane can "
                    "be a study variable");
  // A mass is >= 0: a list's values, a range's from, a variable's min.
  expect_spec_error(sweep_doc(loaded_base(), {{{"parameter", "loads[0].mass"}, {"values", {5, -1}}}}),
                    "sweep.axes[0].values[1]", "-1", "a load's mass must be >= 0 kg");
  expect_spec_error(sweep_doc(loaded_base(), {{{"parameter", "loads[0].mass"}, {"from", -2}, {"to", 5}, {"steps", 3}}}),
                    "sweep.axes[0].from", "-2", "a load's mass must be >= 0 kg");
  opt["optimise"]["variables"] = {{"loads[0].mass", {{"min", -1}, {"max", 20}}}};
  expect_spec_error(opt, "optimise.variables.loads[0].mass.min", "-1", "a load's mass must be >= 0 kg");
  // The base's value inside the bounds of an optimisation (it starts there).
  opt["optimise"]["variables"] = {{"loads[0].mass", {{"min", 12}, {"max", 20}}}};
  expect_spec_error(opt, "optimise.variables.loads[0].mass", R"({"max":20,"min":12})",
                    "the base design's value 10 must lie inside [min, max]: the optimisation starts there");
  // One target once.
  expect_spec_error(sweep_doc(loaded_base(), {{{"parameter", "loads[0].mass"}, {"values", {1}}},
                                         {{"parameter", "loads[0].mass"}, {"values", {2}}}}),
                    "sweep.axes[1].parameter", "\"loads[0].mass\"",
                    "must differ from sweep.axes[0].parameter");
  // Not a study variable of a base that fails to read: its own error comes first, and the
  // name's spelling is still checked.
  json broken = loaded_base();
  broken["loads"][0]["mass"] = -3;
  expect_spec_error(axis_doc(broken, "loads[0].mass"), "base.loads[0].mass", "-3", "must be >= 0");
}

TEST(LoadStudySpec, NormalisedFormRoundTripsWithParametersFirst) {
  const json doc = {{"kind", "sample"},
                    {"base", loaded_base()},
                    {"sample",
                     {{"variables",
                       {{"loads[1].position.z", {{"min", -1.0}, {"max", -0.7}}},
                        {"loads[0].mass", {{"min", 0}, {"max", 30}}},
                        {"c", {{"min", 0.05}, {"max", 0.12}}},
                        {"loads[0].position.x", {{"min", -0.4}, {"max", 0.1}}}}},
                      {"designs", 8}}}};
  const StudySpec s = parse_study_spec(doc);
  std::vector<std::string> names;
  for (const auto& v : s.sample.variables) names.push_back(v.name());
  EXPECT_EQ(names, (std::vector<std::string>{"c", "loads[0].mass", "loads[0].position.x", "loads[1].position.z"}));
  const json canonical = spec_to_json(s);
  EXPECT_EQ(spec_to_json(parse_study_spec(canonical)), canonical);
  EXPECT_EQ(canonical["base"], loaded_base());
  // The base's values of its targets.
  EXPECT_EQ(s.base_values(s.sample.variables), (std::vector<double>{0.08, 10, -0.2, -0.85}));
  // Without a load variable, the base's parameters; with the base's own values, add_loads gives
  // them back bit for bit.
  const std::vector<double> x = s.base_values(s.sample.variables);
  expect_same_params(s.params_at(s.sample.variables, x), s.base_params(), "base values");
  expect_same_params(s.base_params(), params_of(loaded_base()), "base");
}

// ---- Sweeps ----

// Every point of a sweep over a load's mass and another load's position is the design read
// through the design input with those fields changed, evaluated by the pipeline: bit for bit.
TEST(LoadStudySweep, EachPointIsTheDesignThroughTheDesignInputBitForBit) {
  json rider_base = {{"preset", "browser"},
                     {"rider", {{"preset", "jason"}}},
                     {"loads", {{{"body", "rear"}, {"shape", "point"}, {"mass", 10}, {"position", {-0.3, -0.9}}}}}};
  struct Case {
    json base, axes;
  };
  const std::vector<Case> cases = {
      {loaded_base(),
       {{{"parameter", "loads[0].mass"}, {"from", 0}, {"to", 30}, {"steps", 7}},
        {{"parameter", "loads[1].position.x"}, {"values", {0.9, 1.1}}}}},
      // A rider on the bicycle: lumped into the rear frame first, then the load (core/loads).
      {rider_base,
       {{{"parameter", "loads[0].position.z"}, {"from", -1.2}, {"to", -0.6}, {"steps", 4}},
        {{"parameter", "c"}, {"values", {0.06, 0.1}}}}},
  };
  for (const auto& c : cases) {
    const json doc = sweep_doc(c.base, c.axes);
    SCOPED_TRACE(doc.dump());
    const StudyRun r = run(doc);
    const auto& axes = r.spec.sweep.axes;
    ASSERT_EQ(r.summary.points.size(), axes[0].values.size() * axes[1].values.size());
    std::set<std::uint64_t> weave;
    for (std::size_t k = 0; k < r.summary.points.size(); ++k) {
      const SweepPoint& pt = r.summary.points[k];
      json b = c.base;
      Params want{};
      if (axes[1].load) {
        for (std::size_t a = 0; a < axes.size(); ++a) set_field(b, axes[a].name(), pt.values[a]);
        want = params_of(b);
      } else {  // a parameter of the loaded bicycle
        set_field(b, axes[0].name(), pt.values[0]);
        want = params_of(b);
        want[axes[1].parameter] = pt.values[1];
      }
      const std::string what = "point " + std::to_string(k);
      expect_same_params(r.spec.params_at(axes, pt.values), want, what);
      expect_same_bits(pt.evaluation, direct(want, Model::closed_form, r.spec.speed_range), what);
      const json& pj = r.result["points"][k];
      EXPECT_EQ(pj["values"][axes[0].name()].get<double>(), pt.values[0]);
      ASSERT_TRUE(pt.evaluation.weave_speed) << what;
      weave.insert(bits(*pt.evaluation.weave_speed));
    }
    // The loads matter: every point's weave speed differs.
    EXPECT_EQ(weave.size(), r.summary.points.size());
    EXPECT_EQ(r.result["axes"][0]["parameter"], axes[0].name());
  }
}

// Designs that differ only in a load never share a cache row: on the multibody model (whose
// linearisations the cache keeps), every point is a miss, a rerun all hits with the same result,
// and a study whose base differs only in the panniers' position misses again.
TEST(LoadStudySweep, DesignsThatDifferOnlyInALoadHaveTheirOwnCacheRows) {
  TempDir dir;
  store::ResultCache cache(dir.file("c.db"));
  const json axes = {{{"parameter", "loads[0].mass"}, {"values", {0, 10, 20}}},
                     {{"parameter", "loads[1].position.z"}, {"values", {-0.9, -0.8}}}};
  const json doc = sweep_doc(loaded_base(), axes, "multibody");
  const StudyRun first = run(doc, &cache);
  EXPECT_EQ(first.summary.cache.misses, 6);
  EXPECT_EQ(first.summary.cache.hits, 0);
  for (std::size_t k = 0; k < first.summary.points.size(); ++k) {
    const SweepPoint& pt = first.summary.points[k];
    json b = loaded_base();
    set_field(b, "loads[0].mass", pt.values[0]);
    set_field(b, "loads[1].position.z", pt.values[1]);
    expect_same_bits(pt.evaluation, direct(params_of(b), Model::multibody, first.spec.speed_range),
                     "multibody point " + std::to_string(k));
  }
  cache.flush();
  EXPECT_EQ(cache.committed_rows(), 6);
  const StudyRun again = run(doc, &cache);
  EXPECT_EQ(again.summary.cache.hits, 6);
  EXPECT_EQ(again.summary.cache.misses, 0);
  EXPECT_EQ(without_statistics(again.result), without_statistics(first.result));

  json moved = loaded_base();
  moved["loads"][2]["position"][0] = -0.25;
  moved["loads"][3]["position"][0] = -0.25;
  const StudyRun other = run(sweep_doc(moved, axes, "multibody"), &cache);
  EXPECT_EQ(other.summary.cache.misses, 6);
  EXPECT_EQ(other.summary.cache.hits, 0);
  for (std::size_t k = 0; k < 6; ++k)
    EXPECT_NE(bits(other.summary.points[k].evaluation.weave_speed), bits(first.summary.points[k].evaluation.weave_speed));
  cache.flush();
  EXPECT_EQ(cache.committed_rows(), 12);
}

// The example of docs/STUDIES.md ("Loads as study variables"): its figures, to the 4 decimals
// printed, and each point the design through the input.
TEST(LoadStudySweep, TheDocumentedChildSeatExample) {
  std::ifstream in(std::string(BIKESTAB_EXAMPLES_DIR) + "/child-seat.json");
  const json doc = json::parse(in);
  const StudyRun r = run(doc);
  ASSERT_EQ(r.summary.points.size(), 8u);
  for (const SweepPoint& pt : r.summary.points) {
    json b = doc["base"];
    set_field(b, "loads[0].mass", pt.values[0]);
    set_field(b, "loads[0].position.z", pt.values[1]);
    expect_same_bits(pt.evaluation, direct(params_of(b), Model::closed_form, r.spec.speed_range), "example");
  }
  auto at = [&](double mass, double z) -> const json& {
    for (const json& p : r.result["points"])
      if (p["values"]["loads[0].mass"] == mass && p["values"]["loads[0].position.z"] == z) return p;
    static const json none;
    ADD_FAILURE() << mass << " " << z;
    return none;
  };
  EXPECT_NEAR(at(30, -0.8)["weave_speed"].get<double>(), 4.7569, 5e-5);
  EXPECT_NEAR(at(30, -0.8)["capsize_speed"].get<double>(), 5.2689, 5e-5);
  EXPECT_NEAR(at(30, -0.8)["stable_range"].get<double>(), 0.512, 5e-4);
  EXPECT_NEAR(at(30, -1.1)["weave_speed"].get<double>(), 4.4677, 5e-5);
  EXPECT_NEAR(at(30, -1.1)["capsize_speed"].get<double>(), 5.2613, 5e-5);
  // No seat: the benchmark's band.
  EXPECT_NEAR(r.result["best"]["stable_range"].get<double>(), 1.7319, 5e-5);
  EXPECT_EQ(r.result["best"]["values"]["loads[0].mass"], 0.0);
}

// ---- Optimisation ----

// Where along the rack a 10 kg child seat lowers the weave speed most: a 1-D optimisation over
// loads[0].position.x against a fine grid and golden-section search over direct evaluations
// (each design read through the design input). The weave speed has an interior minimum near
// x = 0.48 m (5.0145 m/s). Tolerances: the study's optimum within 1e-4 m of the reference's, and
// its weave speed no more than 1e-9 m/s above the reference's minimum.
TEST(LoadStudyOptimise, FindsTheMinimumOfAGoldenSectionSearch) {
  const json base = loaded_base();
  const json doc = {{"kind", "optimise"},
                    {"base", base},
                    {"optimise",
                     {{"variables", {{"loads[0].position.x", {{"min", -0.4}, {"max", 0.8}}}}},
                      {"objective", "weave_speed"},
                      {"algorithm", "LN_BOBYQA"},
                      {"max_evaluations", 200},
                      {"xtol_rel", 1e-10}}}};
  const StudyRun r = run(doc);
  auto weave = [&](double x) {
    json b = base;
    set_field(b, "loads[0].position.x", x);
    const Evaluation e = direct(params_of(b), Model::closed_form, r.spec.speed_range);
    EXPECT_TRUE(e.weave_speed) << x;
    return e.weave_speed.value_or(1e300);
  };
  // The grid's best point, then golden-section search in the cells either side of it.
  const int n = 120;
  int k0 = 0;
  double f0 = 1e300;
  for (int k = 0; k <= n; ++k)
    if (const double f = weave(-0.4 + 1.2 * k / n); f < f0) {
      f0 = f;
      k0 = k;
    }
  ASSERT_GT(k0, 0);
  ASSERT_LT(k0, n);  // interior
  double a = -0.4 + 1.2 * (k0 - 1) / n, b = -0.4 + 1.2 * (k0 + 1) / n;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double c = b - g * (b - a), d = a + g * (b - a), fc = weave(c), fd = weave(d);
  while (b - a > 1e-9) {
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - g * (b - a), fc = weave(c);
    } else {
      a = c, c = d, fc = fd, d = a + g * (b - a), fd = weave(d);
    }
  }
  const double x_ref = (a + b) / 2, f_ref = weave(x_ref);
  EXPECT_NEAR(x_ref, 0.48, 0.05);

  const json& best = r.result["best"];
  ASSERT_TRUE(best.is_object()) << r.result["stop"].dump();
  const double x = best["variables"]["loads[0].position.x"].get<double>();
  EXPECT_NEAR(x, x_ref, 1e-4);
  EXPECT_LE(best["objective"].get<double>(), f_ref + 1e-9);
  EXPECT_EQ(best["objective"].get<double>(), weave(x));  // the study's value is the direct one
  // The base report: the base's value of the variable, its parameters those of the input.
  EXPECT_EQ(r.result["base"]["variables"]["loads[0].position.x"].get<double>(), -0.2);
  EXPECT_EQ(r.result["base"]["parameters"], params_to_json(params_of(base)));
  json b2 = base;
  set_field(b2, "loads[0].position.x", x);
  EXPECT_EQ(best["parameters"], params_to_json(params_of(b2)));
}

// ---- Samples and multi-starts ----

TEST(LoadStudySample, EachDesignIsTheDesignThroughTheDesignInput) {
  const json doc = {{"kind", "sample"},
                    {"base", loaded_base()},
                    {"sample",
                     {{"variables",
                       {{"loads[0].mass", {{"min", 0}, {"max", 30}}}, {"c", {{"min", 0.05}, {"max", 0.12}}}}},
                      {"designs", 16},
                      {"seed", 3}}}};
  const StudyRun r = run(doc);
  ASSERT_EQ(r.result["points"].size(), 16u);
  for (std::size_t k = 0; k < 16; ++k) {
    const std::vector<double> x = sample_values(r.spec, k);  // c, loads[0].mass
    const json& pt = r.result["points"][k];
    EXPECT_EQ(pt["values"]["c"].get<double>(), x[0]);
    EXPECT_EQ(pt["values"]["loads[0].mass"].get<double>(), x[1]);
    json b = loaded_base();
    set_field(b, "loads[0].mass", x[1]);
    b["preset"] = "benchmark";
    b["overrides"] = {{"c", x[0]}};  // trail: no load changes it, so an override is the same
    const Evaluation e = direct(params_of(b), Model::closed_form, r.spec.speed_range);
    EXPECT_EQ(pt, [&] {
      json want = evaluation_to_json(e);
      want["values"] = pt["values"];
      want["stable_range"] = stable_length(e.stable_intervals, r.spec.speed_range);
      return want;
    }()) << "design " << k;
  }
}

TEST(LoadStudyMultistart, EveryRunsBestIsItsDirectEvaluation) {
  const json doc = {{"kind", "multistart"},
                    {"base", loaded_base()},
                    {"multistart",
                     {{"variables", {{"loads[0].position.x", {{"min", -0.4}, {"max", 0.6}}}}},
                      {"objective", "weave_speed"},
                      {"algorithm", "LN_BOBYQA"},
                      {"max_evaluations", 30},
                      {"starts", 3},
                      {"seed", 5}}}};
  const StudyRun r = run(doc);
  ASSERT_EQ(r.result["runs"].size(), 3u);
  for (const json& runj : r.result["runs"]) {
    const json& best = runj["best"];
    ASSERT_TRUE(best.is_object()) << runj.dump();
    json b = loaded_base();
    set_field(b, "loads[0].position.x", best["variables"]["loads[0].position.x"].get<double>());
    const Evaluation e = direct(params_of(b), Model::closed_form, r.spec.speed_range);
    ASSERT_TRUE(e.weave_speed);
    EXPECT_EQ(best["objective"].get<double>(), *e.weave_speed) << runj.dump();
  }
  // The base and best reports: the base's value, the best design's parameters through the input.
  EXPECT_EQ(r.result["base"]["variables"]["loads[0].position.x"].get<double>(), -0.2);
  json b = loaded_base();
  set_field(b, "loads[0].position.x", r.result["best"]["variables"]["loads[0].position.x"].get<double>());
  EXPECT_EQ(r.result["best"]["parameters"], params_to_json(params_of(b)));
}

// ---- CLI (with shards) and API ----

std::string write(const TempDir& dir, const std::string& name, const json& doc) {
  const std::string path = dir.file(name);
  std::ofstream(path) << doc.dump(2);
  return path;
}

std::string only_result(const std::string& db) {
  store::StudiesStore s(db);
  const auto rows = s.list(10);
  if (rows.size() != 1) return "expected one study, found " + std::to_string(rows.size());
  return s.result(rows[0].id).value_or("no result");
}

// `bikestab study run` of a load sweep and a load sample, once whole and once as two shards
// merged: the same result text; and the whole run is the library's.
TEST(LoadStudyCli, RunAndShardsGiveTheLibrarysResult) {
  TempDir dir;
  const json sweep = sweep_doc(loaded_base(), {{{"parameter", "loads[0].mass"}, {"from", 0}, {"to", 20}, {"steps", 5}},
                                               {{"parameter", "loads[1].position.x"}, {"values", {0.95, 1.05}}}});
  const json sample = {{"kind", "sample"},
                       {"base", loaded_base()},
                       {"sample", {{"variables", {{"loads[0].position.z", {{"min", -1.1}, {"max", -0.6}}}}}, {"designs", 9}}}};
  int n = 0;
  for (const json& doc : {sweep, sample}) {
    SCOPED_TRACE(doc.dump());
    const std::string tag = std::to_string(n++);
    const std::string spec = write(dir, "spec" + tag + ".json", doc);
    const std::string single = dir.file("single" + tag + ".db");
    const auto r = test::run_cli("study run " + spec + " --db " + single + " --json", true);
    ASSERT_EQ(r.status, 0) << r.out;
    const std::string whole = only_result(single);
    EXPECT_EQ(without_statistics(json::parse(whole)), without_statistics(run(doc).result));
    std::string merge = "study merge " + dir.file("merged" + tag + ".db");
    for (int k = 0; k < 2; ++k) {
      const std::string file = dir.file("shard" + tag + "-" + std::to_string(k) + ".db");
      const auto s = test::run_cli("study run " + spec + " --shard " + std::to_string(k) + "/2 --db " + file, true);
      ASSERT_EQ(s.status, 0) << s.out;
      merge += " " + file;
    }
    const auto m = test::run_cli(merge, true);
    ASSERT_EQ(m.status, 0) << m.out;
    EXPECT_TRUE(only_result(dir.file("merged" + tag + ".db")) == whole) << "the merged result differs";
  }
  // A bad name: exit status of invalid input, the field named.
  json bad = sweep;
  bad["sweep"]["axes"][0]["parameter"] = "loads[7].mass";
  const auto e = test::run_cli("study run " + write(dir, "bad.json", bad) + " --db " + dir.file("bad.db"), true);
  EXPECT_NE(e.status, 0);
  EXPECT_NE(e.out.find("sweep.axes[0].parameter"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("no such load: the base design has 4 loads"), std::string::npos) << e.out;
}

TEST(LoadStudyApi, AcceptsLoadVariablesAndRefusesBadNamesByField) {
  TempDir dir;
  server::Options o;
  o.port = 0;
  o.db_path = dir.file("api.db");
  o.log = [](const std::string&) {};
  o.studies = {.workers = 1, .max_queued = 4};
  server::Server srv(o);
  srv.start();
  httplib::Client client("127.0.0.1", srv.port());
  const json doc = sweep_doc(loaded_base(), {{{"parameter", "loads[0].mass"}, {"values", {0, 15, 30}}}});
  auto r = client.Post("/api/v1/studies", doc.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const std::int64_t id = json::parse(r->body)["id"];
  json st;
  ASSERT_TRUE(test::eventually(
      [&] {
        auto s = client.Get(("/api/v1/studies/" + std::to_string(id)).c_str());
        st = s ? json::parse(s->body) : json();
        return st.value("status", "") == "succeeded" || st.value("status", "") == "failed";
      },
      std::chrono::seconds(60)));
  ASSERT_EQ(st["status"], "succeeded") << st.dump();
  EXPECT_EQ(st["spec"], spec_to_json(parse_study_spec(doc)));
  auto res = client.Get(("/api/v1/studies/" + std::to_string(id) + "/result").c_str());
  ASSERT_TRUE(res && res->status == 200);
  EXPECT_EQ(without_statistics(json::parse(res->body)), without_statistics(run(doc).result));

  json bad = doc;
  bad["sweep"]["axes"][0]["parameter"] = "loads[0].position.y";
  r = client.Post("/api/v1/studies", bad.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
  const json p = json::parse(r->body);
  EXPECT_EQ(p["errors"][0]["field"], "sweep.axes[0].parameter");
  EXPECT_EQ(p["errors"][0]["value"], "\"loads[0].position.y\"");
  // The server keeps serving.
  auto list = client.Get("/api/v1/studies");
  ASSERT_TRUE(list && list->status == 200);
  EXPECT_EQ(json::parse(list->body).size(), 1u);
}

}  // namespace
}  // namespace bikestab::studies
