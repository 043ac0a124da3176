// The bicycles shipped inside the product: the benchmark of Meijaard et al. (2007) and the
// measured bicycles of the BicycleParameters data set (core/presets/*.json, compiled in).
#pragma once

#include <string>
#include <vector>

#include "core/design.h"

namespace bikestab {

struct Preset {
  std::string name;
  std::string description;
  Bicycle bicycle;  // named after the preset
};

// All presets, sorted by name, parsed once through the input boundary (core/input.h).
const std::vector<Preset>& presets();
const Preset* find_preset(const std::string& name);

}  // namespace bikestab
