// The routes of the HTTP API as plain functions: JSON text in, JSON text out. They parse and
// check the request, call core/ (through the result cache where results are cached) and
// serialise with core/results_json.h, so the API prints the numbers the CLI prints. Nothing
// here knows about HTTP connections; server.cpp binds these to httplib.
//
// Bad input: a route throws ValidationError (-> 422 invalid-input, each field named) or
// ProblemError (-> its own status, e.g. 400 for malformed JSON, 404 for an unknown bicycle).
#pragma once

#include <cstddef>
#include <functional>
#include <initializer_list>
#include <optional>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/limits.h"
#include "core/pipeline.h"
#include "store/result_cache.h"

namespace bikestab::server {

class StudyWorkers;  // server/study_workers.h

// The body limit of one request (core/limits.h holds them all).
inline constexpr std::size_t kMaxBodyBytes = limits::kMaxInputBytes;

struct ApiRequest {
  std::string_view body;            // empty for GET
  std::vector<std::string> params;  // path parameters, in the order of the template
};

struct ApiReply {
  int status = 200;
  std::string body;
  std::string content_type = "application/json";
  std::string cache;                                              // "hit" or "miss" for cached results, else empty
  std::vector<std::pair<std::string, std::string>> headers = {};  // more headers, e.g. Location
};

struct ApiContext {
  store::ResultCache& cache;
  StructureMemo& structures;                    // the mode structures of recent designs (core/pipeline.h)
  std::function<void(const std::string&)> log;  // one JSON line, for events such as cache failures
  StudyWorkers* studies = nullptr;              // the study routes' queue (server/studies_routes.h)
};

using RouteFn = ApiReply (*)(const ApiRequest&, ApiContext&);

struct Route {
  std::string_view method;  // "GET" or "POST"
  std::string_view path;    // OpenAPI path template, e.g. "/api/v1/bicycles/{name}"
  RouteFn handler;
};

// Every route of the API; GET /api/v1/openapi.json documents each one (tested).
std::span<const Route> api_routes();

// The OpenAPI 3 document (server/openapi.json, embedded at build time).
std::string_view openapi_document();

// A request body as a JSON object, through core's input boundary (for every route file). Unknown
// and missing fields go to `errors`, to be reported with the errors of the fields that are there;
// text that is not a JSON object throws.
nlohmann::json request_object(std::string_view body, std::initializer_list<std::string_view> required,
                              std::initializer_list<std::string_view> optional, FieldErrors& errors);
// "bicycle" and "model" of a request body into a Design; nullopt (the errors in `errors`) when the
// bicycle is absent or broken. A route reads its other fields into the same `errors`.
std::optional<Design> request_design(const nlohmann::json& body, FieldErrors& errors);

// A 200 with a JSON body.
ApiReply ok(std::string body);
// A result of the pipeline, with X-Bikestab-Cache saying how the cache served it: "hit" when
// nothing was computed, "miss" when something was (and stored); absent for results the cache
// policy does not keep (core/pipeline.h).
ApiReply answer(std::string body, const Workspace& ws);

}  // namespace bikestab::server
