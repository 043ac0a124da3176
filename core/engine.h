// The engine's map: from a bicycle to its linearised equations, then to the analyses.
//
//   validate (bike_from_json)  ->  linearise (closed form or multibody)  ->  Canonical
//   Canonical -> eigen_at (modes.h) | sweep (sweep.h) | stability_band (stability.h)
#pragma once

#include <string>
#include <string_view>

#include "core/bike_json.h"
#include "core/canonical.h"

namespace bikestab {

enum class Model { closed_form, multibody };

// "closed-form" or "multibody"; anything else is a ValidationError on `field`.
Model parse_model(const std::string& name, const std::string& field = "model");
std::string_view model_name(Model m);

// The model to use when none is asked for.
Model default_model(const Bike& bike);

// M, C1, K0, K2 in the benchmark convention, whatever the parametrisation.
Canonical linearise(const Bike& bike, Model model);

// Speeds accepted by every entry point: finite, 0 <= v <= kMaxSpeed.
inline constexpr double kMaxSpeed = 100.0;
void check_speed(double v, const std::string& field = "speed");

}  // namespace bikestab
