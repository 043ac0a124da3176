// The studies routes of the API (docs/STUDIES.md): plain functions like those of server/api.h,
// listed by api_routes(), and their part of the OpenAPI document (server/studies_openapi.json).
//
//   POST   /api/v1/studies              202 + Location; 422 invalid spec; 429 too many queued
//   GET    /api/v1/studies              the studies, newest first
//   GET    /api/v1/studies/{id}         status, progress, best so far
//   GET    /api/v1/studies/{id}/result  the result; 409 while it runs
//   DELETE /api/v1/studies/{id}         cancel; 409 when it has already ended
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "server/api.h"

namespace bikestab::server {

std::span<const Route> study_routes();

// `base` (server/openapi.json) with the studies' paths and schemas added.
std::string with_study_openapi(std::string_view base);

}  // namespace bikestab::server
