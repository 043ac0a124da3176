// The simulation routes of the API (docs/SIMULATION.md): plain functions like those of
// server/api.h, listed by api_routes(), and their part of the OpenAPI document
// (server/simulation_openapi.json).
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

// `base` with the simulation paths and schemas added.
std::string with_simulation_openapi(std::string_view base);

}  // namespace bikestab::server
