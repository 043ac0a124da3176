#include "core/turns/turn_input.h"

#include <cmath>
#include <numbers>

#include "core/input.h"
#include "core/json_writer.h"
#include "core/limits.h"

namespace bikestab::turns {

namespace {

constexpr double kDeg = std::numbers::pi / 180;

std::string text(double x) {
  std::string s;
  append_shortest(s, x);
  return s;
}

// A number field; `unreadable` is set when it is there but not a number (its error is added).
std::optional<double> number(const nlohmann::json& body, const std::string& key, FieldErrors& errors,
                             bool& unreadable) {
  if (!body.contains(key)) return std::nullopt;
  auto x = read_number(body[key], key, errors);
  if (!x) unreadable = true;
  return x;
}

}  // namespace

std::optional<TurnQuery> check_turn_query(const TurnInput& in, const TurnFields& f, FieldErrors& errors) {
  bool ok = true;
  TurnQuery q;
  auto bad = [&](const std::string& field, const std::string& value, const std::string& rule) {
    errors.add(field, value, rule);
    ok = false;
  };
  if (in.speed) {
    if (!(*in.speed > 0 && *in.speed <= limits::kMaxTurnSpeed))
      bad(f.speed, text(*in.speed), "must be a speed above 0 and at most " + text(limits::kMaxTurnSpeed) + " m/s");
    q.speed = in.speed;
  }
  if (in.lean_deg) {
    if (!(std::abs(*in.lean_deg) <= limits::kMaxTurnLeanDeg))
      bad(f.lean, text(*in.lean_deg), "must be a lean of at most " + text(limits::kMaxTurnLeanDeg) + " degrees either way");
    q.lean = *in.lean_deg * kDeg;
    q.lean_deg = *in.lean_deg;
  }
  if (in.radius) {
    if (!(std::abs(*in.radius) >= limits::kMinTurnRadius) || !std::isfinite(*in.radius))
      bad(f.radius, text(*in.radius), "must be a finite radius of at least " + text(limits::kMinTurnRadius) + " m either way (positive turning right)");
    q.radius = *in.radius;
  }
  if (in.hands_free) {
    q.by = TurnBy::hands_free;
    if (!in.lean_deg)
      bad(f.lean, "missing", "a hands-free turn needs its lean");
    else if (*in.lean_deg == 0)
      bad(f.lean, "0", "a hands-free turn needs a lean other than 0 (upright running is not a turn)");
    if (in.radius) bad(f.radius, text(*in.radius), "a hands-free turn is given by its lean, not its radius");
  } else {
    if (!in.speed) bad(f.speed, "missing", "a steady turn needs its speed");
    if (in.lean_deg && in.radius)
      bad(f.radius, text(*in.radius), "give either " + f.lean + " or " + f.radius + ", not both");
    else if (!in.lean_deg && !in.radius)
      bad(f.lean, "missing", "a steady turn needs " + f.lean + " or " + f.radius);
    q.by = in.radius ? TurnBy::radius : TurnBy::lean;
  }
  if (!ok) return std::nullopt;
  return q;
}

std::optional<TurnQuery> read_turn_query(const nlohmann::json& body, FieldErrors& errors) {
  TurnInput in;
  bool unreadable = false;
  in.speed = number(body, "speed", errors, unreadable);
  in.lean_deg = number(body, "lean_deg", errors, unreadable);
  in.radius = number(body, "radius", errors, unreadable);
  if (body.contains("hands_free")) {
    if (body["hands_free"].is_boolean())
      in.hands_free = body["hands_free"].get<bool>();
    else {
      errors.add("hands_free", json_text(body["hands_free"]), "must be true or false");
      return std::nullopt;
    }
  }
  if (unreadable) return std::nullopt;
  return check_turn_query(in, TurnFields{}, errors);
}

std::optional<MapRequest> check_map_query(const MapInput& in, const MapFields& f, FieldErrors& errors) {
  MapRequest r;
  bool ok = true;
  if (in.speed_min) r.speed_min = *in.speed_min;
  if (in.speed_max) r.speed_max = *in.speed_max;
  if (in.lean_max_deg) r.lean_max = *in.lean_max_deg * kDeg;
  if (!(r.speed_min >= limits::kMinMapSpeed)) {
    errors.add(f.speed_min, text(r.speed_min), "must be at least " + text(limits::kMinMapSpeed) + " m/s");
    ok = false;
  }
  if (!(r.speed_max <= limits::kMaxMapSpeed)) {
    errors.add(f.speed_max, text(r.speed_max),
               "rectangle too large: speeds up to " + text(limits::kMaxMapSpeed) + " m/s");
    ok = false;
  } else if (!(r.speed_max > r.speed_min)) {
    errors.add(f.speed_max, text(r.speed_max), "must be above " + f.speed_min);
    ok = false;
  }
  const double lean_deg = r.lean_max / kDeg;
  if (!(lean_deg > 0)) {
    errors.add(f.lean_max, text(lean_deg), "must be above 0 degrees");
    ok = false;
  } else if (!(lean_deg <= limits::kMaxMapLeanDeg)) {
    errors.add(f.lean_max, text(lean_deg),
               "rectangle too large: leans up to " + text(limits::kMaxMapLeanDeg) + " degrees");
    ok = false;
  }
  if (!ok) return std::nullopt;
  return r;
}

std::optional<MapRequest> read_map_query(const nlohmann::json& body, FieldErrors& errors) {
  MapInput in;
  bool unreadable = false;
  in.speed_min = number(body, "speed_min", errors, unreadable);
  in.speed_max = number(body, "speed_max", errors, unreadable);
  in.lean_max_deg = number(body, "lean_max_deg", errors, unreadable);
  if (unreadable) return std::nullopt;
  return check_map_query(in, MapFields{}, errors);
}

}  // namespace bikestab::turns
