// JSON forms of the engine's results, shared by the CLI and the HTTP API so that both print
// the same numbers to the last digit (doubles are written with 17 significant digits).
#pragma once

#include <nlohmann/json.hpp>

#include "core/stability.h"
#include "core/sweep.h"

namespace bikestab {

nlohmann::json to_json(const Canonical& m);
nlohmann::json to_json(const EigenResult& r);
nlohmann::json to_json(const Sweep& s);
// The band, and the sensitivities when given.
nlohmann::json to_json(const Band& b, const Sensitivities* s = nullptr);

// "self-stable from 4.2924 to 6.0243 m/s", "self-stable above 2.1 m/s", "never self-stable".
std::string describe(const Band& b);

}  // namespace bikestab
