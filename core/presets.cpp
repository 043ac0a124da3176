#include "core/presets.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/bike_json.h"
#include "core/presets_data.h"

namespace bikestab {

const std::vector<Preset>& presets() {
  static const std::vector<Preset> all = [] {
    std::vector<Preset> out;
    for (const auto& [file, text] : kPresetFiles) {
      const auto j = nlohmann::json::parse(text);
      Preset p;
      p.name = j.at("name").get<std::string>();
      p.description = j.value("source", j.value("description", std::string()));
      p.parametrisation = j.value("parametrisation", std::string("benchmark"));
      if (p.parametrisation == "benchmark") {
        p.params = parse_parameters(j.at("parameters"), "parameters.");
      } else {
        for (const auto& [k, v] : j.at("parameters").items()) p.values[k] = v.get<double>();
      }
      out.push_back(std::move(p));
    }
    std::sort(out.begin(), out.end(), [](const Preset& a, const Preset& b) { return a.name < b.name; });
    return out;
  }();
  return all;
}

const Preset* find_preset(const std::string& name) {
  for (const auto& p : presets())
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace bikestab
