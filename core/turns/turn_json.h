// JSON forms of steady turns and of the map (docs/API.md, "Steady turns"), in the benchmark
// convention: lean, steer in rad (with lean_deg), torque in N m, radii in m, rates in rad/s.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

#include "core/turns/map.h"
#include "core/turns/turn.h"

namespace bikestab::turns {

nlohmann::json to_json(const Turn& t);
nlohmann::json to_json(const TurnMap& m);

}  // namespace bikestab::turns
