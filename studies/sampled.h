// Sampled designs and multi-start optimisation (docs/STUDIES.md, "Sampled designs",
// "Multi-start optimisation"): their work items and the summaries of their results.
//
// Both kinds are lists of work items like a sweep (studies/shard.h shards and merges them): a
// sample's item i is design i of the seeded sample (core/sampling/designs.h) over the variables'
// bounds, evaluated like a grid point; a multi-start's item r is one NLopt run from start r of
// the seeded sample of starts, seeded seed + r. An item's JSON is the text the result holds.
// What the result says about all items (a sample's statistics and best designs, a multi-start's
// best run) is computed by an accumulator offered the items' JSON in item order: the same code
// for a run in one process and for a merge of shards (which parses the stored texts, doubles in
// their shortest round-trip form), so both give the same bits.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "studies/runner.h"
#include "studies/spec.h"

namespace bikestab::studies {

// Quantiles of the sample's statistics (linear interpolation between order statistics, the
// default of numpy.quantile and R's type 7).
inline constexpr double kSampleQuantiles[] = {0.05, 0.25, 0.5, 0.75, 0.95};

// The variables' values of the sample's design `item`.
std::vector<double> sample_values(const StudySpec& spec, std::size_t item);
// The point of design `item` (its "values" and its evaluation, as a sweep's points).
nlohmann::json sample_point(const StudySpec& spec, std::size_t item, DesignEvaluator& evaluate);

// The start of run `item` of a multi-start (the variables' values).
std::vector<double> start_values(const StudySpec& spec, std::size_t item);
// Run `item` of a multi-start; none when `cancelled` stopped it (a partial run is no item).
std::optional<nlohmann::json> multistart_run(const StudySpec& spec, std::size_t item, DesignEvaluator& evaluate,
                                             const std::function<bool()>& cancelled,
                                             const std::function<void()>& on_evaluation = {});

// The rank of an item for the "best so far" of progress (larger is better; none: unranked).
std::optional<double> item_rank(const StudySpec& spec, const nlohmann::json& item);

// Mean, standard deviation (n - 1), minimum, maximum and kSampleQuantiles of `x` (in the order
// given: the mean sums in that order); null members for an empty x (and std for n < 2).
nlohmann::json describe_values(std::vector<double> x);

class ItemsAccumulator {
 public:
  explicit ItemsAccumulator(const StudySpec& spec) : spec_(spec) {}
  void add(const nlohmann::json& item);  // in item order
  // The result's members about all items: a sample's "summary" and "best" (a list); a
  // multi-start's "best" (the best run's best design, reported as an optimisation's),
  // "best_run", "base", "improvement" and "evaluations".
  nlohmann::json finish() const;

 private:
  const StudySpec& spec_;
  std::int64_t items_ = 0;
  // sample
  std::int64_t realisable_ = 0, self_stable_ = 0;
  std::vector<double> values_[4];  // by Objective
  struct Ranked {
    double key;  // larger is better
    std::int64_t item;
    nlohmann::json point;
  };
  std::vector<Ranked> best_;  // sorted, at most spec.sample.best
  // multistart
  std::int64_t evaluations_ = 0;
  std::optional<Score> best_score_;
  std::int64_t best_run_ = -1;
  nlohmann::json best_run_json_;
};

}  // namespace bikestab::studies
