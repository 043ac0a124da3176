#include "studies/evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

#include <numbers>

#include "core/limits.h"
#include "core/roots.h"

namespace bikestab::studies {

namespace {

using nlohmann::json;

// Maps [0, inf) onto [0, 1), monotone: surrogates and violations stay below the next tier.
double squash(double x) {
  return x / (1 + x);
}

bool stable_at_top(const std::vector<StableInterval>& intervals, const SpeedRange& range) {
  return std::any_of(intervals.begin(), intervals.end(),
                     [&](const StableInterval& iv) { return iv.lo < range.to && (!iv.hi || *iv.hi >= range.to); });
}

}  // namespace

double stable_length(const std::vector<StableInterval>& intervals, const SpeedRange& range) {
  double total = 0;
  for (const auto& iv : intervals) {
    const double lo = std::max(iv.lo, range.from);
    const double hi = std::min(iv.hi.value_or(std::numeric_limits<double>::infinity()), range.to);
    if (hi > lo) total += hi - lo;
  }
  return total;
}

double least_unstable_margin(const Canonical& m, const SpeedRange& range) {
  const CharPoly cp = char_poly(m);
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kMarginSpeeds; ++k) {
    const double v = range.from + (range.to - range.from) * k / (kMarginSpeeds - 1);
    const QuarticRoots r = quartic_roots(cp.at(v));
    double abscissa = -std::numeric_limits<double>::infinity();
    for (const auto& s : r.s) abscissa = std::max(abscissa, s.real());
    best = std::min(best, abscissa);
  }
  return best;
}

Evaluation evaluate_design(const Design& d, const SpeedRange& range, Workspace& ws) {
  Evaluation e;
  e.errors = check(d.bicycle);
  if (!e.errors.empty()) return e;
  return evaluate_checked_design(d, range, ws);
}

// The pipeline's stages (core/pipeline.h) up to the band, then the margin from the same matrices.
Evaluation evaluate_checked_design(const Design& d, const SpeedRange& range, Workspace& ws, bool with_turns) {
  Evaluation e;
  Canonical m;
  try {
    m = linearise(d, ws);
  } catch (const ValidationError& ex) {
    e.errors = ex.errors();
    return e;
  }
  const Band band = stability_band(m);
  e.realisable = true;
  e.stable_intervals = band.stable_intervals;
  e.weave_speed = band.weave_speed;
  e.capsize_speed = band.capsize_speed;
  if (stable_length(e.stable_intervals, range) == 0 || !e.weave_speed) e.margin = least_unstable_margin(m, range);
  if (with_turns && e.weave_speed && e.capsize_speed) {
    turns::MapRequest r;
    r.speed_min = std::max(range.from, limits::kMinMapSpeed);
    r.speed_max = std::min(range.to, limits::kMaxMapSpeed);
    r.lean_max = kTurnsLeanDeg * std::numbers::pi / 180;
    if (r.speed_max > r.speed_min) {
      try {
        const turns::TurnMap map = analyse_turn_map(d, r, ws);
        if (map.largest_stable_lean) e.max_stable_lean = map.largest_stable_lean->value * 180 / std::numbers::pi;
      } catch (const ValidationError&) {
        // no map for this design: the objective is undefined (its merit is the plateau's)
      }
    }
  }
  return e;
}

nlohmann::json evaluation_to_json(const Evaluation& e) {
  if (!e.realisable) {
    json errors = json::array();
    for (const auto& err : e.errors)
      errors.push_back({{"field", err.field}, {"value", err.value}, {"message", err.message}});
    return {{"realisable", false}, {"errors", errors}};
  }
  json intervals = json::array();
  for (const auto& iv : e.stable_intervals) intervals.push_back({iv.lo, iv.hi ? json(*iv.hi) : json(nullptr)});
  auto opt = [](const std::optional<double>& x) { return x ? json(*x) : json(nullptr); };
  json j = {{"realisable", true},
            {"stable_intervals", intervals},
            {"weave_speed", opt(e.weave_speed)},
            {"capsize_speed", opt(e.capsize_speed)},
            {"margin", opt(e.margin)}};
  if (e.max_stable_lean) j["max_stable_lean_deg"] = *e.max_stable_lean;
  return j;
}

Score score(const Evaluation& e, const OptimiseSpec& spec, const SpeedRange& range) {
  Score s;
  if (!e.realisable) {
    s.merit = kUnrealisableMerit;
    return s;
  }
  s.realisable = true;
  const double length = stable_length(e.stable_intervals, range);
  const double margin = squash(std::max(e.margin.value_or(0.0), 0.0));
  switch (spec.objective) {
    case Objective::stable_range:
      s.objective = length;
      s.merit = length > 0 ? -length : margin;
      break;
    case Objective::weave_speed:
      s.objective = e.weave_speed;
      s.merit = e.weave_speed ? std::min(*e.weave_speed, limits::kMaxSpeed) : limits::kMaxSpeed + margin;
      break;
    case Objective::max_stable_lean:
      s.objective = e.max_stable_lean;
      s.merit = s.objective ? -*s.objective : margin;
      break;
    case Objective::capsize_speed:
      if (e.capsize_speed) {
        s.objective = std::min(*e.capsize_speed, range.to);
      } else if (stable_at_top(e.stable_intervals, range)) {
        s.objective = range.to;  // capsize never becomes unstable below the top of the range
      }
      s.merit = s.objective ? -*s.objective : margin;
      break;
  }
  for (const auto& c : spec.constraints) {
    double q = 0;
    switch (c.quantity) {
      case Quantity::weave_speed:
        q = e.weave_speed.value_or(limits::kMaxSpeed);
        break;
      case Quantity::capsize_speed:
        q = e.capsize_speed.value_or(limits::kMaxSpeed);
        break;
      case Quantity::stable_range:
        q = length;
        break;
    }
    if (c.min && q < *c.min) s.violation += *c.min - q;
    if (c.max && q > *c.max) s.violation += q - *c.max;
  }
  s.feasible = s.violation == 0;
  s.merit += kPenalty * s.violation;
  return s;
}

bool better(const Score& a, const Score& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (a.feasible) return a.merit < b.merit;
  if (a.realisable != b.realisable) return a.realisable;
  if (a.violation != b.violation) return a.violation < b.violation;
  return a.merit < b.merit;
}

}  // namespace bikestab::studies
