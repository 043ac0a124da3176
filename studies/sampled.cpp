#include "studies/sampled.h"

#include <algorithm>
#include <cmath>

#include "core/sampling/designs.h"

namespace bikestab::studies {

namespace {

using nlohmann::json;

std::optional<double> optional_number(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

json values_json(const std::vector<Variable>& variables, const std::vector<double>& x) {
  json out = json::object();
  for (std::size_t i = 0; i < variables.size(); ++i) out[variables[i].name()] = x[i];
  return out;
}

// The evaluation a point's JSON holds (evaluation_to_json's members; the errors are not needed).
Evaluation evaluation_from_json(const json& j) {
  Evaluation e;
  e.realisable = j.at("realisable").get<bool>();
  if (!e.realisable) return e;
  for (const auto& iv : j.at("stable_intervals"))
    e.stable_intervals.push_back({iv[0].get<double>(), iv[1].is_null() ? std::nullopt : std::optional(iv[1].get<double>())});
  e.weave_speed = optional_number(j, "weave_speed");
  e.capsize_speed = optional_number(j, "capsize_speed");
  e.margin = optional_number(j, "margin");
  e.max_stable_lean = optional_number(j, "max_stable_lean_deg");
  return e;
}

// The objectives of one evaluation, in their own sense (score()'s definitions).
std::optional<double> objective_value(const Evaluation& e, Objective o, const SpeedRange& range) {
  OptimiseSpec os;
  os.objective = o;
  return score(e, os, range).objective;
}

// The objectives a sample's summary describes: the three of the upright band, and the largest
// stable lean when it is the sample's objective (only then are the maps of steady turns computed).
std::vector<Objective> reported_objectives(const StudySpec& spec) {
  std::vector<Objective> out = {Objective::stable_range, Objective::weave_speed, Objective::capsize_speed};
  if (spec.sample.objective == Objective::max_stable_lean) out.push_back(Objective::max_stable_lean);
  return out;
}

double rank_key(Objective o, double value) {
  return maximised(o) ? value : -value;
}

Score score_from_json(const json& best) {
  Score s;
  s.realisable = best.at("realisable").get<bool>();
  s.objective = optional_number(best, "objective");
  s.violation = best.at("violation").get<double>();
  s.feasible = best.at("feasible").get<bool>();
  s.merit = best.at("merit").get<double>();
  return s;
}

sampling::Sampler sampler_of(const StudySpec& spec) {
  if (spec.kind == Kind::sample)
    return {spec.sample.method, spec.sample.variables.size(), static_cast<std::uint64_t>(spec.sample.designs),
            spec.sample.seed};
  return {spec.starts.method, spec.optimise.variables.size(), static_cast<std::uint64_t>(spec.starts.count),
          spec.optimise.seed};
}

}  // namespace

std::vector<double> sample_values(const StudySpec& spec, std::size_t item) {
  return scale_to_bounds(spec.sample.variables, sampler_of(spec).point(item));
}

json sample_point(const StudySpec& spec, std::size_t item, DesignEvaluator& evaluate) {
  const std::vector<double> x = sample_values(spec, item);
  const Evaluation e = evaluate(spec.params_at(spec.sample.variables, x));
  json out = evaluation_to_json(e);
  out["values"] = values_json(spec.sample.variables, x);
  if (e.realisable) out["stable_range"] = stable_length(e.stable_intervals, spec.speed_range);
  return out;
}

std::vector<double> start_values(const StudySpec& spec, std::size_t item) {
  return scale_to_bounds(spec.optimise.variables, sampler_of(spec).point(item));
}

std::optional<json> multistart_run(const StudySpec& spec, std::size_t item, DesignEvaluator& evaluate,
                                   const std::function<bool()>& cancelled, const std::function<void()>& on_evaluation) {
  const OptimiseSpec& o = spec.optimise;
  MinimiseOptions mo = minimise_options(spec);
  mo.x0 = start_values(spec, item);
  mo.seed = o.seed + item;
  std::optional<DesignRecord> best;
  int evaluations = 0;
  auto merit = [&](std::span<const double> x) {
    const Params p = spec.params_at(o.variables, x);
    Evaluation e = evaluate(p);
    const Score sc = score(e, o, spec.speed_range);
    const int index = evaluations++;
    if (!best || better(sc, best->score))
      best = DesignRecord{p, std::move(e), sc, index, std::vector<double>(x.begin(), x.end())};
    if (on_evaluation) on_evaluation();
    return sc.merit;
  };
  bool stopped = false;
  const MinimiseSummary ms = minimise(mo, merit, [&] { return stopped = cancelled && cancelled(); });
  if (stopped || ms.reason == StopReason::cancelled) return std::nullopt;
  json run = {{"run", item},
              {"seed", mo.seed},
              {"start", values_json(o.variables, mo.x0)},
              {"evaluations", evaluations},
              {"stop", {{"reason", stop_reason_name(ms.reason)}, {"message", ms.message}, {"nlopt_result", ms.nlopt_result}}},
              {"best", nullptr}};
  if (best) {
    json b = design_summary(spec, *best);
    b["realisable"] = best->score.realisable;
    b["violation"] = best->score.violation;
    b["merit"] = best->score.merit;
    run["best"] = std::move(b);
  }
  return run;
}

std::optional<double> item_rank(const StudySpec& spec, const json& item) {
  if (spec.kind == Kind::sample) {
    const auto v = objective_value(evaluation_from_json(item), spec.sample.objective, spec.speed_range);
    if (!v) return std::nullopt;
    return rank_key(spec.sample.objective, *v);
  }
  if (spec.kind == Kind::multistart) {
    const json& b = item.at("best");
    if (b.is_null() || !b.at("feasible").get<bool>()) return std::nullopt;
    return -b.at("merit").get<double>();
  }
  return optional_number(item, "stable_range");
}

json describe_values(std::vector<double> x) {
  json q = json::object();
  const auto n = x.size();
  if (n == 0) {
    for (const double p : kSampleQuantiles) q[format_number(p)] = nullptr;
    return {{"count", 0}, {"mean", nullptr}, {"std", nullptr}, {"min", nullptr}, {"max", nullptr}, {"quantiles", q}};
  }
  double sum = 0;
  for (const double v : x) sum += v;
  const double mean = sum / static_cast<double>(n);
  double ss = 0;
  for (const double v : x) ss += (v - mean) * (v - mean);
  std::sort(x.begin(), x.end());
  for (const double p : kSampleQuantiles) {
    const double h = static_cast<double>(n - 1) * p;
    const auto lo = static_cast<std::size_t>(std::floor(h));
    const std::size_t hi = std::min(lo + 1, n - 1);
    q[format_number(p)] = x[lo] + (h - static_cast<double>(lo)) * (x[hi] - x[lo]);
  }
  return {{"count", n},
          {"mean", mean},
          {"std", n > 1 ? json(std::sqrt(ss / static_cast<double>(n - 1))) : json(nullptr)},
          {"min", x.front()},
          {"max", x.back()},
          {"quantiles", q}};
}

void ItemsAccumulator::add(const json& item) {
  const std::int64_t index = items_++;
  if (spec_.kind == Kind::sample) {
    const Evaluation e = evaluation_from_json(item);
    if (!e.realisable) return;
    ++realisable_;
    std::optional<double> key;
    for (const Objective o : reported_objectives(spec_)) {
      const auto v = objective_value(e, o, spec_.speed_range);
      if (v) values_[static_cast<int>(o)].push_back(*v);
      if (v && o == spec_.sample.objective) key = rank_key(o, *v);
    }
    if (stable_length(e.stable_intervals, spec_.speed_range) > 0) ++self_stable_;
    const auto k = static_cast<std::size_t>(spec_.sample.best);
    if (!key || k == 0) return;
    if (best_.size() == k && !(*key > best_.back().key)) return;  // ties keep the earlier design
    json point = item;
    point["design"] = index;
    auto at = std::upper_bound(best_.begin(), best_.end(), *key, [](double v, const Ranked& r) { return v > r.key; });
    best_.insert(at, Ranked{*key, index, std::move(point)});
    if (best_.size() > k) best_.pop_back();
  } else if (spec_.kind == Kind::multistart) {
    evaluations_ += item.at("evaluations").get<std::int64_t>();
    const json& b = item.at("best");
    if (b.is_null()) return;
    const Score s = score_from_json(b);
    if (!best_score_ || better(s, *best_score_)) {
      best_score_ = s;
      best_run_ = index;
      best_run_json_ = item;
    }
  }
}

json ItemsAccumulator::finish() const {
  if (spec_.kind == Kind::sample) {
    json objectives = json::object();
    for (const Objective o : reported_objectives(spec_))
      objectives[objective_name(o)] = describe_values(values_[static_cast<int>(o)]);
    json best = json::array();
    for (const auto& r : best_) best.push_back(r.point);
    const auto n = static_cast<double>(items_);
    return {{"summary",
             {{"designs", items_},
              {"realisable", realisable_},
              {"not_realisable", items_ - realisable_},
              {"self_stable", self_stable_},
              {"fraction_self_stable", items_ > 0 ? json(static_cast<double>(self_stable_) / n) : json(nullptr)},
              {"objectives", objectives}}},
            {"best", best}};
  }
  // multistart: the best run's best design and the base, reported as an optimisation reports
  // them (evaluated again: the same bits).
  const OptimiseSpec& o = spec_.optimise;
  DesignEvaluator evaluate(spec_, nullptr);
  DesignRecord base{spec_.base_params(), evaluate(spec_.base_params()), {}, -1, spec_.base_values(o.variables)};
  base.score = score(base.evaluation, o, spec_.speed_range);
  json out = {{"evaluations", evaluations_}, {"base", design_report(spec_, base, kResultSpeeds)}, {"best", nullptr},
              {"best_run", nullptr}, {"improvement", nullptr}};
  if (best_run_ < 0) return out;
  const json& b = best_run_json_.at("best");
  std::vector<double> x;
  for (const auto& v : o.variables) x.push_back(b.at("variables").at(v.name()).get<double>());
  const Params p = spec_.params_at(o.variables, x);
  DesignRecord best{p, evaluate(p), {}, b.at("evaluation").get<int>(), x};
  best.score = score(best.evaluation, o, spec_.speed_range);
  json report = design_report(spec_, best, kResultSpeeds);
  report["run"] = best_run_;
  out["best"] = std::move(report);
  out["best_run"] = best_run_;
  if (best.score.feasible && best.score.objective && base.score.objective) {
    const double d = *best.score.objective - *base.score.objective;
    out["improvement"] = maximised(o.objective) ? d : -d;
  }
  return out;
}

}  // namespace bikestab::studies
