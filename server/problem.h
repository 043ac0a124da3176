// Errors of the HTTP API as problem documents (RFC 9457, application/problem+json):
//   {"type": "/problems/invalid-input", "title": "...", "status": 422, "detail": "...",
//    "instance": "/api/v1/band", "errors": [{"field", "value", "message"}]}
// docs/API.md lists every type.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "core/parameters.h"

namespace bikestab::server {

struct Problem {
  int status;
  std::string type;                // slug under /problems/, e.g. "invalid-input"
  std::string title;               // short, the same for every problem of this type
  std::string detail;              // this occurrence, in words
  std::vector<FieldError> errors;  // for validation failures
};

// A problem raised by a route; the router turns it into the response.
struct ProblemError : std::runtime_error {
  explicit ProblemError(Problem p) : std::runtime_error(p.detail), problem(std::move(p)) {}
  Problem problem;
};

// 422 invalid-input, one entry per broken rule.
Problem invalid_input(const ValidationError& e);

// The problem for a bare HTTP status (404, 413, ...) with a detail of our own.
Problem status_problem(int status, std::string detail);

// The JSON text of the document; `instance` is the request path. Field values longer than a
// few hundred characters are cut, so an error never echoes a whole oversized body.
std::string problem_body(const Problem& p, const std::string& instance);

}  // namespace bikestab::server
