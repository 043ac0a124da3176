#include "core/bike_json.h"

#include <cmath>
#include <set>

#include "core/multibody/sevilla.h"
#include "core/presets.h"

namespace bikestab {

namespace {

using nlohmann::json;


[[noreturn]] void fail(std::string field, std::string value, std::string message) {
  throw ValidationError({{std::move(field), std::move(value), std::move(message)}});
}

double number(const json& v, const std::string& field, std::vector<FieldError>& errors) {
  if (!v.is_number()) {
    errors.push_back({field, json_text(v), "must be a number"});
    return 0;
  }
  const double x = v.get<double>();
  if (!std::isfinite(x)) errors.push_back({field, json_text(v), "must be a finite number"});
  return x;
}

void require_object(const json& j, const std::string& field) {
  if (!j.is_object()) fail(field.empty() ? "bicycle" : field, json_text(j), "must be a JSON object");
}

void allow_only(const json& j, const std::set<std::string>& keys, const std::string& prefix) {
  for (const auto& [k, v] : j.items())
    if (!keys.count(k)) fail(prefix + k, json_text(v), "unknown field");
}

}  // namespace

Params parse_parameters(const json& obj, const std::string& prefix) {
  require_object(obj, prefix.empty() ? "parameters" : prefix.substr(0, prefix.size() - 1));
  Params p;
  std::vector<FieldError> errors;
  std::array<bool, Params::kCount> seen{};
  for (const auto& [key, value] : obj.items()) {
    const auto idx = param_index(key);
    if (!idx) {
      errors.push_back({prefix + key, json_text(value), "unknown field (expected one of the 26 benchmark parameters)"});
      continue;
    }
    if (seen[*idx]) {
      errors.push_back({prefix + key, json_text(value), "given twice (lam and lambda are the same parameter)"});
      continue;
    }
    seen[*idx] = true;
    p[*idx] = number(value, prefix + key, errors);
  }
  for (std::size_t i = 0; i < Params::kCount; ++i)
    if (!seen[i]) errors.push_back({prefix + std::string(kParamNames[i]), "missing", "required field"});
  if (!errors.empty()) throw ValidationError(std::move(errors));
  return p;
}

Bike bike_from_json(const json& j) {
  require_object(j, "bicycle");
  Bike bike;
  if (j.contains("preset")) {
    allow_only(j, {"preset", "overrides"}, "");
    const json& name = j["preset"];
    if (!name.is_string()) fail("preset", json_text(name), "must be a preset name (a string)");
    const Preset* preset = find_preset(name.get<std::string>());
    if (!preset) fail("preset", json_text(name), "unknown preset; GET /api/v1/bicycles or `bikestab presets` lists them");
    bike.name = preset->name;
    bike.parametrisation = preset->parametrisation;
    bike.params = preset->params;
    bike.values = preset->values;
    if (j.contains("overrides")) {
      const json& ov = j["overrides"];
      require_object(ov, "overrides");
      std::vector<FieldError> errors;
      for (const auto& [key, value] : ov.items()) {
        const std::string field = "overrides." + key;
        if (bike.parametrisation == "benchmark") {
          const auto idx = param_index(key);
          if (!idx) {
            errors.push_back({field, json_text(value), "unknown parameter"});
            continue;
          }
          bike.params[*idx] = number(value, field, errors);
        } else {
          if (!bike.values.count(key)) {
            errors.push_back({field, json_text(value), "unknown " + bike.parametrisation + " parameter"});
            continue;
          }
          bike.values[key] = number(value, field, errors);
        }
      }
      if (!errors.empty()) throw ValidationError(std::move(errors));
    }
  } else if (j.contains("parameters")) {
    allow_only(j, {"parameters", "parametrisation", "name", "source", "description", "std_dev"}, "");
    if (j.contains("name") && j["name"].is_string()) bike.name = j["name"].get<std::string>();
    if (j.contains("parametrisation")) {
      const json& kind = j["parametrisation"];
      if (!kind.is_string() || (kind != "benchmark" && kind != "sevilla"))
        fail("parametrisation", json_text(kind), "must be \"benchmark\" or \"sevilla\"");
      bike.parametrisation = kind.get<std::string>();
    }
    if (bike.parametrisation == "benchmark") {
      bike.params = parse_parameters(j["parameters"], "parameters.");
    } else {
      require_object(j["parameters"], "parameters");
      std::vector<FieldError> errors;
      for (const auto& [key, value] : j["parameters"].items()) bike.values[key] = number(value, "parameters." + key, errors);
      if (!errors.empty()) throw ValidationError(std::move(errors));
    }
  } else {
    fail("bicycle", json_text(j), "must hold \"preset\" or \"parameters\"");
  }
  if (bike.parametrisation == "benchmark") validate(bike.params);
  else multibody::validate(multibody::sevilla_from_values(bike.values));
  return bike;
}

json params_to_json(const Params& p) {
  json out = json::object();
  for (std::size_t i = 0; i < Params::kCount; ++i) out[std::string(kParamNames[i])] = p[i];
  return out;
}

std::string json_text(const json& v) {
  return v.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace bikestab
