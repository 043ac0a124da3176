#include "server/api.h"

#include <array>
#include <cmath>
#include <cstring>
#include <optional>

#include "core/conversion.h"
#include "core/design_key.h"
#include "core/files/bp_bicycle.h"
#include "core/input.h"
#include "core/pipeline.h"
#include "core/presets.h"
#include "server/openapi_data.h"
#include "server/openapi_simulation_data.h"
#include "server/openapi_studies_data.h"
#include "server/problem.h"
#include "server/simulation_routes.h"
#include "server/studies_routes.h"
#include "server/turn_routes.h"

namespace bikestab::server {

namespace {

using nlohmann::json;

// ---- Reading requests ----


// "bicycle" and "model" of a request; `more` reads the route's other fields in the same pass,
// so that every broken field is reported at once.
template <class More>
Design design_of(const json& body, FieldErrors& errors, More&& more) {
  std::optional<Design> d = request_design(body, errors);
  more();
  errors.throw_if_any();
  return std::move(*d);
}

Design design_of(const json& body, FieldErrors& errors) {
  return design_of(body, errors, [] {});
}

// ---- Answers ----

Workspace workspace(ApiContext& ctx) {
  return {&ctx.cache, &ctx.structures, {}};
}

ApiReply get_health(const ApiRequest&, ApiContext&) {
  static const std::string body =
      json{{"status", "ok"}, {"engine", engine_version()}, {"schema_version", store::latest_schema_version()}}.dump();
  return ok(body);
}

ApiReply get_openapi(const ApiRequest&, ApiContext&) {
  return ok(std::string(openapi_document()));
}

ApiReply get_bicycles(const ApiRequest&, ApiContext&) {
  static const std::string body = [] {
    json list = json::array();
    for (const auto& p : presets())
      list.push_back({{"name", p.name},
                      {"description", p.description},
                      {"parametrisation", parametrisation_name(p.bicycle.parametrisation())}});
    return list.dump();
  }();
  return ok(body);
}

ApiReply get_bicycle(const ApiRequest& rq, ApiContext&) {
  const std::string& name = rq.params.at(0);
  const Preset* p = find_preset(name);
  if (!p) throw ProblemError(status_problem(404, "no bicycle named '" + name + "'; GET /api/v1/bicycles lists them"));
  return ok(json{{"name", p->name},
                 {"description", p->description},
                 {"parametrisation", parametrisation_name(p->bicycle.parametrisation())},
                 {"parameters", params_to_json(p->bicycle.params)}}
                .dump());
}

ApiReply post_eigenvalues(const ApiRequest& rq, ApiContext& ctx) {
  FieldErrors errors;
  const json body = request_object(rq.body, {"bicycle", "speed"}, {"model"}, errors);
  std::optional<double> v;
  const Design d = design_of(body, errors, [&] {
    if (body.contains("speed")) v = read_speed(body["speed"], "speed", errors);
  });
  Workspace ws = workspace(ctx);
  std::string text = eigenvalues_json(d, *v, ws);
  return answer(std::move(text), ws);
}

ApiReply post_sweep(const ApiRequest& rq, ApiContext& ctx) {
  FieldErrors errors;
  const json body = request_object(rq.body, {"bicycle", "speeds"}, {"model"}, errors);
  std::optional<std::vector<double>> speeds;
  const Design d = design_of(body, errors, [&] {
    if (body.contains("speeds")) speeds = read_speeds(body["speeds"], "speeds", errors);
  });
  Workspace ws = workspace(ctx);
  std::string text = sweep_json(d, *speeds, ws);
  return answer(std::move(text), ws);
}

ApiReply post_band(const ApiRequest& rq, ApiContext& ctx) {
  FieldErrors errors;
  const json body = request_object(rq.body, {"bicycle"}, {"model", "uncertainty"}, errors);
  std::optional<UncertaintyOptions> uncertainty;
  const Design d = design_of(body, errors, [&] {
    if (body.contains("uncertainty")) uncertainty = read_uncertainty_options(body["uncertainty"], "uncertainty", errors);
  });
  Workspace ws = workspace(ctx);
  std::string text = band_json(d, uncertainty, ws);
  return answer(std::move(text), ws);
}

ApiReply post_matrices(const ApiRequest& rq, ApiContext& ctx) {
  FieldErrors errors;
  const json body = request_object(rq.body, {"bicycle"}, {"model"}, errors);
  const Design d = design_of(body, errors);
  Workspace ws = workspace(ctx);
  std::string text = matrices_json(d, ws);
  return answer(std::move(text), ws);
}

// {"bicycle": BIKE, "to": "benchmark" | "bicycleparameters"}: the bicycle as the 26 benchmark
// parameters (JSON, itself a bicycle, with its "std_dev" when it carries them) or as a
// BicycleParameters <Name>Benchmark.txt (text/plain). The page imports BicycleParameters files
// through it.
ApiReply post_convert(const ApiRequest& rq, ApiContext&) {
  FieldErrors errors;
  const json body = request_object(rq.body, {"bicycle", "to"}, {}, errors);
  std::optional<Bicycle> bike;
  if (body.contains("bicycle")) bike = read_bicycle(body["bicycle"], "bicycle", errors);
  const bool text = body.contains("to") && body["to"] == "bicycleparameters";
  if (body.contains("to") && !text && body["to"] != "benchmark")
    errors.add("to", json_text(body["to"]), "must be \"benchmark\" or \"bicycleparameters\"");
  errors.throw_if_any();
  const Conversion c = convert_to_benchmark(*bike);
  const Params* std = bike->benchmark() && bike->uncertainty ? &bike->uncertainty->std : nullptr;
  if (text) {
    ApiReply r = ok(files::write_benchmark_txt(c.params, std));
    r.content_type = "text/plain; charset=utf-8";
    return r;
  }
  json out = to_json(c);
  if (std) out["std_dev"] = params_to_json(*std);
  return ok(out.dump());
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
    {"POST", "/api/v1/convert", post_convert},
};

}  // namespace

std::optional<Design> request_design(const nlohmann::json& body, FieldErrors& errors) {
  std::optional<Bicycle> bicycle;
  std::optional<Model> model;
  if (body.contains("bicycle")) bicycle = read_bicycle(body["bicycle"], "bicycle", errors);
  if (body.contains("model")) model = read_model(body["model"], "model", errors);
  if (!bicycle) return std::nullopt;
  return make_design(std::move(*bicycle), model);
}

ApiReply ok(std::string body) {
  return {200, std::move(body), "application/json", {}};
}

ApiReply answer(std::string body, const Workspace& ws) {
  ApiReply r = ok(std::move(body));
  if (ws.counts.misses > 0)
    r.cache = "miss";
  else if (ws.counts.hits > 0)
    r.cache = "hit";
  return r;
}

// The body as a JSON object, through core's input boundary. Unknown and missing fields go to
// `errors`, to be reported with the errors of the fields that are there.
json request_object(std::string_view body, std::initializer_list<std::string_view> required,
                    std::initializer_list<std::string_view> optional, FieldErrors& errors) {
  json j = parse_json_text(body, limits::kMaxJsonDepth);
  if (!j.is_object()) throw ValidationError({{"body", json_text(j), "must be a JSON object"}});
  read_object(j, "", required, optional, errors);
  return j;
}

std::span<const Route> api_routes() {
  static const std::vector<Route> all = [] {
    std::vector<Route> v(std::begin(kRoutes), std::end(kRoutes));
    for (const Route& r : study_routes()) v.push_back(r);
    for (const Route& r : turn_routes()) v.push_back(r);
    for (const Route& r : simulation_routes()) v.push_back(r);
    return v;
  }();
  return all;
}

// server/openapi.json with the paths and schemas of the other parts (studies, simulation),
// nothing else of theirs.
std::string_view openapi_document() {
  static const std::string doc = [] {
    nlohmann::json d = nlohmann::json::parse(kOpenApiJson);
    for (const std::string_view part : {std::string_view(kStudiesOpenApiJson), std::string_view(kSimulationOpenApiJson)}) {
      const nlohmann::json add = nlohmann::json::parse(part);
      for (const auto& [path, ops] : add.at("paths").items()) d["paths"][path] = ops;
      for (const auto& [name, schema] : add.at("components").at("schemas").items())
        d["components"]["schemas"][name] = schema;
    }
    return d.dump(2);
  }();
  return doc;
}

}  // namespace bikestab::server
