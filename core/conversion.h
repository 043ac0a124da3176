// A bicycle written as the 26 benchmark parameters (Meijaard et al. 2007 axes: x forward,
// y right, z down), whatever its parametrisation: what `bikestab convert --to benchmark` prints
// and the Python module's convert() returns. A sevilla bicycle is converted at its upright
// equilibrium pitch (core/multibody/convert.h, docs/MULTIBODY.md); a benchmark one is returned
// unchanged.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/design.h"

namespace bikestab {

struct Conversion {
  std::string name;         // the bicycle's name, with " (benchmark)" when it was converted
  std::string description;  // how it was obtained, in words (the pitch for a sevilla bicycle)
  Params params;
};

// The bicycle is valid (read by core/input.h); a multibody construction that still fails is a
// ValidationError on the field it names.
Conversion convert_to_benchmark(const Bicycle& b);

// {"name", "parametrisation": "benchmark", "description", "parameters"}: itself a bicycle in the
// JSON forms of core/input.h.
nlohmann::json to_json(const Conversion& c);

}  // namespace bikestab
