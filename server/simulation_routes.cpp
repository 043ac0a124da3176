#include "server/simulation_routes.h"

#include <nlohmann/json.hpp>

#include "core/input.h"
#include "core/pipeline.h"
#include "server/api.h"

namespace bikestab::server {

namespace {

using nlohmann::json;

ApiReply post_simulate(const ApiRequest& rq, ApiContext& ctx) {
  FieldErrors errors;
  const json body = request_object(rq.body, {"bicycle", "speed"},
                                {"model", "setting", "initial", "push", "duration", "interval", "tolerance",
                                 "roll_limit", "linear"},
                                errors);
  const auto design = request_design(body, errors);
  const auto request = read_simulation(body, "", errors);
  errors.throw_if_any();
  Workspace ws{&ctx.cache, &ctx.structures, {}};
  return ok(simulation_json(*design, *request, ws));
}

ApiReply post_accelerations(const ApiRequest& rq, ApiContext&) {
  FieldErrors errors;
  const json body = request_object(rq.body, {"bicycle", "speed"}, {"setting", "initial", "steer_torque"}, errors);
  const auto design = request_design(body, errors);
  const auto request = read_accelerations(body, "", errors);
  errors.throw_if_any();
  return ok(accelerations_json(*design, *request));
}

ApiReply post_fit(const ApiRequest& rq, ApiContext& ctx) {
  FieldErrors errors;
  const json body = request_object(rq.body, {"csv"}, {"order", "bicycle", "model"}, errors);
  std::optional<TimeSeries> ts;
  if (body.contains("csv"))
    if (auto text = read_string(body["csv"], "csv", limits::kMaxInputBytes, errors))
      ts = read_time_series_csv(*text, "csv", errors);
  int order = 4;
  if (body.contains("order"))
    if (auto k = read_integer(body["order"], "order", 1, 8, errors)) order = static_cast<int>(*k);
  const auto design = request_design(body, errors);
  errors.throw_if_any();
  Workspace ws{&ctx.cache, &ctx.structures, {}};
  return ok(fit_json(*ts, order, design ? &*design : nullptr, ws));
}

constexpr Route kSimulationRoutes[] = {
    {"POST", "/api/v1/simulate", post_simulate},
    {"POST", "/api/v1/accelerations", post_accelerations},
    {"POST", "/api/v1/fit-eigenvalues", post_fit},
};

}  // namespace

std::span<const Route> simulation_routes() {
  return kSimulationRoutes;
}

}  // namespace bikestab::server
