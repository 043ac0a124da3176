// Broken rules as every front end reports them: the "detail" and the "errors" list of the API's
// problem documents (server/problem.h) and of the Python module's InputError.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/parameters.h"

namespace bikestab {

// "<field>: <message>" for one error, "<n> fields are invalid; see errors" for several.
std::string errors_detail(const std::vector<FieldError>& errors);

// [{"field", "value", "message"}, ...]. A value longer than 200 characters is cut, so that an
// error never echoes a whole oversized input.
nlohmann::json errors_json(const std::vector<FieldError>& errors);

}  // namespace bikestab
