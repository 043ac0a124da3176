// The bicycles shipped inside the product: the benchmark of Meijaard et al. (2007) and the
// measured bicycles of the BicycleParameters data set (core/presets/*.json, compiled in).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/parameters.h"

namespace bikestab {

struct Preset {
  std::string name;
  std::string description;
  std::string parametrisation;           // "benchmark" or "sevilla"
  Params params;                         // benchmark parameters
  std::map<std::string, double> values;  // raw numbers of a non-benchmark parametrisation
};

// All presets, sorted by name, parsed once.
const std::vector<Preset>& presets();
const Preset* find_preset(const std::string& name);

}  // namespace bikestab
