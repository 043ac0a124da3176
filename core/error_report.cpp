#include "core/error_report.h"

namespace bikestab {

namespace {

constexpr std::size_t kMaxValueChars = 200;

}  // namespace

std::string errors_detail(const std::vector<FieldError>& errors) {
  return errors.size() == 1 ? errors[0].field + ": " + errors[0].message
                            : std::to_string(errors.size()) + " fields are invalid; see errors";
}

nlohmann::json errors_json(const std::vector<FieldError>& errors) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& e : errors) {
    std::string value = e.value;
    if (value.size() > kMaxValueChars)
      value = value.substr(0, kMaxValueChars) + "... (" + std::to_string(e.value.size()) + " characters)";
    list.push_back({{"field", e.field}, {"value", value}, {"message", e.message}});
  }
  return list;
}

}  // namespace bikestab
