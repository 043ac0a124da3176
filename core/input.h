// The input boundary: every front end (CLI files and flags, API bodies, study specs) reads user
// input through these functions, so the same input gets the same rule and the same message
// wherever it comes from.
//
// A reader takes the JSON value and its field path as the user wrote it ("bicycle" in an API
// body, "base" in a study spec, "" for the root of a CLI file, whose errors the CLI prefixes
// with the file name), builds the paths of the fields below while reading
// ("bicycle.overrides.zB", "speeds[3]") and adds every broken rule to a FieldErrors, returning
// nullopt for a value it could not read. Nothing downstream re-validates.
//
// The JSON forms of a bicycle:
//   "benchmark"                                          a preset name (CLI --bike only)
//   {"preset": "benchmark", "overrides": {"c": 0.1}}     a preset, some parameters changed
//   {"parameters": {...26 numbers...}}                   benchmark parametrisation
//   {"parametrisation": "sevilla", "parameters": {...}}  sevilla parametrisation (25 numbers)
//   {"w": 1.02, "c": 0.08, ...}                           the 26 benchmark numbers alone
// Files may also carry "name", "source", "description", "std_dev" and "corrections" beside
// "parameters" (the shape of the measured-bicycle files). The physical rules of the parametrisation are applied;
// a rule's field is named where the user gave the value: "<path>.parameters.zB" for a bicycle
// spelt out, "<path>.overrides.zB" for a preset (also for a parameter the preset supplied,
// since an override is where it would be changed).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/design.h"
#include "core/limits.h"

namespace bikestab {

// Text that is not JSON at all (a syntax error, nesting beyond limits::kMaxJsonDepth, a key
// given twice): the API answers 400, the CLI exit 3. `field` is where the parser stopped ("" at
// the top level).
class MalformedInput : public std::runtime_error {
 public:
  MalformedInput(std::string field, const std::string& detail) : std::runtime_error(detail), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

// JSON text to a value. Numbers that overflow a double (1e400) and the non-JSON literals NaN
// and Infinity are ValidationErrors on their field; other syntax errors, nesting deeper than
// `max_depth` and duplicate keys are MalformedInput.
nlohmann::json parse_json_text(std::string_view text, int max_depth = limits::kMaxJsonDepth);

// A JSON value as error messages and log lines show it: compact, invalid UTF-8 replaced.
std::string json_text(const nlohmann::json& v);

// "a" + "b" -> "a.b"; "" + "b" -> "b". index("speeds", 3) -> "speeds[3]".
std::string field_path(std::string_view path, std::string_view key);
std::string field_index(std::string_view path, std::size_t i);

// ---- Generic readers ----

// An object whose keys are among `required` and `optional`; every unknown key and every missing
// required one is an error. False (with an error) when `j` is not an object. `what` names the
// object in its own error when `path` is empty.
bool read_object(const nlohmann::json& j, const std::string& path, std::initializer_list<std::string_view> required,
                 std::initializer_list<std::string_view> optional, FieldErrors& errors, std::string_view what = "body");
// A finite number.
std::optional<double> read_number(const nlohmann::json& v, const std::string& path, FieldErrors& errors);
// A whole number in [lo, hi].
std::optional<std::int64_t> read_integer(const nlohmann::json& v, const std::string& path, std::int64_t lo,
                                         std::int64_t hi, FieldErrors& errors);
// A string of at most `max_length` bytes.
std::optional<std::string> read_string(const nlohmann::json& v, const std::string& path, std::size_t max_length,
                                       FieldErrors& errors);

// ---- The design ----

std::optional<Bicycle> read_bicycle(const nlohmann::json& j, const std::string& path, FieldErrors& errors);
// read_bicycle, throwing one ValidationError with every broken rule (for callers that take
// exceptions: tests, the Python module).
Bicycle parse_bicycle(const nlohmann::json& j, const std::string& path = "");
// A preset by name: nullopt (and an error on `path`) when there is none.
std::optional<Bicycle> read_preset_name(const std::string& name, const std::string& path, FieldErrors& errors);
// "closed-form" or "multibody".
std::optional<Model> read_model(const nlohmann::json& v, const std::string& path, FieldErrors& errors);
std::optional<Model> read_model_name(const std::string& name, const std::string& path, FieldErrors& errors);
// The design of a bicycle and an optional model (the bicycle's default model when absent).
Design make_design(Bicycle bicycle, std::optional<Model> model);

// The benchmark parameters as JSON, in the order of kParamNames; the sevilla ones likewise.
nlohmann::json params_to_json(const Params& p);
nlohmann::json params_to_json(const BicycleParams& p);

// ---- Speeds ----

// 0 <= v <= limits::kMaxSpeed, finite; false (and the error) otherwise.
bool check_speed(double v, const std::string& path, FieldErrors& errors);
std::optional<double> read_speed(const nlohmann::json& v, const std::string& path, FieldErrors& errors);

// The fields of a speed grid as the front end names them ("speeds.from", or "--from").
struct GridFields {
  std::string from, to, step;
};
// from, from + step, ..., up to `to` (within 1e-9 of a step), at most limits::kMaxSweepSpeeds;
// counted before anything is allocated.
std::optional<std::vector<double>> speed_grid(double from, double to, double step, const GridFields& fields,
                                              FieldErrors& errors);
// The speeds of a sweep: a list of speeds, or {"from": a, "to": b, "step": s}.
std::optional<std::vector<double>> read_speeds(const nlohmann::json& v, const std::string& path, FieldErrors& errors);

}  // namespace bikestab
