#include "core/results_json.h"

#include "core/band_uncertainty.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/json_writer.h"

namespace bikestab {

namespace {

// Whatever the parametrisation of the input, results are in the benchmark convention.
constexpr std::string_view kMatricesConvention =
    "benchmark: M q'' + v C1 q' + (g K0 + v^2 K2) q = f, q = [lean phi, steer delta] as in Meijaard et al. 2007 "
    "(x forward, z down)";
constexpr std::string_view kConvention =
    "benchmark: q = [lean phi, steer delta] as in Meijaard et al. 2007 (x forward, z down)";

// x + 0.0 turns a negative zero into +0, which reads better and compares equal.
double tidy(double x) {
  return x + 0.0;
}

void matrix(JsonWriter& w, std::string_view name, const Mat2<double>& A) {
  w.key(name).begin_array();
  for (int i = 0; i < 2; ++i) w.begin_array().number(A(i, 0)).number(A(i, 1)).end_array();
  w.end_array();
}

void optional(JsonWriter& w, std::string_view name, const std::optional<double>& x) {
  w.key(name);
  if (x)
    w.number(*x);
  else
    w.null();
}

// Keys in sorted order: "model" and "parametrisation" go where they sort among a result's own.
void tag_model(JsonWriter& w, const ResultTags* tags) {
  if (tags) w.key("model").string(tags->model);
}
void tag_parametrisation(JsonWriter& w, const ResultTags* tags) {
  if (tags) w.key("parametrisation").string(tags->parametrisation);
}
void tag_convention(JsonWriter& w, const ResultTags* tags) {
  if (tags) w.key("convention").string(kConvention);
}

void component(JsonWriter& w, std::string_view name, std::complex<double> z) {
  w.key(name).begin_object();
  w.key("amplitude").number(std::abs(z));
  w.key("im").number(tidy(z.imag()));
  w.key("phase").number(tidy(std::arg(z)));
  w.key("re").number(tidy(z.real()));
  w.end_object();
}

// Parameter names in sorted order (as the keys of an object are written).
const std::array<std::size_t, Params::kCount>& sorted_params() {
  static const auto order = [] {
    std::array<std::size_t, Params::kCount> o{};
    for (std::size_t i = 0; i < o.size(); ++i) o[i] = i;
    std::sort(o.begin(), o.end(), [](std::size_t a, std::size_t b) { return kParamNames[a] < kParamNames[b]; });
    return o;
  }();
  return order;
}

void gradient(JsonWriter& w, std::string_view name, const std::optional<Gradient>& g) {
  w.key(name);
  if (!g) {
    w.null();
    return;
  }
  w.begin_object();
  for (const std::size_t i : sorted_params()) w.key(kParamNames[i]).number(tidy((*g)[i]));
  w.end_object();
}

std::string fixed4(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4f", x);
  return buf;
}

}  // namespace

std::string result_text(const Canonical& m, const ResultTags* tags) {
  std::string out;
  out.reserve(512);
  JsonWriter w(out);
  w.begin_object();  // upper case sorts first
  matrix(w, "C1", m.C1);
  matrix(w, "K0", m.K0);
  matrix(w, "K2", m.K2);
  matrix(w, "M", m.M);
  w.key("convention").string(kMatricesConvention);
  w.key("g").number(m.g);
  tag_model(w, tags);
  tag_parametrisation(w, tags);
  w.end_object();
  return out;
}

std::string result_text(const EigenResult& r, const ResultTags* tags) {
  std::string out;
  out.reserve(1536);
  JsonWriter w(out);
  w.begin_object();
  tag_convention(w, tags);
  w.key("eigenvalues").begin_array();
  for (const auto& e : r.modes) {
    w.begin_object();
    w.key("eigenvector").begin_object();
    component(w, "lean", e.lean);
    component(w, "steer", e.steer);
    w.end_object();
    w.key("im").number(e.s.imag());
    w.key("mode").string(mode_name(e.mode));
    w.key("re").number(e.s.real());
    w.end_object();
  }
  w.end_array();
  tag_model(w, tags);
  tag_parametrisation(w, tags);
  w.key("speed").number(r.speed);
  w.key("stable").boolean(r.stable);
  w.end_object();
  return out;
}

std::string result_text(const Sweep& s, const ResultTags* tags) {
  std::string out;
  out.reserve(64 + 24 * s.speeds.size() * (1 + 2 * s.curves.size()));
  JsonWriter w(out);
  w.begin_object();
  tag_convention(w, tags);
  tag_model(w, tags);
  w.key("modes").begin_array();
  for (const auto& c : s.curves) {
    w.begin_object().key("branch").integer(c.branch);
    w.key("im").begin_array();
    for (const double x : c.im) w.number(x);  // null where the curve does not exist
    w.end_array().key("mode").string(mode_name(c.mode));
    w.key("re").begin_array();
    for (const double x : c.re) w.number(x);
    w.end_array().end_object();
  }
  w.end_array();
  tag_parametrisation(w, tags);
  w.key("speeds").begin_array();
  for (const double v : s.speeds) w.number(v);
  w.end_array().key("stable").begin_array();
  for (const bool b : s.stable) w.boolean(b);
  w.end_array().end_object();
  return out;
}

std::string result_text(const Band& b, const Sensitivities* s, const ResultTags* tags, const BandUncertainty* u) {
  std::string out;
  out.reserve(s ? 2048 : 512);
  JsonWriter w(out);
  w.begin_object();
  optional(w, "capsize_speed", b.capsize_speed);
  tag_convention(w, tags);
  w.key("crossings").begin_array();
  for (const auto& c : b.crossings) {
    w.begin_object();
    w.key("becomes").string(c.becomes_stable ? "stable" : "unstable");
    w.key("condition").string(c.condition == Condition::hurwitz ? "hurwitz" : "det_K");
    w.key("mode").string(mode_name(c.mode));
    w.key("speed").number(c.speed);
    w.end_object();
  }
  w.end_array();
  w.key("description").string(describe(b));
  tag_model(w, tags);
  tag_parametrisation(w, tags);
  if (s) {
    w.key("sensitivities").begin_object();
    gradient(w, "capsize_speed", s->capsize_speed);
    w.key("unit").string("m/s per unit of each parameter (SI, radians)");
    gradient(w, "weave_speed", s->weave_speed);
    w.end_object();
  }
  w.key("stable_intervals").begin_array();
  for (const auto& iv : b.stable_intervals) {
    w.begin_array().number(iv.lo);
    if (iv.hi)
      w.number(*iv.hi);
    else
      w.null();
    w.end_array();
  }
  w.end_array();
  if (u) {
    w.key("uncertainty");
    write_json(w, *u);
  }
  optional(w, "weave_birth_speed", b.weave_birth_speed);
  optional(w, "weave_speed", b.weave_speed);
  w.end_object();
  return out;
}

nlohmann::json to_json(const Canonical& m) {
  return nlohmann::json::parse(result_text(m));
}
nlohmann::json to_json(const EigenResult& r) {
  return nlohmann::json::parse(result_text(r));
}
nlohmann::json to_json(const Sweep& s) {
  return nlohmann::json::parse(result_text(s));
}
nlohmann::json to_json(const Band& b, const Sensitivities* s) {
  return nlohmann::json::parse(result_text(b, s));
}

std::string describe(const Band& b) {
  if (b.stable_intervals.empty()) return "never self-stable";
  std::string out = "self-stable ";
  for (std::size_t i = 0; i < b.stable_intervals.size(); ++i) {
    const auto& iv = b.stable_intervals[i];
    if (i > 0) out += " and ";
    if (iv.hi)
      out += "from " + fixed4(iv.lo) + " to " + fixed4(*iv.hi) + " m/s";
    else
      out += "above " + fixed4(iv.lo) + " m/s (no upper limit)";
  }
  return out;
}

}  // namespace bikestab
