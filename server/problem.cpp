#include "server/problem.h"

#include <nlohmann/json.hpp>

#include "core/error_report.h"
#include "core/input.h"

namespace bikestab::server {

namespace {

struct StatusInfo {
  int status;
  const char* type;
  const char* title;
};

constexpr StatusInfo kStatuses[] = {
    {400, "bad-request", "Bad request"},
    {404, "not-found", "Not found"},
    {405, "method-not-allowed", "Method not allowed"},
    {408, "request-timeout", "Request timeout"},
    {413, "payload-too-large", "Request body too large"},
    {431, "headers-too-large", "Request headers too large"},
    {414, "uri-too-long", "Request URI too long"},
    {415, "unsupported-media-type", "Unsupported media type"},
    {416, "range-not-satisfiable", "Range not satisfiable"},
    {422, "invalid-input", "Invalid input"},
    {500, "internal-error", "Internal server error"},
    {503, "unavailable", "Service unavailable"},
};

}  // namespace

Problem invalid_input(const ValidationError& e) {
  return {422, "invalid-input", "Invalid input", errors_detail(e.errors()), e.errors()};
}

Problem status_problem(int status, std::string detail) {
  for (const auto& s : kStatuses)
    if (s.status == status) return {status, s.type, s.title, std::move(detail), {}};
  return {status,
          status >= 500 ? "internal-error" : "bad-request",
          "HTTP " + std::to_string(status),
          std::move(detail),
          {}};
}

std::string problem_body(const Problem& p, const std::string& instance) {
  nlohmann::json j = {{"type", "/problems/" + p.type},
                      {"title", p.title},
                      {"status", p.status},
                      {"detail", p.detail},
                      {"instance", instance}};
  if (!p.errors.empty()) j["errors"] = errors_json(p.errors);
  // replace: a field name or value may hold invalid UTF-8 from the request.
  return json_text(j);
}

}  // namespace bikestab::server
