// Parsing of request bodies: JSON text to a value, with the position and the field of the
// first problem. Numbers that overflow a double (1e400) and the non-JSON literals NaN and
// Infinity are reported on their field as 422 invalid-input; any other syntax error, and
// nesting deeper than kMaxJsonDepth, as 400 malformed-json.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

namespace bikestab::server {

// Throws ProblemError (400) or ValidationError (422).
nlohmann::json parse_request_json(std::string_view body, int max_depth);

}  // namespace bikestab::server
