// The studies routes of the API (docs/STUDIES.md): plain functions like those of server/api.h,
// listed by api_routes(); their part of the OpenAPI document is server/studies_openapi.json
// (merged by openapi_document(), server/api.h).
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

}  // namespace bikestab::server
