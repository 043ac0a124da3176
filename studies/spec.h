// The study specification: one JSON document for the CLI (`bikestab study run SPEC.json`)
// and the API (`POST /api/v1/studies`), docs/STUDIES.md.
//
//   {"kind": "sweep" | "optimise",
//    "name": "label (optional)",
//    "base": BIKE (as in the API; benchmark parametrisation),
//    "model": "closed-form" (default) | "multibody",
//    "speed_range": [0, 10],                         m/s, optional (default [0, 10])
//    "sweep": {"axes": [{"parameter": "c", "from": 0, "to": 0.2, "steps": 50},
//                       {"parameter": "lam", "values": [0.1, 0.2]}, ...]},   any number of axes
//    "optimise": {"variables": {"c": {"min": 0, "max": 0.15}, ...},
//                 "objective": "stable_range" | "weave_speed" | "capsize_speed",
//                 "constraints": {"weave_speed": {"max": 4}, "capsize_speed": {"min": 8},
//                                 "stable_range": {"min": 2}},
//                 "algorithm": "GN_CRS2_LM", "max_evaluations": 1000, "seed": 0,
//                 "xtol_rel": 1e-8, "ftol_abs": 0},
//    "sample": {"variables": {"c": {"min": 0, "max": 0.15}, ...}, "sampling": "sobol" | "lhs",
//               "designs": 1000, "seed": 0, "objective": "stable_range", "best": 10},
//    "multistart": {...the members of "optimise"..., "starts": 20, "sampling": "sobol" | "lhs"}}
//
// Kinds "sample" (sampled designs) and "multistart" (M NLopt runs from a seeded sample of
// starts): docs/STUDIES.md, "Sampled designs" and "Multi-start optimisation".
//
// Parsing checks everything once and throws ValidationError naming each broken field
// (dotted paths from the document root, e.g. "optimise.variables.c.min"), its value and the
// rule. The parsed spec is normalised (defaults filled in, variables in the order of the 26
// parameters, then load fields), and spec_to_json() of it is the canonical form that is stored
// and replayed. Wherever a parameter is named (an axis's "parameter", a variable's name), a
// field of one of the base's loads may be too: "loads[0].mass", "loads[1].position.x" (Target).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/design.h"
#include "core/limits.h"
#include "core/loads/load_field.h"
#include "core/sampling/designs.h"

namespace bikestab::studies {

// Limits on one study (core/limits.h; errors name them).
inline constexpr int kMaxEvaluations = limits::kMaxEvaluations;        // optimise.max_evaluations
inline constexpr std::size_t kMaxGridPoints = limits::kMaxGridPoints;  // product of the sweep axes' lengths
inline constexpr std::size_t kMaxShardedGridPoints = limits::kMaxShardedGridPoints;  // a sharded sweep, in all
inline constexpr std::size_t kMaxShardItems = limits::kMaxShardItems;                // work items of one shard
inline constexpr int kDefaultMaxEvaluations = 1000;
inline constexpr double kDefaultXtolRel = 1e-8;

enum class Kind { sweep, optimise, sample, multistart };
// max_stable_lean: the largest stable lean of the steady turns (degrees, core/turns/map.h), over
// the study's speed range (clipped to the map's limits), leans up to kTurnsLeanDeg.
enum class Objective { stable_range, weave_speed, capsize_speed, max_stable_lean };
inline constexpr double kTurnsLeanDeg = 30;
// A quantity that constraints bound: the two critical speeds and the stable range.
enum class Quantity { weave_speed, capsize_speed, stable_range };

std::string kind_name(Kind k);
std::string objective_name(Objective o);
std::string quantity_name(Quantity q);
bool maximised(Objective o);  // stable_range, capsize_speed: larger is better

struct SpeedRange {
  double from = 0, to = 10;  // m/s, 0 <= from < to <= limits::kMaxSpeed
};

// What a sweep axis or a study variable sets: one of the 26 benchmark parameters of the base
// design, or a field of one of the base's added loads ("loads[0].mass", core/loads/load_field.h;
// docs/STUDIES.md, "Loads as study variables").
struct Target {
  std::size_t parameter = 0;             // index into kParamNames (when !load)
  std::optional<loads::LoadField> load;  // a load's mass or position
  std::string name() const;              // "c", "loads[0].position.x"
  bool same_target(const Target& o) const { return load == o.load && (load || parameter == o.parameter); }
};
// The order of a normalised spec: the parameters in the order of the 26, then the load fields
// (by load, then mass, position.x, position.z).
bool target_before(const Target& a, const Target& b);

struct Axis : Target {
  std::vector<double> values;
};

struct Variable : Target {
  double min = 0, max = 0;
};

struct Constraint {
  Quantity quantity;
  std::optional<double> min, max;  // m/s
};

struct SweepSpec {
  std::vector<Axis> axes;      // 1 to 26, distinct targets; the first varies slowest
  std::size_t points() const;  // the product of the axes' lengths (SIZE_MAX when it overflows)
  // The values of grid point `item` (0 <= item < points()), one per axis: item's digits in the
  // mixed radix of the axes' lengths, the last axis fastest.
  std::vector<double> point(std::size_t item) const;
};

struct OptimiseSpec {
  std::vector<Variable> variables;  // in target_before order
  Objective objective = Objective::stable_range;
  std::vector<Constraint> constraints;  // at most one per quantity, in Quantity order
  std::string algorithm;                // NLopt name without the NLOPT_ prefix, e.g. "LN_SBPLX"
  int max_evaluations = kDefaultMaxEvaluations;
  std::uint64_t seed = 0;
  double xtol_rel = kDefaultXtolRel;  // NLopt's relative tolerance on the variables (0: off)
  double ftol_abs = 0;                // NLopt's absolute tolerance on the merit (0: off)
};

inline constexpr int kDefaultBestDesigns = 10;
inline constexpr int kMaxBestDesigns = 100;

// Sampled designs: `designs` points of a seeded sample over the variables' bounds.
struct SampleSpec {
  std::vector<Variable> variables;  // in target_before order; the base's value need not lie inside
  sampling::Sampling method = sampling::Sampling::sobol;
  std::int64_t designs = 0;
  std::uint64_t seed = 0;
  Objective objective = Objective::stable_range;  // ranks the best designs
  int best = kDefaultBestDesigns;                 // how many of the best designs the result lists
};

// Multi-start optimisation: the runs' starts (the optimisation's "seed" seeds them too).
struct StartsSpec {
  std::int64_t count = 0;  // M
  sampling::Sampling method = sampling::Sampling::sobol;
};

// The values of `variables` at point `u` of the unit cube: min + (max - min) u, per variable.
std::vector<double> scale_to_bounds(const std::vector<Variable>& variables, const std::vector<double>& u);

struct StudySpec {
  Kind kind = Kind::optimise;
  std::string name;
  Bicycle base;              // benchmark-parametrised (the parser refuses others)
  nlohmann::json base_json;  // the BIKE as given (echoed in the canonical form)
  Model model = Model::closed_form;

