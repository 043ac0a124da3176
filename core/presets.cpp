#include "core/presets.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/input.h"
#include "core/presets_data.h"
#include "core/rider/dataset.h"

namespace bikestab {

const std::vector<Preset>& presets() {
  static const std::vector<Preset> all = [] {
    std::vector<Preset> out;
    for (const auto& [file, text] : kPresetFiles) {
      const auto j = nlohmann::json::parse(text);
      FieldErrors errors;
      auto bicycle = read_bicycle(j, "", errors);
      if (!bicycle) throw std::logic_error("shipped preset " + std::string(file) + " is not a valid bicycle");
      Preset p;
      p.name = j.at("name").get<std::string>();
      p.description = j.value("source", j.value("description", std::string()));
      p.bicycle = std::move(*bicycle);
      p.bicycle.name = p.name;
      out.push_back(std::move(p));
    }
    // Every rider+bicycle combination of the BicycleParameters data set (core/rider/dataset.h).
    for (auto& b : rider::rider_presets()) {
      if (!check(b).empty()) throw std::logic_error("rider preset " + b.name + " is not a valid bicycle");
      Preset p;
      p.name = b.name;
      p.description = "rider+bicycle combination of the BicycleParameters data set: the Yeadon rider seated on the "
                      "measured bicycle and lumped into its rear frame (docs/RIDERS.md)";
      p.bicycle = std::move(b);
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
