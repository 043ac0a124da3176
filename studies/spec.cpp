#include "studies/spec.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "core/input.h"
#include "core/loads/loads_input.h"
#include "studies/nlopt_adapter.h"

namespace bikestab::studies {

namespace {

using nlohmann::json;

using Errors = FieldErrors;

// An object whose keys must be among `allowed`; false (and an error) when `j` is not an object.
bool object_with(const json& j, const std::string& field, std::initializer_list<std::string_view> allowed,
                 Errors& errors) {
  return read_object(j, field, {}, allowed, errors, "study");
}

// A load field's name ("loads[0].mass") read against the base's loads; `loads` is null when the
// base could not be read (then only its spelling is checked).
std::optional<Target> load_target(const std::string& name, const std::vector<loads::Load>* loads,
                                  const std::string& field, Errors& errors) {
  // Without the base, any of kMaxLoads symmetric loads: only the spelling is checked (the base's
  // own errors say what is wrong with it).
  const std::vector<loads::Load> any(loads ? 0 : loads::kMaxLoads);
  const auto f = loads::read_load_field(name, loads ? *loads : any, field, errors);
  if (!f) return std::nullopt;
  Target t;
  t.load = *f;
  return t;
}

std::optional<Target> target_of(const json& v, const std::string& field, const std::vector<loads::Load>* loads,
                                Errors& errors) {
  if (v.is_string()) {
    const std::string name = v.get<std::string>();
    if (const auto i = param_index(name)) {
      Target t;
      t.parameter = *i;
      return t;
    }
    if (loads::looks_like_load_field(name)) return load_target(name, loads, field, errors);
  }
  errors.add(field, json_text(v), "must be the name of one of the 26 benchmark parameters (w, c, lam, ..., IFyy)");
  return std::nullopt;
}

// A load's mass is >= 0.
bool check_target_value(const Target& t, double x, const std::string& field, const json& given, Errors& errors) {
  if (t.load && t.load->quantity == loads::LoadQuantity::mass && x < 0) {
    errors.add(field, json_text(given), "a load's mass must be >= 0 kg");
    return false;
  }
  return true;
}

std::optional<Kind> kind_of(const json& v, Errors& errors) {
  if (v == "sweep") return Kind::sweep;
  if (v == "optimise" || v == "optimize") return Kind::optimise;
  if (v == "sample") return Kind::sample;
  if (v == "multistart") return Kind::multistart;
  errors.add("kind", json_text(v), "must be \"sweep\", \"optimise\", \"sample\" or \"multistart\"");
  return std::nullopt;
}

std::optional<sampling::Sampling> sampling_of(const json& v, const std::string& field, Errors& errors) {
  if (v == "sobol") return sampling::Sampling::sobol;
  if (v == "lhs") return sampling::Sampling::lhs;
  errors.add(field, json_text(v), "must be \"sobol\" (scrambled Sobol) or \"lhs\" (Latin hypercube)");
  return std::nullopt;
}

SpeedRange speed_range_of(const json& v, Errors& errors) {
  SpeedRange r;
  if (!v.is_array() || v.size() != 2) {
    errors.add("speed_range", json_text(v), "must be [from, to] in m/s");
    return r;
  }
  const auto from = read_speed(v[0], "speed_range[0]", errors);
  const auto to = read_speed(v[1], "speed_range[1]", errors);
  if (from && to) {
    if (!(*from < *to))
      errors.add("speed_range[1]", json_text(v[1]), "must be > speed_range[0] (" + format_number(*from) + ")");
    r = {*from, *to};
  }
  return r;
}

std::optional<Axis> axis_of(const json& a, const std::string& field, const std::vector<loads::Load>* loads,
                            Errors& errors) {
  if (!object_with(a, field, {"parameter", "values", "from", "to", "steps"}, errors)) return std::nullopt;
  const std::size_t before = errors.size();
  Axis axis{};
  if (!a.contains("parameter")) {
    errors.add(field + ".parameter", "missing", "required field");
  } else if (const auto t = target_of(a["parameter"], field + ".parameter", loads, errors)) {
    static_cast<Target&>(axis) = *t;
  }
  const bool list = a.contains("values");
  const bool range = a.contains("from") || a.contains("to") || a.contains("steps");
  if (list == range) {
    errors.add(field, json_text(a), "give either \"values\" (a list) or \"from\", \"to\" and \"steps\"");
    return std::nullopt;
  }
  if (list) {
    const json& vs = a["values"];
    if (!vs.is_array() || vs.empty()) {
      errors.add(field + ".values", json_text(vs), "must be a non-empty list of numbers");
    } else if (vs.size() > kMaxGridPoints) {
      errors.add(field + ".values", std::to_string(vs.size()) + " values",
                 "at most " + std::to_string(kMaxGridPoints) + " grid points per sweep");
    } else {
      for (std::size_t i = 0; i < vs.size(); ++i)
        if (const auto x = read_number(vs[i], field + ".values[" + std::to_string(i) + "]", errors))
          axis.values.push_back(*x);
    }
  } else {
    std::optional<double> from, to;
    std::optional<std::int64_t> steps;
    for (const char* f : {"from", "to", "steps"})
      if (!a.contains(f)) errors.add(field + "." + f, "missing", "required field");
    if (a.contains("from")) from = read_number(a["from"], field + ".from", errors);
    if (a.contains("to")) to = read_number(a["to"], field + ".to", errors);
    if (a.contains("steps"))
      steps = read_integer(a["steps"], field + ".steps", 2, static_cast<std::int64_t>(kMaxGridPoints), errors);
    if (from && to && !(*to > *from))
      errors.add(field + ".to", json_text(a["to"]), "must be > " + field + ".from (" + format_number(*from) + ")");
    if (errors.size() == before && steps) {
      // from + k (to - from) / (steps - 1): both ends exact.
      for (std::int64_t k = 0; k < *steps; ++k)
        axis.values.push_back(
            k == *steps - 1 ? *to : *from + (*to - *from) * static_cast<double>(k) / static_cast<double>(*steps - 1));
    }
  }
  if (errors.size() == before && list) {
    for (std::size_t i = 0; i < axis.values.size(); ++i)
      check_target_value(axis, axis.values[i], field + ".values[" + std::to_string(i) + "]", a["values"][i], errors);
  } else if (errors.size() == before) {
    check_target_value(axis, axis.values.front(), field + ".from", a["from"], errors);
  }
  if (errors.size() != before) return std::nullopt;
  return axis;
}

SweepSpec sweep_of(const json& s, std::size_t max_points, const std::vector<loads::Load>* loads, Errors& errors) {
  SweepSpec out;
  if (!object_with(s, "sweep", {"axes"}, errors)) return out;
  if (!s.contains("axes")) {
    errors.add("sweep.axes", "missing", "required field");
    return out;
  }
  const json& axes = s["axes"];
  if (!axes.is_array() || axes.empty() || axes.size() > kParamNames.size()) {
    errors.add("sweep.axes", json_text(axes), "must be a list of 1 to 26 axes, one parameter each");
    return out;
  }
  for (std::size_t i = 0; i < axes.size(); ++i)
    if (auto a = axis_of(axes[i], "sweep.axes[" + std::to_string(i) + "]", loads, errors))
      out.axes.push_back(std::move(*a));
  if (out.axes.size() != axes.size()) return out;
  for (std::size_t i = 1; i < out.axes.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (out.axes[i].same_target(out.axes[k]))
        errors.add("sweep.axes[" + std::to_string(i) + "].parameter", json_text(axes[i]["parameter"]),
                   "must differ from sweep.axes[" + std::to_string(k) + "].parameter");
  if (const std::size_t n = out.points(); n > max_points)
    errors.add("sweep.axes",
               (n == SIZE_MAX ? std::string("more than ") : std::string()) + std::to_string(n) + " grid points",
               "at most " + std::to_string(max_points) +
                   (max_points == kMaxGridPoints ? " grid points per sweep" : " grid points per sharded sweep"));
  return out;
}

std::optional<Objective> objective_of(const json& v, const std::string& field, Errors& errors) {
  for (const Objective o :
       {Objective::stable_range, Objective::weave_speed, Objective::capsize_speed, Objective::max_stable_lean})
    if (v == objective_name(o)) return o;
  errors.add(field, json_text(v), "must be \"stable_range\", \"weave_speed\", \"capsize_speed\" or \"max_stable_lean\"");
  return std::nullopt;
}

// `base`: the spec with its base design read (null when it could not be); `base_inside`: the
// base's values must lie inside the bounds (an optimisation starts there).
std::vector<Variable> variables_of(const json& vars, const std::string& section, const StudySpec* base,
                                   bool base_inside, Errors& errors) {
  std::vector<Variable> out;
  if (!vars.is_object() || vars.empty()) {
    errors.add(section + ".variables", json_text(vars),
               "must be an object of one or more parameters, each {\"min\", \"max\"}");
    return out;
  }
  for (const auto& [name, bounds] : vars.items()) {
    std::string field = section;
    field += ".variables.";
    field += name;
    Variable var;
    if (const auto idx = param_index(name)) {
      var.parameter = *idx;
    } else if (loads::looks_like_load_field(name)) {
      const auto t = load_target(name, base ? &base->loads : nullptr, field, errors);
      if (!t) continue;
      static_cast<Target&>(var) = *t;
    } else {
      errors.add(field, json_text(bounds), "unknown parameter (expected one of the 26 benchmark parameters)");
      continue;
    }
    if (std::any_of(out.begin(), out.end(), [&](const Variable& v) { return v.same_target(var); })) {
      errors.add(field, json_text(bounds), "given twice (lam and lambda are the same parameter)");
      continue;
    }
    if (!object_with(bounds, field, {"min", "max"}, errors)) continue;
    std::optional<double> lo, hi;
    for (const char* f : {"min", "max"})
      if (!bounds.contains(f)) errors.add(field + "." + f, "missing", "required field");
    if (bounds.contains("min")) lo = read_number(bounds["min"], field + ".min", errors);
    if (bounds.contains("max")) hi = read_number(bounds["max"], field + ".max", errors);
    if (!lo || !hi) continue;
    if (!(*lo < *hi)) {
      errors.add(field + ".max", json_text(bounds["max"]), "must be > " + field + ".min (" + format_number(*lo) + ")");
      continue;
    }
    if (!check_target_value(var, *lo, field + ".min", bounds["min"], errors)) continue;
    const double x0 = base_inside && base ? base->base_value(var) : *lo;
    if (!(x0 >= *lo && x0 <= *hi)) {
      errors.add(field, json_text(bounds),
                 "the base design's value " + format_number(x0) +
                     " must lie inside [min, max]: the optimisation starts there");
      continue;
    }
    var.min = *lo;
    var.max = *hi;
    out.push_back(var);
  }
  std::sort(out.begin(), out.end(), target_before);
  return out;
}

std::vector<Constraint> constraints_of(const json& cs, const std::string& section, Errors& errors) {
  std::vector<Constraint> out;
  if (!object_with(cs, section + ".constraints", {"weave_speed", "capsize_speed", "stable_range"}, errors)) return out;
  for (const Quantity q : {Quantity::weave_speed, Quantity::capsize_speed, Quantity::stable_range}) {
    const std::string name = quantity_name(q);
    if (!cs.contains(name)) continue;
    std::string field = section;
    field += ".constraints.";
    field += name;
    const json& b = cs[name];
    if (!object_with(b, field, {"min", "max"}, errors)) continue;
    if (b.empty()) {
      errors.add(field, json_text(b), "give \"min\", \"max\" or both (m/s)");
      continue;
    }
    Constraint c{q, std::nullopt, std::nullopt};
    const std::size_t before = errors.size();
    if (b.contains("min")) c.min = read_speed(b["min"], field + ".min", errors);
    if (b.contains("max")) c.max = read_speed(b["max"], field + ".max", errors);
    if (c.min && c.max && *c.max < *c.min)
      errors.add(field + ".max", json_text(b["max"]), "must be >= " + field + ".min (" + format_number(*c.min) + ")");
    if (errors.size() == before) out.push_back(c);
  }
  return out;
}

// "optimise", or "multistart" (whose runs start from a sample, not from the base design, and
// which also has "starts" and "sampling").
OptimiseSpec optimise_of(const json& o, const std::string& section, const StudySpec& base, StartsSpec* starts,
                         Errors& errors) {
  OptimiseSpec out;
  out.algorithm = default_algorithm();
  const bool ok =
      starts ? object_with(o, section,
                           {"variables", "objective", "constraints", "algorithm", "max_evaluations", "seed", "xtol_rel",
                            "ftol_abs", "starts", "sampling"},
                           errors)
             : object_with(
                   o, section,
                   {"variables", "objective", "constraints", "algorithm", "max_evaluations", "seed", "xtol_rel", "ftol_abs"},
                   errors);
  if (!ok) return out;
  if (!o.contains("variables")) {
    errors.add(section + ".variables", "missing", "required field");
  } else {
    out.variables = variables_of(o["variables"], section, &base, starts == nullptr, errors);
  }
  if (o.contains("objective"))
    if (const auto obj = objective_of(o["objective"], section + ".objective", errors)) out.objective = *obj;
  if (o.contains("constraints")) out.constraints = constraints_of(o["constraints"], section, errors);
  if (o.contains("algorithm")) {
    const json& a = o["algorithm"];
    if (!a.is_string() || !is_algorithm(a.get<std::string>())) {
      errors.add(section + ".algorithm", json_text(a),
                 "must be the name of an NLopt algorithm, e.g. \"LN_SBPLX\", \"LN_BOBYQA\", \"GN_CRS2_LM\", "
                 "\"GN_ISRES\" (docs/STUDIES.md lists them)");
    } else if (!is_available(a.get<std::string>())) {
      errors.add(section + ".algorithm", json_text(a),
                 "is an NLopt algorithm this build of the library does not provide (StoGO and AGS need NLopt's "
                 "C++ part, LD_LBFGS_NOCEDAL is never built); choose another");
    } else {
      out.algorithm = canonical_algorithm(a.get<std::string>());
    }
  }
  if (o.contains("max_evaluations"))
    if (const auto n = read_integer(o["max_evaluations"], section + ".max_evaluations", 1, kMaxEvaluations, errors))
      out.max_evaluations = static_cast<int>(*n);
  if (o.contains("seed"))
    if (const auto s = read_integer(o["seed"], section + ".seed", 0, std::int64_t{1} << 53, errors))
      out.seed = static_cast<std::uint64_t>(*s);
  for (const char* f : {"xtol_rel", "ftol_abs"}) {
    if (!o.contains(f)) continue;
    const std::string field = section + "." + f;
    const auto x = read_number(o[f], field, errors);
    if (x && *x < 0) errors.add(field, json_text(o[f]), "must be >= 0 (0 switches the criterion off)");
    if (x && *x >= 0) (std::string_view(f) == "xtol_rel" ? out.xtol_rel : out.ftol_abs) = *x;
  }
  if (starts) {
    if (!o.contains("starts")) {
      errors.add(section + ".starts", "missing", "required field (the number of runs)");
    } else if (const auto m = read_integer(o["starts"], section + ".starts", 1,
                                           static_cast<std::int64_t>(limits::kMaxStarts), errors)) {
      starts->count = *m;
    }
    if (o.contains("sampling"))
      if (const auto m = sampling_of(o["sampling"], section + ".sampling", errors)) starts->method = *m;
  }
  return out;
}

SampleSpec sample_of(const json& o, std::size_t max_points, const StudySpec* base, Errors& errors) {
  SampleSpec out;
  if (!object_with(o, "sample", {"variables", "sampling", "designs", "seed", "objective", "best"}, errors)) return out;
  if (!o.contains("variables")) {
    errors.add("sample.variables", "missing", "required field");
  } else {
    out.variables = variables_of(o["variables"], "sample", base, false, errors);
    if (out.variables.size() > sampling::kMaxSobolDimensions)
      errors.add("sample.variables", std::to_string(out.variables.size()) + " variables", "at most 26");
  }
  if (o.contains("sampling"))
    if (const auto m = sampling_of(o["sampling"], "sample.sampling", errors)) out.method = *m;
  if (!o.contains("designs")) {
    errors.add("sample.designs", "missing", "required field (the number of designs)");
  } else if (const auto n = read_integer(o["designs"], "sample.designs", 1, static_cast<std::int64_t>(max_points),
                                         errors)) {
    out.designs = *n;
  }
  if (o.contains("seed"))
    if (const auto v = read_integer(o["seed"], "sample.seed", 0, std::int64_t{1} << 53, errors))
      out.seed = static_cast<std::uint64_t>(*v);
  if (o.contains("objective"))
    if (const auto obj = objective_of(o["objective"], "sample.objective", errors)) out.objective = *obj;
  if (o.contains("best"))
    if (const auto k = read_integer(o["best"], "sample.best", 0, kMaxBestDesigns, errors)) out.best = static_cast<int>(*k);
  return out;
}

}  // namespace

std::string kind_name(Kind k) {
  switch (k) {
    case Kind::sweep: return "sweep";
    case Kind::sample: return "sample";
    case Kind::multistart: return "multistart";
    case Kind::optimise: break;
  }
  return "optimise";
}

std::string Target::name() const {
  return load ? loads::load_field_name(*load) : std::string(kParamNames[parameter]);
}

bool target_before(const Target& a, const Target& b) {
  if (a.load.has_value() != b.load.has_value()) return !a.load;
  return a.load ? *a.load < *b.load : a.parameter < b.parameter;
}

double StudySpec::base_value(const Target& t) const {
  return t.load ? loads::load_field_value(loads, *t.load) : base_params()[t.parameter];
}

Params StudySpec::with_loads(const std::vector<loads::Load>& l) const {
  return loads::add_loads(unloaded, l, "base.loads");
}

std::vector<double> scale_to_bounds(const std::vector<Variable>& variables, const std::vector<double>& u) {
  std::vector<double> x(variables.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = variables[i].min + (variables[i].max - variables[i].min) * u[i];
  return x;
}

std::size_t StudySpec::items() const {
  switch (kind) {
    case Kind::sweep: return sweep.points();
    case Kind::sample: return static_cast<std::size_t>(sample.designs);
    case Kind::multistart: return static_cast<std::size_t>(starts.count);
    case Kind::optimise: break;
  }
  return 1;
}

// In the order of the enumerations.
constexpr const char* kObjectiveNames[] = {"stable_range", "weave_speed", "capsize_speed", "max_stable_lean"};
constexpr const char* kQuantityNames[] = {"weave_speed", "capsize_speed", "stable_range"};

std::string objective_name(Objective o) {
  return kObjectiveNames[static_cast<int>(o)];
}
std::string quantity_name(Quantity q) {
  return kQuantityNames[static_cast<int>(q)];
}

bool maximised(Objective o) {
  return o != Objective::weave_speed;
}

std::string default_algorithm() {
  return "GN_CRS2_LM";
}

std::size_t SweepSpec::points() const {
  std::size_t n = axes.empty() ? 0 : 1;
  for (const auto& a : axes) {
    if (!a.values.empty() && n > SIZE_MAX / a.values.size()) return SIZE_MAX;
    n *= a.values.size();
  }
  return n;
}

std::vector<double> SweepSpec::point(std::size_t item) const {
  std::vector<double> v(axes.size());
  for (std::size_t a = axes.size(); a-- > 0;) {
    const std::size_t n = axes[a].values.size();
    v[a] = axes[a].values[item % n];
    item /= n;
  }
  return v;
}

int StudySpec::total_evaluations() const {
  return kind == Kind::optimise ? optimise.max_evaluations : static_cast<int>(items());
}

StudySpec parse_study_spec(const json& j, std::size_t max_grid_points) {
  Errors errors;
  StudySpec s;
  if (!j.is_object()) throw ValidationError({{"study", json_text(j), "must be a JSON object"}});
  object_with(j, "", {"kind", "name", "base", "model", "speed_range", "sweep", "optimise", "sample", "multistart"},
              errors);
  std::optional<Kind> kind;
  if (!j.contains("kind")) {
    errors.add("kind", "missing", "required field (\"sweep\", \"optimise\", \"sample\" or \"multistart\")");
  } else {
    kind = kind_of(j["kind"], errors);
  }
  if (j.contains("name"))
    if (auto n = read_string(j["name"], "name", limits::kMaxNameLength, errors)) s.name = std::move(*n);
  bool base_ok = false;
  if (!j.contains("base")) {
    errors.add("base", "missing", "required field (a BIKE, e.g. {\"preset\": \"benchmark\"})");
  } else if (auto base = read_bicycle(j["base"], "base", errors)) {
    s.base = std::move(*base);
    s.base_json = j["base"];
    if (!s.base.benchmark())
      errors.add("base", json_text(j["base"]),
                 "a study varies the 26 benchmark parameters: give a benchmark-parametrised bicycle (`bikestab "
                 "convert` turns a sevilla bicycle into one)");
    else
      base_ok = true;
    if (base_ok) {
      // The bicycle before its loads and the loads, read by the same boundary: the base's
      // parameters are add_loads of them (read_bicycle_additions), so a point's are too.
      s.unloaded = s.base_params();
      if (j["base"].is_object() && j["base"].contains("loads")) {
        json bare = j["base"];
        bare.erase("loads");
        FieldErrors again;
        const auto b0 = read_bicycle(bare, "base", again);
        const auto l = loads::read_loads(j["base"]["loads"], "base.loads", again);
        again.throw_if_any();
        s.unloaded = std::get<Params>(b0->params);
        s.loads = *l;
      }
    }
  }
  if (j.contains("model"))
    if (const auto m = read_model(j["model"], "model", errors)) s.model = *m;
  if (j.contains("speed_range")) s.speed_range = speed_range_of(j["speed_range"], errors);
  if (kind) {
    s.kind = *kind;
    const std::string section = kind_name(*kind);
    for (const Kind k : {Kind::sweep, Kind::optimise, Kind::sample, Kind::multistart}) {
      const std::string other = kind_name(k);
      if (k != *kind && j.contains(other))
        errors.add(other, json_text(j[other]), "not allowed in a study of kind \"" + section + "\"");
    }
    if (!j.contains(section)) {
      errors.add(section, "missing", "required for a study of kind \"" + section + "\"");
    } else if (*kind == Kind::sweep) {
      s.sweep = sweep_of(j["sweep"], max_grid_points, base_ok ? &s.loads : nullptr, errors);
    } else if (*kind == Kind::sample) {
      s.sample = sample_of(j["sample"], max_grid_points, base_ok ? &s : nullptr, errors);
    } else if (base_ok) {
      const bool multistart = *kind == Kind::multistart;
      s.optimise = optimise_of(j[section], section, s, multistart ? &s.starts : nullptr, errors);
      if (multistart && s.starts.count > 0 && s.optimise.variables.size() > sampling::kMaxSobolDimensions)
        errors.add("multistart.variables", std::to_string(s.optimise.variables.size()), "at most 26");
      // One process runs every start: all their evaluations together within one optimisation's
      // budget; sharded, each shard's (studies/shard.h, check_shardable).
      if (multistart && max_grid_points == kMaxGridPoints && s.starts.count > 0 &&
          s.starts.count * s.optimise.max_evaluations > kMaxEvaluations)
        errors.add("multistart.starts", std::to_string(s.starts.count),
                   "starts x max_evaluations (" + std::to_string(s.starts.count * s.optimise.max_evaluations) +
                       ") must be at most " + std::to_string(kMaxEvaluations) +
                       " in one process (run it in shards for more: each shard's runs within that budget)");
    }
  }
  errors.throw_if_any();
  return s;
}

json spec_to_json(const StudySpec& s) {
  json j = {{"kind", kind_name(s.kind)},
            {"base", s.base_json},
            {"model", model_name(s.model)},
            {"speed_range", {s.speed_range.from, s.speed_range.to}}};
  if (!s.name.empty()) j["name"] = s.name;
  if (s.kind == Kind::sweep) {
    json axes = json::array();
    for (const auto& a : s.sweep.axes) axes.push_back({{"parameter", a.name()}, {"values", a.values}});
    j["sweep"] = {{"axes", axes}};
  } else if (s.kind == Kind::sample) {
    const SampleSpec& o = s.sample;
    json vars = json::object();
    for (const auto& v : o.variables) vars[v.name()] = {{"min", v.min}, {"max", v.max}};
    j["sample"] = {{"variables", vars},
                   {"sampling", sampling::sampling_name(o.method)},
                   {"designs", o.designs},
                   {"seed", o.seed},
                   {"objective", objective_name(o.objective)},
                   {"best", o.best}};
  } else {
    const OptimiseSpec& o = s.optimise;
    json vars = json::object();
    for (const auto& v : o.variables) vars[v.name()] = {{"min", v.min}, {"max", v.max}};
    json cons = json::object();
    for (const auto& c : o.constraints) {
      json b = json::object();
      if (c.min) b["min"] = *c.min;
      if (c.max) b["max"] = *c.max;
      cons[quantity_name(c.quantity)] = b;
    }
    json& section = j[kind_name(s.kind)];
    section = {{"variables", vars},
                     {"objective", objective_name(o.objective)},
                     {"constraints", cons},
                     {"algorithm", o.algorithm},
                     {"max_evaluations", o.max_evaluations},
                     {"seed", o.seed},
                     {"xtol_rel", o.xtol_rel},
                     {"ftol_abs", o.ftol_abs}};
    if (s.kind == Kind::multistart) {
      section["starts"] = s.starts.count;
      section["sampling"] = sampling::sampling_name(s.starts.method);
    }
  }
  return j;
}

}  // namespace bikestab::studies
