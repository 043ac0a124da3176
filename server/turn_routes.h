// The steady-turn routes (docs/API.md, "Steady turns"): POST /api/v1/turn (one turn, not
// cached) and POST /api/v1/turn-map (the map, cached: ~0.3 s of work). Registered by api.cpp.
#pragma once

#include <span>

#include "server/api.h"

namespace bikestab::server {

std::span<const Route> turn_routes();

}  // namespace bikestab::server
