// Running a study: Options in, Summary out.
//
//   StudyOptions o;  o.cache = &cache;  o.cancelled = [&] { return stop; };
//   StudySummary s = run_study(parse_study_spec(doc), o);
//   nlohmann::json result = result_to_json(spec, s);
//
// Every evaluation is checked by core's rules (an unrealisable design is reported and never
// computed) and then runs the stages of the analysis pipeline (core/pipeline.h,
// studies/evaluation.h) with the options' store: what the cache policy keeps (the linearisation
// of a multibody design) is shared with the API and earlier studies; a closed-form evaluation
// costs less than a lookup and is always computed. The run is a function of the spec alone (NLopt
// seeded from the spec, cached results bit-identical to computed ones), so a rerun, or a resume
// after a crash, gives the same result, evaluation for evaluation. Cancellation is polled before
// every evaluation.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/result_store.h"
#include "studies/evaluation.h"
#include "studies/nlopt_adapter.h"
#include "studies/spec.h"

namespace bikestab::studies {

// Speeds of the eigenvalue sweeps of the base and best designs in an optimisation's result.
inline constexpr int kResultSpeeds = 101;

struct CacheCounts {
  std::int64_t hits = 0;          // evaluations answered by the cache (multibody: the linearisation)
  std::int64_t misses = 0;        // evaluations whose cached part was computed (and stored)
  std::int64_t not_computed = 0;  // unrealisable designs: checked, never computed
};

struct Progress {
  int done = 0;   // evaluations made
  int total = 0;  // evaluations at most
  CacheCounts cache;
  // The best design so far (optimise: least merit; sweep: longest stable range), as JSON.
  std::function<nlohmann::json()> best;
};

struct StudyOptions {
  ResultStore* cache = nullptr;     // may be null: nothing is cached
  std::function<bool()> cancelled;  // polled before every evaluation; may be empty
  // Called after every evaluation; keep it cheap (the job layer throttles its writes).
  std::function<void(const Progress&)> on_progress;
};

struct DesignRecord {
  Params params;
  Evaluation evaluation;
  Score score;     // optimise only
  int index = -1;  // evaluation number (0-based); -1 for the base design
  std::vector<double> values;  // optimise, multistart: the variables' values (a load's field is not in params)
};

struct SweepPoint {
  std::vector<double> values;  // one per axis
  Evaluation evaluation;
};

struct StudySummary {
  Kind kind = Kind::optimise;
  StopReason reason = StopReason::failed;
  std::string message;       // why it stopped, in words
  std::string nlopt_result;  // optimise: NLopt's return code
  int evaluations = 0;
  CacheCounts cache;

  // optimise
  std::optional<DesignRecord> base, best;
  std::vector<std::optional<double>> history_objective, history_best;
  std::vector<double> history_merit;

  // sweep, in grid order (first axis slowest)
  std::vector<SweepPoint> points;
  std::optional<std::size_t> best_point;  // the longest stable range (first of equals)

  // sample, multistart (studies/sampled.h): the items' JSON in item order (a sample's points,
  // a multi-start's runs), and what the result says about all of them (ItemsAccumulator::finish;
  // a merge of shards gives it and leaves `items` empty, splicing their stored text).
  std::vector<nlohmann::json> items;
  std::optional<nlohmann::json> items_summary;
};

// Every evaluation of one study: core's rules (an unrealisable design is counted and never
// computed), then the pipeline's stages with the store (core/pipeline.h).
class DesignEvaluator {
 public:
  DesignEvaluator(const StudySpec& spec, ResultStore* store) : spec_(spec) { ws_.store = store; }
  Evaluation operator()(const Params& p);
  CacheCounts counts;

 private:
  const StudySpec& spec_;
  Workspace ws_;
};

// A sweep's work items are its grid points in grid order (SweepSpec::point): item `item` is the
// base design with the axes' parameters set to that point's values.
SweepPoint sweep_point(const StudySpec& spec, std::size_t item, DesignEvaluator& evaluate);
// The point's stable range inside the speed range (m/s); none when it is not realisable.
std::optional<double> point_stable_range(const StudySpec& spec, const SweepPoint& p);
// A point of the result's "points" (and its "best").
nlohmann::json point_json(const StudySpec& spec, const SweepPoint& p);

// The sweep's best point, offered the points in grid order: the longest stable range, the first
// of equals. One rule for a run and for a merge of shards (studies/shard.h).
struct BestPoint {
  std::optional<std::size_t> item;
  double length = -1;
  void offer(std::size_t item_index, std::optional<double> stable_range);
};

// The spec is already valid.
StudySummary run_study(const StudySpec& spec, const StudyOptions& options);

// The result document the API serves and `bikestab study show` prints (docs/STUDIES.md).
// Its "statistics" member (cache counts) depends on what the cache held; everything else is a
// function of the spec.
nlohmann::json result_to_json(const StudySpec& spec, const StudySummary& summary);

// What the NLopt adapter is given for an optimisation: the variables' bounds, the base design
// as the starting point, the budget, the seed and the tolerances of the spec.
MinimiseOptions minimise_options(const StudySpec& spec);

// The full report of one design in an optimisation's result (its band with the sensitivities,
// its eigenvalues over the speed range at `speeds` speeds).
nlohmann::json design_report(const StudySpec& spec, const DesignRecord& d, int speeds);

// The key of the result's array of items: "points" (sweep, sample) or "runs" (multistart).
std::string items_key(Kind k);

// The best design of a finished study's result as the study's row stores it (a sweep's best
// point, a sample's first best design, a multi-start's best run's design); "" when none.
std::string row_best(const StudySpec& spec, const nlohmann::json& result);

// The best design so far as stored with the progress (and in the result).
nlohmann::json design_summary(const StudySpec& spec, const DesignRecord& d);

}  // namespace bikestab::studies
