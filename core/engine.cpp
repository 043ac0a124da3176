#include "core/engine.h"

#include <cmath>

#include "core/multibody/convert.h"
#include "core/multibody/linearise.h"
#include "core/multibody/sevilla.h"

namespace bikestab {

Model parse_model(const std::string& name, const std::string& field) {
  if (name == "closed-form") return Model::closed_form;
  if (name == "multibody") return Model::multibody;
  throw ValidationError({{field, "\"" + name + "\"", "must be \"closed-form\" or \"multibody\""}});
}

std::string_view model_name(Model m) {
  return m == Model::closed_form ? "closed-form" : "multibody";
}

// Benchmark bicycles: the closed form (exact, about a hundred times faster, and the one the
// parameter sensitivities differentiate). Sevilla bicycles: the multibody model, their own model;
// the closed form on a sevilla bicycle needs the conversion to benchmark parameters first, and
// gives the same matrices to round-off (docs/MULTIBODY.md).
Model default_model(const Bike& bike) {
  return bike.parametrisation == "benchmark" ? Model::closed_form : Model::multibody;
}

// Every route ends in the benchmark convention (q = [phi, delta], Meijaard et al. 2007):
//   benchmark + closed-form   canonical_matrices
//   benchmark + multibody     bodies from the 26 numbers, AD linearisation of the nonlinear model
//   sevilla   + multibody     bodies from the sevilla numbers, AD linearisation
//   sevilla   + closed-form   converted to the 26 numbers, then canonical_matrices
Canonical linearise(const Bike& bike, Model model) {
  if (bike.parametrisation == "sevilla") {
    const multibody::SevillaParams s = multibody::sevilla_from_values(bike.values);
    multibody::validate(s);
    if (model == Model::multibody) return multibody::linearise(multibody::model_from_sevilla(s));
    const Params p = multibody::benchmark_from_sevilla(s);
    validate(p);
    return canonical_matrices(p);
  }
  if (bike.parametrisation != "benchmark")
    throw ValidationError(
        {{"parametrisation", "\"" + bike.parametrisation + "\"", "must be \"benchmark\" or \"sevilla\""}});
  if (model == Model::multibody) return multibody::linearise(multibody::model_from_benchmark(bike.params));
  return canonical_matrices(bike.params);
}

void check_speed(double v, const std::string& field) {
  if (!std::isfinite(v) || v < 0 || v > kMaxSpeed)
    throw ValidationError(
        {{field, format_number(v), "speed must be a finite number of m/s in [0, " + format_number(kMaxSpeed) + "]"}});
}

}  // namespace bikestab
