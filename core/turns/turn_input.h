// The input boundary of steady turns (core/input.h style): the fields of a turn request and of
// a map request, each broken rule on its field. The API reads them from the body ("speed",
// "lean_deg", "radius", "hands_free"; "speed_min", "speed_max", "lean_max_deg"); the CLI from
// its flags, with the flags' names as the fields.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/parameters.h"
#include "core/turns/map.h"

namespace bikestab::turns {

enum class TurnBy { lean, radius, hands_free };

struct TurnQuery {
  TurnBy by = TurnBy::lean;
  std::optional<double> speed;  // m/s; for hands-free turns only a starting guess
  double lean = 0;              // rad (lean and hands-free)
  double lean_deg = 0;          // the same as given, degrees (for messages)
  double radius = 0;            // m, signed (positive turning right)
};

struct TurnInput {
  std::optional<double> speed, lean_deg, radius;
  bool hands_free = false;
};
struct TurnFields {
  std::string speed = "speed", lean = "lean_deg", radius = "radius", hands_free = "hands_free";
};
// Rules: a speed (0 < v <= limits::kMaxTurnSpeed) and exactly one of lean (|lean| <=
// limits::kMaxTurnLeanDeg, degrees) and radius (|R| >= limits::kMinTurnRadius); hands-free: a
// lean (not zero), no radius, a speed optional (the guess of the branch).
std::optional<TurnQuery> check_turn_query(const TurnInput& in, const TurnFields& f, FieldErrors& errors);
// The same from the fields of a JSON body (other fields are the caller's to check).
std::optional<TurnQuery> read_turn_query(const nlohmann::json& body, FieldErrors& errors);

struct MapInput {
  std::optional<double> speed_min, speed_max, lean_max_deg;
};
struct MapFields {
  std::string speed_min = "speed_min", speed_max = "speed_max", lean_max = "lean_max_deg";
};
// Defaults 0.5 to 10 m/s, leans to 20 degrees; the rectangle within limits::kMinMapSpeed,
// kMaxMapSpeed and kMaxMapLeanDeg ("rectangle too large" names the field that exceeds).
std::optional<MapRequest> check_map_query(const MapInput& in, const MapFields& f, FieldErrors& errors);
std::optional<MapRequest> read_map_query(const nlohmann::json& body, FieldErrors& errors);

}  // namespace bikestab::turns
