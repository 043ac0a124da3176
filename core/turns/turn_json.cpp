#include "core/turns/turn_json.h"

#include <cmath>
#include <numbers>

namespace bikestab::turns {

namespace {

using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180;

json finite(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json eigen_json(const TurnEigen& e) {
  json values = json::array();
  for (const auto& v : e.values) values.push_back({{"re", v.s.real()}, {"im", v.s.imag()}, {"mode", v.mode}});
  return {{"stable", e.stable}, {"eigenvalues", values}};
}

json points(const std::vector<MapPoint>& ps) {
  json out = json::array();
  for (const MapPoint& p : ps) out.push_back({p.speed, p.lean / kDeg});
  return out;
}

}  // namespace

json to_json(const Turn& t) {
  json free = eigen_json(t.free_rolling);
  free["structural_zero"] = t.structural_zero;
  return {{"speed", t.speed},
          {"lean", t.lean},
          {"lean_deg", t.lean / kDeg},
          {"steer", t.steer},
          {"pitch", t.pitch},
          {"steer_torque", t.steer_torque},
          {"rear_rate", t.spin},
          {"front_rate", t.front_spin},
          {"yaw_rate", t.yaw_rate},
          {"radius", finite(t.radius)},
          {"front_radius", finite(t.front_radius)},
          {"rear_centre_radius", finite(t.rear_centre_radius)},
          {"lateral_acceleration_g", finite(t.lateral_acceleration)},
          {"stable", t.free_rolling.stable},
          {"free_rolling", free},
          {"held_rate", eigen_json(t.held_rate)},
          {"top_view",
           {{"rear_contact", {0.0, 0.0}},
            {"front_contact", {t.front_contact[0], t.front_contact[1]}},
            {"centre", {finite(t.centre[0]), finite(t.centre[1])}}}}};
}

json to_json(const TurnMap& m) {
  json j = {{"rectangle",
             {{"speed_min", m.request.speed_min},
              {"speed_max", m.request.speed_max},
              {"lean_max_deg", m.request.lean_max / kDeg}}},
            {"upright_band",
             {{"weave_speed", m.weave_speed ? json(*m.weave_speed) : json(nullptr)},
              {"capsize_speed", m.capsize_speed ? json(*m.capsize_speed) : json(nullptr)}}},
            {"point_order", {"speed", "lean_deg"}},
            {"hopf", points(m.hopf)},
            {"fold", points(m.fold)},
            {"hands_free", points(m.hands_free)},
            {"bogdanov_takens", m.bogdanov_takens ? to_json(*m.bogdanov_takens) : json(nullptr)},
            {"evaluations", m.evaluations}};
  j["largest_stable_lean"] = m.largest_stable_lean
                                 ? json{{"lean_deg", m.largest_stable_lean->value / kDeg}, {"speed", m.largest_stable_lean->speed}}
                                 : json(nullptr);
  j["largest_lateral_acceleration"] =
      m.largest_lateral_acceleration ? json{{"g", m.largest_lateral_acceleration->value},
                                            {"speed", m.largest_lateral_acceleration->speed},
                                            {"lean_deg", m.largest_lateral_acceleration->lean / kDeg}}
                                     : json(nullptr);
  return j;
}

}  // namespace bikestab::turns
