#include "core/engine.h"

#include <cmath>

namespace bikestab {

Model parse_model(const std::string& name, const std::string& field) {
  if (name == "closed-form") return Model::closed_form;
  if (name == "multibody") return Model::multibody;
  throw ValidationError({{field, "\"" + name + "\"", "must be \"closed-form\" or \"multibody\""}});
}

std::string model_name(Model m) { return m == Model::closed_form ? "closed-form" : "multibody"; }

Model default_model(const Bike& bike) {
  return bike.parametrisation == "benchmark" ? Model::closed_form : Model::multibody;
}

Canonical linearise(const Bike& bike, Model model) {
  if (bike.parametrisation != "benchmark")
    throw ValidationError({{"parametrisation", "\"" + bike.parametrisation + "\"",
                            "this build analyses only the benchmark parametrisation"}});
  if (model == Model::multibody)
    throw ValidationError({{"model", "\"multibody\"", "the multibody model is not in this build"}});
  return canonical_matrices(bike.params);
}

void check_speed(double v, const std::string& field) {
  if (!std::isfinite(v) || v < 0 || v > kMaxSpeed)
    throw ValidationError({{field, format_number(v),
                            "speed must be a finite number of m/s in [0, " + format_number(kMaxSpeed) + "]"}});
}

}  // namespace bikestab
