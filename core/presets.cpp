#include "core/presets.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/input.h"
#include "core/presets_data.h"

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
