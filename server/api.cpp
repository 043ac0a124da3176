#include "server/api.h"

#include <array>
#include <cmath>
#include <cstring>
#include <optional>

#include "core/presets.h"
#include "core/results_json.h"
#include "server/openapi_data.h"
#include "server/problem.h"
#include "server/request_json.h"
#include "server/studies_routes.h"

namespace bikestab::server {

namespace {

using nlohmann::json;

// ---- Reading requests ----

using Errors = FieldErrors;

// The body as a JSON object. Unknown and missing fields go to `errors`, to be reported with
// the errors of the fields that are there.
json request_object(std::string_view body, std::initializer_list<std::string_view> required,
                    std::initializer_list<std::string_view> optional, Errors& errors) {
  json j = parse_request_json(body, kMaxJsonDepth);
  if (!j.is_object()) throw ValidationError({{"body", json_text(j), "must be a JSON object"}});
  std::string allowed;
  for (auto list : {required, optional})
    for (auto f : list) allowed.append(allowed.empty() ? "" : ", ").append(f);
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (auto list : {required, optional})
      for (auto f : list) known = known || key == f;
    if (!known) errors.add(key, json_text(value), "unknown field (allowed: " + allowed + ")");
  }
  for (auto f : required)
    if (!j.contains(f)) errors.add(std::string(f), "missing", "required field");
  return j;
}

double number_field(const json& v, const std::string& field) {
  if (!v.is_number()) throw ValidationError({{field, json_text(v), "must be a number"}});
  return v.get<double>();
}

double speed_field(const json& v, const std::string& field) {
  const double x = number_field(v, field);
  check_speed(x, field);
  return x;
}

// core names a field from the root of the bicycle ("preset", "overrides.c") or, for the rules
// of a realisable bicycle, by the parameter alone ("mB"). In a request the bicycle sits under
// "bicycle", and a parameter is named where it was given.
ValidationError in_request(const ValidationError& e, const json& bicycle) {
  auto errors = e.errors();
  const bool spelt_out = bicycle.is_object() && bicycle.contains("parameters");
  const json* overrides = bicycle.is_object() && bicycle.contains("overrides") ? &bicycle["overrides"] : nullptr;
  for (auto& err : errors) {
    std::string& f = err.field;
    if (f == "model" || f == "bicycle" || f.rfind("bicycle.", 0) == 0) continue;
    const bool bare = f.find('.') == std::string::npos && f != "preset" && f != "parametrisation" &&
                      f != "parameters" && f != "overrides";
    const char* prefix = "bicycle.";
    if (bare && spelt_out) {
      prefix = "bicycle.parameters.";
    } else if (bare && overrides && overrides->is_object() && overrides->contains(f)) {
      prefix = "bicycle.overrides.";
    }
    f.insert(0, prefix);
  }
  return ValidationError(std::move(errors));
}

Bike bicycle_field(const json& bicycle) {
  try {
    return bike_from_json(bicycle);
  } catch (const ValidationError& e) {
    throw in_request(e, bicycle);
  }
}

std::optional<Model> model_field(const json& body) {
  if (!body.contains("model")) return std::nullopt;
  const json& m = body["model"];
  if (!m.is_string()) throw ValidationError({{"model", json_text(m), "must be \"closed-form\" or \"multibody\""}});
  return parse_model(m.get<std::string>(), "model");
}

struct Design {
  Bike bike;
  Model model;
  const json* bicycle;  // as given, for error messages; points into the request
};

// "bicycle" and "model" of a request; `more` reads the route's other fields in the same pass,
// so that every broken field is reported at once.
template <class More>
Design design_of(const json& body, Errors& errors, More&& more) {
  std::optional<Bike> bike;
  if (body.contains("bicycle")) bike = errors.attempt([&] { return bicycle_field(body["bicycle"]); });
  auto model = errors.attempt([&] { return model_field(body); });
  more();
  errors.throw_if_any();
  const Model chosen = model->value_or(default_model(*bike));
  return {std::move(*bike), chosen, &body["bicycle"]};
}

Design design_of(const json& body, Errors& errors) {
  return design_of(body, errors, [] {});
}

// The engine's own errors name "model" or a parameter of the bicycle.
Canonical linearised(const Design& d) {
  try {
    return linearise(d.bike, d.model);
  } catch (const ValidationError& e) {
    throw in_request(e, *d.bicycle);
  }
}

std::vector<double> speeds_field(const json& s) {
  const std::string limit = std::to_string(kMaxSweepSpeeds);
  if (s.is_array()) {
    if (s.empty()) throw ValidationError({{"speeds", "[]", "must hold at least one speed"}});
    if (s.size() > kMaxSweepSpeeds)
      throw ValidationError(
          {{"speeds", std::to_string(s.size()) + " speeds", "at most " + limit + " speeds per sweep"}});
    Errors errors;
    std::vector<double> out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
      if (auto v = errors.attempt([&] { return speed_field(s[i], "speeds[" + std::to_string(i) + "]"); }))
        out.push_back(*v);
    errors.throw_if_any();
    return out;
  }
  if (!s.is_object())
    throw ValidationError(
        {{"speeds", json_text(s), "must be {\"from\": a, \"to\": b, \"step\": s} or an array of speeds"}});
  Errors errors;
  for (const auto& [key, value] : s.items())
    if (key != "from" && key != "to" && key != "step")
      errors.add("speeds." + key, json_text(value), "unknown field (allowed: from, to, step)");
  for (const char* f : {"from", "to", "step"})
    if (!s.contains(f)) errors.add(std::string("speeds.") + f, "missing", "required field");
  errors.throw_if_any();
  const auto from = errors.attempt([&] { return speed_field(s["from"], "speeds.from"); });
  const auto to = errors.attempt([&] { return speed_field(s["to"], "speeds.to"); });
  const auto step = errors.attempt([&] { return number_field(s["step"], "speeds.step"); });
  errors.throw_if_any();
  if (!(*step > 0)) throw ValidationError({{"speeds.step", format_number(*step), "must be > 0"}});
  if (*to < *from)
    throw ValidationError({{"speeds.to", format_number(*to), "must be >= speeds.from (" + format_number(*from) + ")"}});
  // Counted before anything is allocated: a tiny step must not exhaust memory.
  const double count = std::floor((*to - *from) / *step + 1e-9) + 1;
  if (!(count <= static_cast<double>(kMaxSweepSpeeds)))
    throw ValidationError({{"speeds.step", format_number(*step),
                            "gives " + format_number(count) + " speeds; at most " + limit +
                                " per sweep (take a larger step or a narrower range)"}});
  return speed_range(*from, *to, *step);
}

// ---- Answers ----

ApiReply ok(std::string body) {
  return {200, std::move(body), "application/json", {}};
}

// What a result was computed with, as the CLI prints it.
ResultTags tags_of(const Design& d) {
  return {model_name(d.model), d.bike.parametrisation};
}

// The cached result for `key`, or `compute()` stored under it. A database that cannot be read
// costs the cache, not the answer.
template <class Compute>
ApiReply cached(ApiContext& ctx, store::CacheKey key, Compute&& compute) {
  try {
    if (auto hit = ctx.cache.find(key)) return {200, std::move(*hit), "application/json", "hit"};
  } catch (const store::StoreError& e) {
    ctx.log(json{{"event", "cache-read-failed"}, {"error", e.what()}}.dump());
  }
  std::string body = compute();
  ctx.cache.put(std::move(key), body);
  return {200, std::move(body), "application/json", "miss"};
}

ApiReply get_health(const ApiRequest&, ApiContext&) {
  static const std::string body =
      json{{"status", "ok"}, {"engine", store::engine_version()}, {"schema_version", store::latest_schema_version()}}
          .dump();
  return ok(body);
}

ApiReply get_openapi(const ApiRequest&, ApiContext&) {
  return ok(std::string(openapi_document()));
}

ApiReply get_bicycles(const ApiRequest&, ApiContext&) {
  static const std::string body = [] {
    json list = json::array();
    for (const auto& p : presets())
      list.push_back({{"name", p.name}, {"description", p.description}, {"parametrisation", p.parametrisation}});
    return list.dump();
  }();
  return ok(body);
}

ApiReply get_bicycle(const ApiRequest& rq, ApiContext&) {
  const std::string& name = rq.params.at(0);
  const Preset* p = find_preset(name);
  if (!p) throw ProblemError(status_problem(404, "no bicycle named '" + name + "'; GET /api/v1/bicycles lists them"));
  json params = json::object();
  if (p->parametrisation == "benchmark") {
    params = params_to_json(p->params);
  } else {
    for (const auto& [k, v] : p->values) params[k] = v;
  }
  return ok(json{
      {"name", p->name},
      {"description", p->description},
      {"parametrisation", p->parametrisation},
      {"parameters",
       params}}.dump());
}

// The mode structure (the labels' anchor, modes.h) of the designs a server thread analysed last:
// a client asking for one bicycle's eigenvalues at speed after speed pays for it once (~2 us,
// most of the analysis). Keyed by the matrices' bits, so it is exactly what would be computed.
const ModeStructure& structure_of(const Canonical& m) {
  struct Slot {
    std::array<double, 17> key;
    ModeStructure structure;
  };
  thread_local std::vector<Slot> slots;  // the last few designs, oldest first
  constexpr std::size_t kSlots = 8;
  std::array<double, 17> key;
  std::size_t k = 0;
  for (const Mat2<double>* A : {&m.M, &m.C1, &m.K0, &m.K2})
    for (int i = 0; i < 4; ++i) key[k++] = (*A)(i / 2, i % 2);
  key[k] = m.g;
  for (const Slot& s : slots)
    if (std::memcmp(s.key.data(), key.data(), sizeof key) == 0) return s.structure;
  if (slots.size() == kSlots) slots.erase(slots.begin());
  slots.push_back({key, mode_structure(m)});
  return slots.back().structure;
}

ApiReply post_eigenvalues(const ApiRequest& rq, ApiContext&) {
  Errors errors;
  const json body = request_object(rq.body, {"bicycle", "speed"}, {"model"}, errors);
  std::optional<double> v;
  const Design d = design_of(body, errors, [&] {
    if (body.contains("speed")) v = errors.attempt([&] { return speed_field(body["speed"], "speed"); });
  });
  const ResultTags tags = tags_of(d);
  const Canonical m = linearised(d);
  return ok(result_text(eigen_at(m, *v, &structure_of(m)), &tags));
}

ApiReply post_sweep(const ApiRequest& rq, ApiContext& ctx) {
  Errors errors;
  const json body = request_object(rq.body, {"bicycle", "speeds"}, {"model"}, errors);
  std::optional<std::vector<double>> speeds;
  const Design d = design_of(body, errors, [&] {
    if (body.contains("speeds")) speeds = errors.attempt([&] { return speeds_field(body["speeds"]); });
  });
  return cached(ctx, store::result_key("sweep", d.bike, d.model, *speeds), [&] {
    const ResultTags tags = tags_of(d);
    return result_text(sweep(linearised(d), *speeds), &tags);
  });
}

ApiReply post_band(const ApiRequest& rq, ApiContext& ctx) {
  Errors errors;
  const json body = request_object(rq.body, {"bicycle"}, {"model"}, errors);
  const Design d = design_of(body, errors);
  return cached(ctx, store::result_key("band", d.bike, d.model), [&] {
    const Band band = stability_band(linearised(d));
    std::optional<Sensitivities> sens;
    if (d.bike.parametrisation == "benchmark") sens = band_sensitivities(d.bike.params, band);
    const ResultTags tags = tags_of(d);
    return result_text(band, sens ? &*sens : nullptr, &tags);
  });
}

ApiReply post_matrices(const ApiRequest& rq, ApiContext& ctx) {
  Errors errors;
  const json body = request_object(rq.body, {"bicycle"}, {"model"}, errors);
  const Design d = design_of(body, errors);
  return cached(ctx, store::result_key("matrices", d.bike, d.model), [&] {
    const ResultTags tags = tags_of(d);
    return result_text(linearised(d), &tags);
  });
}

constexpr Route kRoutes[] = {
    {"GET", "/api/v1/health", get_health},
    {"GET", "/api/v1/openapi.json", get_openapi},
    {"GET", "/api/v1/bicycles", get_bicycles},
    {"GET", "/api/v1/bicycles/{name}", get_bicycle},
    {"POST", "/api/v1/eigenvalues", post_eigenvalues},
    {"POST", "/api/v1/sweep", post_sweep},
    {"POST", "/api/v1/band", post_band},
    {"POST", "/api/v1/matrices", post_matrices},
};

}  // namespace

std::span<const Route> api_routes() {
  static const std::vector<Route> all = [] {
    std::vector<Route> v(std::begin(kRoutes), std::end(kRoutes));
    for (const Route& r : study_routes()) v.push_back(r);
    return v;
  }();
  return all;
}

std::string_view openapi_document() {
  static const std::string doc = with_study_openapi(kOpenApiJson);
  return doc;
}

}  // namespace bikestab::server
