#include "core/design.h"

namespace bikestab {

std::string_view parametrisation_name(Parametrisation p) {
  return p == Parametrisation::benchmark ? "benchmark" : "sevilla";
}

std::string_view model_name(Model m) {
  return m == Model::closed_form ? "closed-form" : "multibody";
}

Model default_model(Parametrisation p) {
  return p == Parametrisation::benchmark ? Model::closed_form : Model::multibody;
}

std::vector<FieldError> check(const Bicycle& b) {
  return std::visit([](const auto& p) { return check(p); }, b.params);
}

}  // namespace bikestab
