// JSON forms of a bicycle, shared by the CLI, the API and the studies.
//
//   {"preset": "benchmark", "overrides": {"c": 0.1}}       a preset, some parameters changed
//   {"parameters": {...26 numbers...}}                      benchmark parametrisation
//   {"parametrisation": "sevilla", "parameters": {...}}     sevilla parametrisation
// Files may also carry "name", "source", "description" and "std_dev" beside "parameters" (the
// shape of the measured-bicycle files), or be the flat object of the 26 numbers.
// Every error is a ValidationError naming the field, the value and the rule.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/parameters.h"

namespace bikestab {

struct Bike {
  std::string name;                     // preset name or file name; may be empty
  std::string parametrisation = "benchmark";
  Params params;                        // the benchmark parameters (for "benchmark")
  std::map<std::string, double> values;  // the raw numbers of another parametrisation
};

// The 26 benchmark numbers from a flat object; "lambda" is accepted for "lam".
// `prefix` is prepended to field names in errors (e.g. "parameters.").
// Does not apply the physical rules: call validate() for those.
Params parse_parameters(const nlohmann::json& obj, const std::string& prefix = "");

// Any of the forms above; benchmark bicycles are validated.
Bike bike_from_json(const nlohmann::json& j);

nlohmann::json params_to_json(const Params& p);

// A JSON value as error messages and log lines show it: compact, any invalid UTF-8 from a
// request replaced rather than thrown on.
std::string json_text(const nlohmann::json& v);

}  // namespace bikestab