  const Params& base_params() const { return std::get<Params>(base.params); }
  // The bicycle before its added loads (with its rider, if any) and the loads (base.loads): a
  // point that sets a load field is add_loads(unloaded, the loads with its values), the design
  // boundary's combination (core/loads/loads.h); without loads, unloaded is base_params().
  Params unloaded;
  std::vector<loads::Load> loads;

  // The base design's value of a target (a parameter, or a field of one of its loads).
  double base_value(const Target& t) const;
  template <class T>
  std::vector<double> base_values(const std::vector<T>& targets) const {
    std::vector<double> x;
    x.reserve(targets.size());
    for (const auto& t : targets) x.push_back(base_value(t));
    return x;
  }
  // The parameters of the base design with targets[i] set to x[i]: first the load fields (the
  // loads combined into the bicycle before them), then the parameters (which set the parameter
  // of the combined bicycle, as they do for a base with loads and no load variable).
  template <class T>
  Params params_at(const std::vector<T>& targets, std::span<const double> x) const {
    Params p = base_params();
    bool any_load = false;
    for (const auto& t : targets) any_load = any_load || t.load.has_value();
    if (any_load) {
      std::vector<loads::Load> l = loads;
      for (std::size_t i = 0; i < targets.size(); ++i)
        if (targets[i].load) loads::set_load_field(l, *targets[i].load, x[i]);
      p = with_loads(l);
    }
    for (std::size_t i = 0; i < targets.size(); ++i)
      if (!targets[i].load) p[targets[i].parameter] = x[i];
    return p;
  }
  // add_loads(unloaded, l): the loads of the base with some fields changed.
  Params with_loads(const std::vector<loads::Load>& l) const;
  // The design of parameters `p` (the base with some parameters changed) under the spec's model.
  Design design(const Params& p) const { return {{{}, p}, model}; }
  SpeedRange speed_range;
  SweepSpec sweep;        // kind == sweep
  OptimiseSpec optimise;  // kind == optimise, multistart (max_evaluations per run)
  SampleSpec sample;      // kind == sample
  StartsSpec starts;      // kind == multistart

  // The work items of the study: grid points, sampled designs, runs (1 for an optimisation).
  std::size_t items() const;

  // What its progress counts at most: evaluations (grid points, designs, max_evaluations) or, for
  // a multistart, runs.
  int total_evaluations() const;
};

// The default algorithm (docs/STUDIES.md, "Choice of algorithm").
std::string default_algorithm();

// Throws ValidationError (every broken field at once where they are independent). A sweep has
// at most `max_grid_points` points: kMaxGridPoints for a study one process runs (the API, `bikestab
// study run`), kMaxShardedGridPoints for one run in shards (`study run --shard`, studies/shard.h).
StudySpec parse_study_spec(const nlohmann::json& j, std::size_t max_grid_points = kMaxGridPoints);

// The normalised spec; parse_study_spec(spec_to_json(s)) gives s back.
nlohmann::json spec_to_json(const StudySpec& s);

}  // namespace bikestab::studies
