#include "core/results_json.h"

#include <cmath>
#include <cstdio>

namespace bikestab {

namespace {

using nlohmann::json;

json matrix(const Mat2<double>& A) { return json::array({{A(0, 0), A(0, 1)}, {A(1, 0), A(1, 1)}}); }

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

template <class T>
json optional(const std::optional<T>& x) {
  return x ? json(*x) : json(nullptr);
}

// x + 0.0 turns a negative zero into +0, which reads better and compares equal.
double tidy(double x) { return x + 0.0; }

json component(std::complex<double> z) {
  return {{"re", tidy(z.real())}, {"im", tidy(z.imag())}, {"amplitude", std::abs(z)}, {"phase", tidy(std::arg(z))}};
}

json gradient(const Gradient& g) {
  json out = json::object();
  for (std::size_t i = 0; i < Params::kCount; ++i) out[std::string(kParamNames[i])] = tidy(g[i]);
  return out;
}

std::string fixed4(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4f", x);
  return buf;
}

}  // namespace

json to_json(const Canonical& m) {
  return {{"M", matrix(m.M)},
          {"C1", matrix(m.C1)},
          {"K0", matrix(m.K0)},
          {"K2", matrix(m.K2)},
          {"g", m.g},
          {"convention",
           "M q'' + v C1 q' + (g K0 + v^2 K2) q = f, q = [lean phi, steer delta] as in Meijaard et al. 2007 "
           "(x forward, z down)"}};
}

json to_json(const EigenResult& r) {
  json list = json::array();
  for (const auto& e : r.modes)
    list.push_back({{"re", e.s.real()},
                    {"im", e.s.imag()},
                    {"mode", mode_name(e.mode)},
                    {"eigenvector", {{"lean", component(e.lean)}, {"steer", component(e.steer)}}}});
  return {{"speed", r.speed}, {"eigenvalues", list}, {"stable", r.stable}};
}

json to_json(const Sweep& s) {
  json modes = json::array();
  for (const auto& c : s.curves) {
    json re = json::array(), im = json::array();
    for (std::size_t k = 0; k < c.re.size(); ++k) {
      re.push_back(number_or_null(c.re[k]));
      im.push_back(number_or_null(c.im[k]));
    }
    modes.push_back({{"mode", mode_name(c.mode)}, {"branch", c.branch}, {"re", re}, {"im", im}});
  }
  return {{"speeds", s.speeds}, {"modes", modes}, {"stable", s.stable}};
}

json to_json(const Band& b, const Sensitivities* s) {
  json intervals = json::array();
  for (const auto& iv : b.stable_intervals) intervals.push_back({iv.lo, optional(iv.hi)});
  json crossings = json::array();
  for (const auto& c : b.crossings)
    crossings.push_back({{"speed", c.speed},
                         {"mode", mode_name(c.mode)},
                         {"becomes", c.becomes_stable ? "stable" : "unstable"},
                         {"condition", c.condition == Condition::hurwitz ? "hurwitz" : "det_K"}});
  json out = {{"weave_speed", optional(b.weave_speed)},
              {"capsize_speed", optional(b.capsize_speed)},
              {"weave_birth_speed", optional(b.weave_birth_speed)},
              {"stable_intervals", intervals},
              {"description", describe(b)},
              {"crossings", crossings}};
  if (s) {
    out["sensitivities"] = {
        {"weave_speed", s->weave_speed ? gradient(*s->weave_speed) : json(nullptr)},
        {"capsize_speed", s->capsize_speed ? gradient(*s->capsize_speed) : json(nullptr)},
        {"unit", "m/s per unit of each parameter (SI, radians)"}};
  }
  return out;
}

std::string describe(const Band& b) {
  if (b.stable_intervals.empty()) return "never self-stable";
  std::string out = "self-stable ";
  for (std::size_t i = 0; i < b.stable_intervals.size(); ++i) {
    const auto& iv = b.stable_intervals[i];
    if (i > 0) out += " and ";
    if (iv.hi) out += "from " + fixed4(iv.lo) + " to " + fixed4(*iv.hi) + " m/s";
    else out += "above " + fixed4(iv.lo) + " m/s (no upper limit)";
  }
  return out;
}

}  // namespace bikestab
