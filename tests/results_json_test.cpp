// The result writer (core/results_json.h, core/json_writer.h) against a second serialiser:
// the same results built as an nlohmann::json tree, field by field, and dumped by nlohmann.
// Numbers must read back to the same doubles, bit for bit, with the same types and keys.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <random>

#include "core/json_writer.h"
#include "core/presets.h"
#include "core/results_json.h"
#include "test_support.h"

namespace bikestab {
namespace {

using nlohmann::json;

// ---- The reference: nlohmann trees ----

double tidy(double x) {
  return x + 0.0;
}
json ref_matrix(const Mat2<double>& A) {
  return json::array({{A(0, 0), A(0, 1)}, {A(1, 0), A(1, 1)}});
}
json ref_optional(const std::optional<double>& x) {
  return x ? json(*x) : json(nullptr);
}
json ref_component(std::complex<double> z) {
  return {{"re", tidy(z.real())}, {"im", tidy(z.imag())}, {"amplitude", std::abs(z)}, {"phase", tidy(std::arg(z))}};
}
json ref_gradient(const std::optional<Gradient>& g) {
  if (!g) return nullptr;
  json out = json::object();
  for (std::size_t i = 0; i < Params::kCount; ++i) out[std::string(kParamNames[i])] = tidy((*g)[i]);
  return out;
}
// Every tagged result names the benchmark convention; the matrices name it with their equation.
void ref_tag(json& j) {
  j["model"] = "closed-form";
  j["parametrisation"] = "benchmark";
  if (!j.contains("convention"))
    j["convention"] = "benchmark: q = [lean phi, steer delta] as in Meijaard et al. 2007 (x forward, z down)";
}
const ResultTags kTags{"closed-form", "benchmark"};

json ref_eigen(const EigenResult& r) {
  json list = json::array();
  for (const auto& e : r.modes)
    list.push_back({{"re", e.s.real()},
                    {"im", e.s.imag()},
                    {"mode", mode_name(e.mode)},
                    {"eigenvector", {{"lean", ref_component(e.lean)}, {"steer", ref_component(e.steer)}}}});
  return {{"speed", r.speed}, {"eigenvalues", list}, {"stable", r.stable}};
}

json ref_sweep(const Sweep& s) {
  json modes = json::array();
  for (const auto& c : s.curves) {
    json re = json::array(), im = json::array();
    for (std::size_t k = 0; k < c.re.size(); ++k) {
      re.push_back(std::isfinite(c.re[k]) ? json(c.re[k]) : json(nullptr));
      im.push_back(std::isfinite(c.im[k]) ? json(c.im[k]) : json(nullptr));
    }
    modes.push_back({{"mode", mode_name(c.mode)}, {"branch", c.branch}, {"re", re}, {"im", im}});
  }
  return {{"speeds", s.speeds}, {"modes", modes}, {"stable", s.stable}};
}

json ref_band(const Band& b, const Sensitivities& s) {
  json intervals = json::array();
  for (const auto& iv : b.stable_intervals) intervals.push_back({iv.lo, ref_optional(iv.hi)});
  json crossings = json::array();
  for (const auto& c : b.crossings)
    crossings.push_back({{"speed", c.speed},
                         {"mode", mode_name(c.mode)},
                         {"becomes", c.becomes_stable ? "stable" : "unstable"},
                         {"condition", c.condition == Condition::hurwitz ? "hurwitz" : "det_K"}});
  return {{"weave_speed", ref_optional(b.weave_speed)},
          {"capsize_speed", ref_optional(b.capsize_speed)},
          {"weave_birth_speed", ref_optional(b.weave_birth_speed)},
          {"stable_intervals", intervals},
          {"description", describe(b)},
          {"crossings", crossings},
          {"sensitivities",
           {{"weave_speed", ref_gradient(s.weave_speed)},
            {"capsize_speed", ref_gradient(s.capsize_speed)},
            {"unit", "m/s per unit of each parameter (SI, radians)"}}}};
}

json ref_matrices(const Canonical& m) {
  return {{"M", ref_matrix(m.M)},
          {"C1", ref_matrix(m.C1)},
          {"K0", ref_matrix(m.K0)},
          {"K2", ref_matrix(m.K2)},
          {"g", m.g},
          {"convention",
           "benchmark: M q'' + v C1 q' + (g K0 + v^2 K2) q = f, q = [lean phi, steer delta] as in Meijaard et al. "
           "2007 "
           "(x forward, z down)"}};
}

// The text read back and dumped by nlohmann equals the reference tree dumped: the same keys,
// the same types (an integer stays an integer), every double the same bits.
void expect_same(const std::string& text, json reference, const std::string& what) {
  ref_tag(reference);
  json parsed;
  ASSERT_NO_THROW(parsed = json::parse(text)) << what << ": " << text;
  EXPECT_EQ(parsed.dump(), reference.dump()) << what;
}

// Keys of every object of the text in sorted order, as nlohmann writes them.
void expect_sorted_keys(const std::string& text) {
  // The writer's own order is visible only in the text: ordered_json keeps it.
  const auto ordered = nlohmann::ordered_json::parse(text);
  std::vector<const nlohmann::ordered_json*> todo{&ordered};
  while (!todo.empty()) {
    const auto* j = todo.back();
    todo.pop_back();
    if (j->is_object()) {
      std::string previous;
      for (const auto& [k, v] : j->items()) {
        EXPECT_LT(previous, k) << "keys out of order in " << j->dump().substr(0, 200);
        previous = k;
        todo.push_back(&v);
      }
    } else if (j->is_array()) {
      for (const auto& v : *j) todo.push_back(&v);
    }
  }
}

TEST(ResultsJson, EveryPresetAtManySpeedsMatchesTheReferenceTree) {
  for (const auto& p : presets()) {
    if (!p.bicycle.benchmark()) continue;
    const Canonical m = canonical_matrices(*p.bicycle.benchmark());
    const ModeStructure structure = mode_structure(m);
    for (double v = 0; v <= 12; v += 0.37) {
      const EigenResult r = eigen_at(m, v, &structure);
      expect_same(result_text(r, &kTags), ref_eigen(r), p.name + " eigenvalues at " + std::to_string(v));
    }
    const Sweep s = sweep(m, speed_range(0, 10, 0.25), &structure);
    expect_same(result_text(s, &kTags), ref_sweep(s), p.name + " sweep");
    const Band band = stability_band(m);
    const Sensitivities sens = band_sensitivities(*p.bicycle.benchmark(), band);
    expect_same(result_text(band, &sens, &kTags), ref_band(band, sens), p.name + " band");
    expect_same(result_text(m, &kTags), ref_matrices(m), p.name + " matrices");
    expect_sorted_keys(result_text(band, &sens, &kTags));
    expect_sorted_keys(result_text(eigen_at(m, 5.0, &structure), &kTags));
    expect_sorted_keys(result_text(s, &kTags));
    expect_sorted_keys(result_text(m, &kTags));
  }
}

TEST(ResultsJson, UntaggedTextHasNoModelKey) {
  const Canonical m = canonical_matrices(test::preset("benchmark"));
  const json j = json::parse(result_text(eigen_at(m, 5.0)));
  EXPECT_FALSE(j.contains("model"));
  EXPECT_FALSE(j.contains("parametrisation"));
  EXPECT_FALSE(j.contains("convention"));
  EXPECT_EQ(to_json(eigen_at(m, 5.0)), j);
}

// A mode that does not exist at a speed has NaN there (sweep.h): written as null.
TEST(ResultsJson, MissingCurvePointsAreNull) {
  const Canonical m = canonical_matrices(test::preset("benchmark"));
  Sweep s = sweep(m, speed_range(0, 2, 0.5));
  s.curves.front().re[1] = s.curves.front().im[1] = std::numeric_limits<double>::quiet_NaN();
  const std::string text = result_text(s, &kTags);
  expect_same(text, ref_sweep(s), "benchmark sweep 0..2 with a gap");
  EXPECT_TRUE(json::parse(text)["modes"][0]["re"][1].is_null());
}

// Numbers: every double reads back exactly, as a floating-point JSON number, in the notation
// nlohmann picks (fixed for decimal exponents -4 < n <= 15, else d.ddde+XX).
TEST(JsonWriter, NumbersReadBackExactlyInNlohmannNotation) {
  std::mt19937_64 rng(20261214);
  std::vector<double> xs = {0.0,
                            -0.0,
                            1.0,
                            -1.0,
                            5.0,
                            0.1,
                            1e-4,
                            1e-5,
                            1.5e-7,
                            1e15,
                            1e16,
                            123456789012345.0,
                            1234567890123456.0,
                            1e300,
                            5e-324,
                            2.5e-308,
                            9.81,
                            4.29238253634111,
                            -0.5,
                            1e22,
                            3.0e-5};
  for (int i = 0; i < 200000; ++i) {
    double x = std::bit_cast<double>(rng());
    if (!std::isfinite(x)) continue;
    xs.push_back(x);
    // and numbers of everyday size
    xs.push_back(std::ldexp(static_cast<double>(rng() >> 11), -53) * std::pow(10.0, static_cast<int>(rng() % 40) - 20));
  }
  for (double x : xs) {
    std::string text;
    append_json_number(text, x);
    const std::string theirs = json(x).dump();
    SCOPED_TRACE(theirs + " written as " + text);
    ASSERT_EQ(std::bit_cast<std::uint64_t>(std::strtod(text.c_str(), nullptr)), std::bit_cast<std::uint64_t>(x));
    ASSERT_TRUE(json::parse(text).is_number_float());
    ASSERT_EQ(text.find('e') == std::string::npos, theirs.find('e') == std::string::npos);
    ASSERT_EQ(text.find('.'), theirs.find('.'));
    if (const auto e = text.find('e'); e != std::string::npos) {
      ASSERT_EQ(text.substr(e), theirs.substr(theirs.find('e')));
    }
  }
  for (double x : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    std::string text;
    append_json_number(text, x);
    EXPECT_EQ(text, "null");
  }
}

TEST(JsonWriter, StringsAreEscapedAsNlohmannEscapesThem) {
  for (const std::string& s :
       {std::string("plain"), std::string("quote \" and \\ backslash"), std::string("tab\tnew\nline\r\b\f"),
        std::string("\x01\x1f control"), std::string("ünïcode stays")}) {
    std::string text;
    append_json_string(text, s);
    EXPECT_EQ(text, json(s).dump());
  }
}

TEST(JsonWriter, NestedContainersGetTheirCommas) {
  std::string out;
  JsonWriter w(out);
  w.begin_object()
      .key("a")
      .begin_array()
      .number(1)
      .begin_array()
      .end_array()
      .begin_object()
      .end_object()
      .null()
      .end_array();
  w.key("b").boolean(false).key("c").integer(-3).key("d").string("x").end_object();
  EXPECT_EQ(out, R"({"a":[1.0,[],{},null],"b":false,"c":-3,"d":"x"})");
  EXPECT_EQ(json::parse(out).dump(), out);
}

}  // namespace
}  // namespace bikestab
