// One evaluation of a study: a design (the 26 benchmark parameters) checked by the core
// validation function and, when realisable, its exact self-stable band, reduced to what the
// objectives and constraints read. Unrealisable designs are reported with their broken rules
// and never computed.
//
// The least-unstable margin (plateau surrogate, docs/STUDIES.md): where no speed of the speed
// range is self-stable (or the weave never becomes stable), the objective is flat over whole
// regions of the design space and an optimiser has nothing to climb. There the evaluation
// also carries
//   margin = min over v in the range of  max_k Re s_k(v)        (1/s, >= 0 there)
// the growth rate of the least stable mode at the speed where the design is closest to being
// stable, on a fixed grid of kMarginSpeeds speeds spanning the range (the roots of the
// characteristic quartic, core/roots.h). It is continuous in the parameters and reaches 0 as
// a stable band appears, so "reduce the margin" leads onto the feasible plateau's edge.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/pipeline.h"
#include "core/stability.h"
#include "studies/spec.h"

namespace bikestab::studies {

inline constexpr int kMarginSpeeds = 41;

struct Evaluation {
  bool realisable = false;
  std::vector<FieldError> errors;  // the broken rules, when not realisable
  std::vector<StableInterval> stable_intervals;
  std::optional<double> weave_speed, capsize_speed;
  std::optional<double> margin;  // only where no speed of the range is self-stable, or no weave speed
  std::optional<double> max_stable_lean;  // degrees; only with_turns (Objective::max_stable_lean)
};

// Length of the self-stable speeds inside the range (m/s).
double stable_length(const std::vector<StableInterval>& intervals, const SpeedRange& range);

// The least-unstable margin of a design over the range (1/s).
double least_unstable_margin(const Canonical& m, const SpeedRange& range);

// The physical rules of the design, then its band: the stages of the pipeline (core/pipeline.h),
// so a multibody design's linearisation comes from, and goes to, the workspace's store.
// ValidationErrors of the model (for example of the multibody construction) make the design
// unrealisable too.
Evaluation evaluate_design(const Design& d, const SpeedRange& range, Workspace& ws);
// The same for a design already known to pass the rules (the runner checks first).
// with_turns: also the largest stable lean of the steady turns (the map of core/turns/map.h over
// the range, clipped to the map's limits; ~0.3 s a design).
Evaluation evaluate_checked_design(const Design& d, const SpeedRange& range, Workspace& ws, bool with_turns = false);

nlohmann::json evaluation_to_json(const Evaluation& e);

// What the optimiser minimises (docs/STUDIES.md, "Merit"), for an objective f to maximise
// (stable_range, capsize_speed; weave_speed is minimised, so its f enters with a plus sign):
//   merit = -f                      where f is defined and the design is off the plateau,
//         = m / (1 + m) >= 0        on the plateau, m the least-unstable margin (1/s),
//         + kPenalty * violation    an exact L1 penalty: continuous across a constraint boundary
//                                   and, with kPenalty above the objective's sensitivity to the
//                                   constrained speeds (1 for stable_range), minimal only where
//                                   the constraints hold,
//   merit = kUnrealisableMerit      for a design that breaks a rule of check(): above every
//                                   realisable design, never computed.
// The reported best is chosen feasibility first (studies/runner.h), not by merit alone.
inline constexpr double kPenalty = 10;  // per m/s of violation
inline constexpr double kUnrealisableMerit = 1e6;

struct Score {
  bool realisable = false;
  std::optional<double> objective;  // in the objective's own units and sense; null: undefined
  double violation = 0;             // sum of the constraint violations, m/s
  bool feasible = false;            // realisable and violation == 0
  double merit = 0;                 // what the optimiser minimises
};

Score score(const Evaluation& e, const OptimiseSpec& spec, const SpeedRange& range);

// The order of the reported best: feasible before infeasible, then the lesser merit; among
// infeasible designs realisable ones first, then the lesser violation. Strict: ties keep the
// earlier evaluation.
bool better(const Score& a, const Score& b);

}  // namespace bikestab::studies
