// The simulation routes of the API (docs/SIMULATION.md): plain functions like those of
// server/api.h, listed by api_routes(); their part of the OpenAPI document is
// server/simulation_openapi.json (merged by openapi_document(), server/api.h).
//
//   POST /api/v1/simulate          nonlinear simulation beside the linear response
//   POST /api/v1/accelerations     the accelerations at one state
//   POST /api/v1/fit-eigenvalues   eigenvalues fitted to a CSV time series, 95 % intervals
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "server/api.h"

namespace bikestab::server {

std::span<const Route> simulation_routes();

}  // namespace bikestab::server
