#include "server/turn_routes.h"

#include <vector>

#include "core/input.h"
#include "core/pipeline.h"
#include "core/turns/turn_input.h"

namespace bikestab::server {

namespace {

using nlohmann::json;

// The body through core's input boundary, as api.cpp reads it: an object with the route's
// fields, "bicycle" and "model" read into a Design, every broken field reported together.
template <class More>
Design turn_design(std::string_view text, std::initializer_list<std::string_view> required,
                   std::initializer_list<std::string_view> optional, More&& more) {
  FieldErrors errors;
  const json body = request_object(text, required, optional, errors);
  std::optional<Design> d = request_design(body, errors);
  more(body, errors);
  errors.throw_if_any();
  return std::move(*d);
}

ApiReply post_turn(const ApiRequest& rq, ApiContext& ctx) {
  std::optional<turns::TurnQuery> q;
  const Design d = turn_design(rq.body, {"bicycle"}, {"model", "speed", "lean_deg", "radius", "hands_free"},
                               [&](const json& body, FieldErrors& errors) { q = turns::read_turn_query(body, errors); });
  Workspace ws{&ctx.cache, &ctx.structures, {}};
  std::string text = turn_json(d, *q, ws);
  return answer(std::move(text), ws);
}

ApiReply post_turn_map(const ApiRequest& rq, ApiContext& ctx) {
  std::optional<turns::MapRequest> r;
  const Design d = turn_design(rq.body, {"bicycle"}, {"model", "speed_min", "speed_max", "lean_max_deg"},
                               [&](const json& body, FieldErrors& errors) { r = turns::read_map_query(body, errors); });
  Workspace ws{&ctx.cache, &ctx.structures, {}};
  std::string text = turn_map_json(d, *r, ws);
  return answer(std::move(text), ws);
}

constexpr Route kTurnRoutes[] = {
    {"POST", "/api/v1/turn", post_turn},
    {"POST", "/api/v1/turn-map", post_turn_map},
};

}  // namespace

std::span<const Route> turn_routes() {
  return kTurnRoutes;
}

}  // namespace bikestab::server
