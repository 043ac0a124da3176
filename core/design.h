// The typed design: a bicycle in one of its parametrisations, and the model that analyses it.
//
// Every front end (CLI, API, studies) builds one through the input boundary (core/input.h),
// which parses and validates it once; from there on it is trusted data. The parametrisation is
// the type of `Bicycle::params`, never a string:
//   Params                    the 26 benchmark numbers (Meijaard et al. 2007, core/parameters.h)
//   multibody::SevillaParams  the 25 sevilla numbers (core/multibody/sevilla.h)
#pragma once

#include <string>
#include <string_view>
#include <variant>

#include "core/multibody/sevilla.h"
#include "core/param_uncertainty.h"
#include "core/parameters.h"

namespace bikestab {

enum class Parametrisation { benchmark, sevilla };
enum class Model { closed_form, multibody };

using BicycleParams = std::variant<Params, multibody::SevillaParams>;

struct Bicycle {
  std::string name;  // preset name or file name; may be empty
  BicycleParams params;
  // The standard deviations of the benchmark parameters (docs/BICYCLEPARAMETERS.md): from a
  // BicycleParameters file's +/-, a bicycle's "std_dev", or a preset's. `uncertainty_given`: the
  // input itself carried them (not only the preset), so the band answer shows how sure it is.
  std::optional<ParamUncertainty> uncertainty{};
  bool uncertainty_given = false;

  Parametrisation parametrisation() const {
    return std::holds_alternative<Params>(params) ? Parametrisation::benchmark : Parametrisation::sevilla;
  }
  // The benchmark numbers, or nullptr for another parametrisation.
  const Params* benchmark() const { return std::get_if<Params>(&params); }
};

struct Design {
  Bicycle bicycle;
  Model model = Model::closed_form;
};

// "benchmark" / "sevilla" and "closed-form" / "multibody": the names the JSON forms use.
std::string_view parametrisation_name(Parametrisation p);
std::string_view model_name(Model m);

// The model used when none is asked for: the closed form for benchmark bicycles (exact, and the
// one the parameter sensitivities differentiate), the multibody model for sevilla ones (their
// own model; the closed form would need the conversion first and gives the same matrices to
// round-off, docs/MULTIBODY.md).
Model default_model(Parametrisation p);

// The physical rules of the bicycle's parametrisation (check() of parameters.h or of
// sevilla.h), with the field named by the bare parameter name.
std::vector<FieldError> check(const Bicycle& b);

}  // namespace bikestab
