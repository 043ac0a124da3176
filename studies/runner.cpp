#include "studies/runner.h"

#include "core/input.h"
#include "core/results_json.h"
#include "core/sweep.h"
#include "studies/sampled.h"

namespace bikestab::studies {

namespace {

using nlohmann::json;

json optional_json(const std::optional<double>& x) {
  return x ? json(*x) : json(nullptr);
}

bool is_cancelled(const StudyOptions& o) {
  return o.cancelled && o.cancelled();
}

json variables_json(const StudySpec& spec, const std::vector<double>& x) {
  json out = json::object();
  for (std::size_t i = 0; i < x.size(); ++i) out[spec.optimise.variables[i].name()] = x[i];
  return out;
}

json errors_json(const std::vector<FieldError>& errors) {
  json out = json::array();
  for (const auto& e : errors) out.push_back({{"field", e.field}, {"value", e.value}, {"message", e.message}});
  return out;
}

void run_optimise(const StudySpec& spec, const StudyOptions& options, DesignEvaluator& evaluate, StudySummary& s) {
  const OptimiseSpec& o = spec.optimise;
  const SpeedRange& range = spec.speed_range;
  DesignRecord base{spec.base_params(), evaluate(spec.base_params()), {}, -1, spec.base_values(o.variables)};
  base.score = score(base.evaluation, o, range);
  s.base = std::move(base);

  const MinimiseOptions mo = minimise_options(spec);
  s.history_objective.reserve(static_cast<std::size_t>(o.max_evaluations));
  s.history_best.reserve(static_cast<std::size_t>(o.max_evaluations));
  s.history_merit.reserve(static_cast<std::size_t>(o.max_evaluations));

  Progress progress;
  progress.total = o.max_evaluations;
  progress.best = [&] { return design_summary(spec, *s.best); };
  auto merit = [&](std::span<const double> x) {
    const Params p = spec.params_at(o.variables, x);
    Evaluation e = evaluate(p);
    const Score sc = score(e, o, range);
    const int index = s.evaluations++;
    s.history_objective.push_back(sc.objective);
    s.history_merit.push_back(sc.merit);
    if (!s.best || better(sc, s.best->score))
      s.best = DesignRecord{p, std::move(e), sc, index, std::vector<double>(x.begin(), x.end())};
    s.history_best.push_back(s.best->score.feasible ? s.best->score.objective : std::nullopt);
    if (options.on_progress) {
      progress.done = s.evaluations;
      progress.cache = evaluate.counts;
      options.on_progress(progress);
    }
    return sc.merit;
  };
  const MinimiseSummary ms = minimise(mo, merit, [&] { return is_cancelled(options); });
  s.reason = ms.reason;
  s.message = ms.message;
  s.nlopt_result = ms.nlopt_result;
}

void run_sweep(const StudySpec& spec, const StudyOptions& options, DesignEvaluator& evaluate, StudySummary& s) {
  const std::size_t n = spec.sweep.points();
  s.points.reserve(n);
  BestPoint best;
  Progress progress;
  progress.total = static_cast<int>(n);
  progress.best = [&] { return best.item ? point_json(spec, s.points[*best.item]) : json(nullptr); };
  s.reason = StopReason::completed;
  s.message = "every grid point is evaluated";
  for (std::size_t item = 0; item < n; ++item) {
    if (is_cancelled(options)) {
      s.reason = StopReason::cancelled;
      s.message =
          "cancelled after " + std::to_string(s.evaluations) + " of " + std::to_string(progress.total) + " grid points";
      break;
    }
    SweepPoint pt = sweep_point(spec, item, evaluate);
    best.offer(item, point_stable_range(spec, pt));
    s.points.push_back(std::move(pt));
    ++s.evaluations;
    if (options.on_progress) {
      progress.done = s.evaluations;
      progress.cache = evaluate.counts;
      options.on_progress(progress);
    }
  }
  s.best_point = best.item;
}

void run_items(const StudySpec& spec, const StudyOptions& options, DesignEvaluator& evaluate, StudySummary& s) {
  const std::size_t n = spec.items();
  const bool sample = spec.kind == Kind::sample;
  s.items.reserve(n);
  ItemsAccumulator acc(spec);
  std::optional<double> best_rank;
  json best_item = nullptr;
  Progress progress;
  progress.total = static_cast<int>(n);
  progress.best = [&] { return best_item; };
  s.reason = StopReason::completed;
  s.message = sample ? "every design is evaluated" : "every run is finished";
  const std::function<bool()> cancelled = [&] { return is_cancelled(options); };
  for (std::size_t item = 0; item < n; ++item) {
    std::optional<json> doc;
    if (!cancelled()) doc = sample ? sample_point(spec, item, evaluate) : multistart_run(spec, item, evaluate, cancelled);
    if (!doc) {
      s.reason = StopReason::cancelled;
      s.message = "cancelled after " + std::to_string(s.evaluations) + " of " + std::to_string(n) +
                  (sample ? " designs" : " runs");
      break;
    }
    if (const auto r = item_rank(spec, *doc); r && (!best_rank || *r > *best_rank)) {
      best_rank = r;
      best_item = sample ? *doc : (*doc)["best"];
    }
    acc.add(*doc);
    s.items.push_back(std::move(*doc));
    ++s.evaluations;
    if (options.on_progress) {
      progress.done = s.evaluations;
      progress.cache = evaluate.counts;
      options.on_progress(progress);
    }
  }
  s.items_summary = acc.finish();
}

}  // namespace

// The full report of one design: its band (core's serialiser, with the sensitivities of the
// band edges) and its eigenvalues over the speed range.
json design_report(const StudySpec& spec, const DesignRecord& d, int speeds) {
  json out = {{"evaluation", d.index >= 0 ? json(d.index) : json(nullptr)},
              {"parameters", params_to_json(d.params)},
              {"realisable", d.evaluation.realisable}};
  if (spec.kind == Kind::optimise || spec.kind == Kind::multistart) {
    out["variables"] = variables_json(spec, d.values);
    out["objective"] = optional_json(d.score.objective);
    out["feasible"] = d.score.feasible;
    out["violation"] = d.score.violation;
    out["merit"] = d.score.merit;
  }
  if (!d.evaluation.realisable) {
    out["errors"] = errors_json(d.evaluation.errors);
    return out;
  }
  out["stable_range"] = stable_length(d.evaluation.stable_intervals, spec.speed_range);
  Workspace ws;
  const Canonical m = linearise(spec.design(d.params), ws);
  const Band band = stability_band(m);
  const Sensitivities sens = band_sensitivities(d.params, band);
  out["band"] = to_json(band, &sens);
  const SpeedRange& r = spec.speed_range;
  out["eigenvalues"] = to_json(sweep(m, speed_range(r.from, r.to, (r.to - r.from) / (speeds - 1)), &band.structure));
  return out;
}

std::string row_best(const StudySpec& spec, const json& result) {
  const json& best = result.at("best");
  if (best.is_null()) return {};
  if (spec.kind == Kind::sample) return best.empty() ? std::string() : best[0].dump();
  if (spec.kind == Kind::multistart) {
    json out = json::object();
    for (const char* k : {"run", "evaluation", "variables", "objective", "feasible", "stable_range"})
      if (best.contains(k)) out[k] = best[k];
    return out.dump();
  }
  return best.dump();
}

std::string items_key(Kind k) {
  return k == Kind::multistart ? "runs" : "points";
}

MinimiseOptions minimise_options(const StudySpec& spec) {
  const OptimiseSpec& o = spec.optimise;
  MinimiseOptions mo;
  mo.algorithm = o.algorithm;
  for (const auto& v : o.variables) {
    mo.lower.push_back(v.min);
    mo.upper.push_back(v.max);
    mo.x0.push_back(spec.base_value(v));
  }
  mo.max_evaluations = o.max_evaluations;
  mo.seed = o.seed;
  mo.xtol_rel = o.xtol_rel;
  mo.ftol_abs = o.ftol_abs;
  return mo;
}

Evaluation DesignEvaluator::operator()(const Params& p) {
  if (auto errors = check(p); !errors.empty()) {
    ++counts.not_computed;
    Evaluation e;
    e.errors = std::move(errors);
    return e;
  }
  // The maps of steady turns only when the objective asks for them (~0.3 s a design).
  const Objective objective = spec_.kind == Kind::sample ? spec_.sample.objective : spec_.optimise.objective;
  const bool with_turns = spec_.kind != Kind::sweep && objective == Objective::max_stable_lean;
  Evaluation e = evaluate_checked_design(spec_.design(p), spec_.speed_range, ws_, with_turns);
  counts.hits = ws_.counts.hits;
  counts.misses = ws_.counts.misses;
  return e;
}

SweepPoint sweep_point(const StudySpec& spec, std::size_t item, DesignEvaluator& evaluate) {
  SweepPoint pt;
  pt.values = spec.sweep.point(item);
  pt.evaluation = evaluate(spec.params_at(spec.sweep.axes, pt.values));
  return pt;
}

std::optional<double> point_stable_range(const StudySpec& spec, const SweepPoint& p) {
  if (!p.evaluation.realisable) return std::nullopt;
  return stable_length(p.evaluation.stable_intervals, spec.speed_range);
}

void BestPoint::offer(std::size_t item_index, std::optional<double> stable_range) {
  if (stable_range && *stable_range > length) {
    length = *stable_range;
    item = item_index;
  }
}

json point_json(const StudySpec& spec, const SweepPoint& p) {
  json out = evaluation_to_json(p.evaluation);
  json values = json::object();
  for (std::size_t a = 0; a < spec.sweep.axes.size(); ++a)
    values[spec.sweep.axes[a].name()] = p.values[a];
  out["values"] = values;
  if (const auto length = point_stable_range(spec, p)) out["stable_range"] = *length;
  return out;
}

StudySummary run_study(const StudySpec& spec, const StudyOptions& options) {
  StudySummary s;
  s.kind = spec.kind;
  DesignEvaluator evaluate(spec, options.cache);
  if (spec.kind == Kind::optimise) {
    run_optimise(spec, options, evaluate, s);
  } else if (spec.kind == Kind::sweep) {
    run_sweep(spec, options, evaluate, s);
  } else {
    run_items(spec, options, evaluate, s);
  }
  s.cache = evaluate.counts;
  return s;
}

json design_summary(const StudySpec& spec, const DesignRecord& d) {
  json out = {{"evaluation", d.index >= 0 ? json(d.index) : json(nullptr)},
              {"variables", variables_json(spec, d.values)},
              {"objective", optional_json(d.score.objective)},
              {"feasible", d.score.feasible}};
  if (d.evaluation.realisable) {
    json intervals = json::array();
    for (const auto& iv : d.evaluation.stable_intervals) intervals.push_back({iv.lo, optional_json(iv.hi)});
    out["stable_intervals"] = intervals;
  }
  return out;
}

json result_to_json(const StudySpec& spec, const StudySummary& s) {
  json out = {{"kind", kind_name(spec.kind)},
              {"spec", spec_to_json(spec)},
              {"stop", {{"reason", stop_reason_name(s.reason)}, {"message", s.message}}},
              {"evaluations", s.evaluations}};
  if (spec.kind == Kind::optimise) {
    const OptimiseSpec& o = spec.optimise;
    out["stop"]["nlopt_result"] = s.nlopt_result;
    out["algorithm"] = {{"name", o.algorithm}, {"description", algorithm_description(o.algorithm)}, {"seed", o.seed}};
    out["objective"] = {{"name", objective_name(o.objective)},
                        {"sense", maximised(o.objective) ? "maximise" : "minimise"},
                        {"unit", o.objective == Objective::max_stable_lean ? "deg" : "m/s"},
                        {"speed_range", {spec.speed_range.from, spec.speed_range.to}}};
    out["base"] = design_report(spec, *s.base, kResultSpeeds);
    out["best"] = s.best ? design_report(spec, *s.best, kResultSpeeds) : json(nullptr);
    json improvement = nullptr;
    if (s.best && s.best->score.feasible && s.best->score.objective && s.base->score.objective) {
      const double d = *s.best->score.objective - *s.base->score.objective;
      improvement = maximised(o.objective) ? d : -d;
    }
    out["improvement"] = improvement;
    json objective = json::array(), best = json::array();
    for (const auto& x : s.history_objective) objective.push_back(optional_json(x));
    for (const auto& x : s.history_best) best.push_back(optional_json(x));
    out["history"] = {{"objective", objective}, {"best", best}, {"merit", s.history_merit}};
  } else if (spec.kind == Kind::sample || spec.kind == Kind::multistart) {
    json vars = json::array();
    for (const auto& v : spec.kind == Kind::sample ? spec.sample.variables : spec.optimise.variables)
      vars.push_back({{"parameter", v.name()}, {"min", v.min}, {"max", v.max}});
    out["variables"] = vars;
    if (spec.kind == Kind::sample) {
      out["sampling"] = {{"method", sampling::sampling_name(spec.sample.method)}, {"seed", spec.sample.seed}};
    } else {
      const OptimiseSpec& o = spec.optimise;
      out["algorithm"] = {{"name", o.algorithm}, {"description", algorithm_description(o.algorithm)}, {"seed", o.seed}};
      out["objective"] = {{"name", objective_name(o.objective)},
                          {"sense", maximised(o.objective) ? "maximise" : "minimise"},
                          {"unit", "m/s"},
                          {"speed_range", {spec.speed_range.from, spec.speed_range.to}}};
      out["starts"] = {{"count", spec.starts.count},
                       {"sampling", sampling::sampling_name(spec.starts.method)},
                       {"seed", o.seed},
                       {"done", s.evaluations}};
    }
    out[items_key(spec.kind)] = s.items;
    json summary = s.items_summary ? *s.items_summary : [&] {
      ItemsAccumulator acc(spec);
      for (const auto& it : s.items) acc.add(it);
      return acc.finish();
    }();
    for (auto& [k, v] : summary.items()) out[k] = std::move(v);
  } else {
    json axes = json::array();
    for (const auto& a : spec.sweep.axes)
      axes.push_back({{"parameter", a.name()}, {"values", a.values}});
    out["axes"] = axes;
    json points = json::array();
    for (const auto& p : s.points) points.push_back(point_json(spec, p));
    out["points"] = std::move(points);
    out["best"] = s.best_point ? point_json(spec, s.points[*s.best_point]) : json(nullptr);
  }
  out["statistics"] = {
      {"cache_hits", s.cache.hits}, {"cache_misses", s.cache.misses}, {"not_computed", s.cache.not_computed}};
  return out;
}

}  // namespace bikestab::studies
