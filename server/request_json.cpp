#include "server/request_json.h"

#include <algorithm>
#include <cctype>
#include <vector>

#include "core/parameters.h"
#include "server/problem.h"

namespace bikestab::server {

namespace {

using nlohmann::json;

// Builds the value like nlohmann's DOM parser, and keeps the path to the current value
// ("bicycle.overrides.c", "speeds[3]") for error messages.
class Sax {
 public:
  explicit Sax(int max_depth) : max_depth_(max_depth) {}

  bool null() { return value(nullptr); }
  bool boolean(bool b) { return value(b); }
  bool number_integer(json::number_integer_t x) { return value(x); }
  bool number_unsigned(json::number_unsigned_t x) { return value(x); }
  bool number_float(json::number_float_t x, const std::string&) { return value(x); }
  bool string(std::string& s) { return value(std::move(s)); }
  bool binary(json::binary_t&) { return false; }  // not produced by the JSON parser
  bool start_object(std::size_t) { return open(json::object()); }
  bool start_array(std::size_t) { return open(json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(std::string& k) {
    levels_.back().key = k;
    return true;
  }

  template <class Exception>
  bool parse_error(std::size_t position, const std::string& token, const Exception& ex) {
    error_position_ = position;
    error_token_ = token;
    error_ = ex.what();
    overflow_ = ex.id == 406;
    return false;
  }

  // Where the parser stopped, for messages; "" at the top level.
  std::string path(bool pending_element) const {
    std::string out;
    for (const auto& l : levels_) {
      if (l.container->is_array()) {
        const long i = l.index + (pending_element && &l == &levels_.back() ? 1 : 0);
        out.append("[").append(std::to_string(i)).append("]");
      } else if (!l.key.empty()) {
        if (!out.empty()) out += '.';
        out += l.key;
      }
    }
    return out;
  }

  json root;
  std::size_t error_position_ = 0;
  std::string error_token_, error_;
  bool overflow_ = false, too_deep_ = false;

 private:
  struct Level {
    json* container;
    std::string key;
    long index = -1;
  };

  json* place(json&& v) {
    if (levels_.empty()) {
      root = std::move(v);
      return &root;
    }
    Level& top = levels_.back();
    if (top.container->is_array()) {
      ++top.index;
      top.container->push_back(std::move(v));
      return &top.container->back();
    }
    json& slot = (*top.container)[top.key];
    slot = std::move(v);
    return &slot;
  }
  bool value(json&& v) {
    place(std::move(v));
    return true;
  }
  bool open(json&& empty) {
    if (static_cast<int>(levels_.size()) >= max_depth_) {
      too_deep_ = true;
      return false;
    }
    levels_.push_back({place(std::move(empty)), {}, -1});
    return true;
  }
  bool close() {
    levels_.pop_back();
    return true;
  }

  int max_depth_;
  std::vector<Level> levels_;
};

std::string without_exception_prefix(const std::string& what) {
  // "[json.exception.parse_error.101] parse error at ..." -> "parse error at ..."
  const auto end = what.find("] ");
  return what.rfind("[json.exception.", 0) == 0 && end != std::string::npos ? what.substr(end + 2) : what;
}

[[noreturn]] void malformed(std::string detail) {
  throw ProblemError(Problem{400, "malformed-json", "Malformed JSON", std::move(detail), {}});
}

}  // namespace

json parse_request_json(std::string_view body, int max_depth) {
  if (body.find_first_not_of(" \t\r\n") == std::string_view::npos)
    malformed("the request body is empty; expected a JSON object");
  Sax sax(max_depth);
  if (json::sax_parse(body, &sax)) return std::move(sax.root);

  if (sax.too_deep_) {
    malformed("the JSON is nested deeper than " + std::to_string(max_depth) + " levels (at field '" + sax.path(true) +
              "')");
  }
  const std::string field = sax.path(true).empty() ? "body" : sax.path(true);
  const std::string& t = sax.error_token_;
  if (sax.overflow_) throw ValidationError({{field, t, "must be a finite number (this one overflows a double)"}});
  // The lexer stops at the first letter of NaN or Infinity: show the whole word.
  const std::size_t at = sax.error_position_ > 0 ? sax.error_position_ - 1 : 0;
  if (at < body.size() && (body[at] == 'N' || body[at] == 'I')) {
    std::size_t from = at > 0 && body[at - 1] == '-' ? at - 1 : at, to = at;
    while (to < body.size() && to - from < 16 && std::isalpha(static_cast<unsigned char>(body[to]))) ++to;
    throw ValidationError({{field, std::string(body.substr(from, to - from)),
                            "must be a finite number: NaN and Infinity are not JSON numbers"}});
  }
  malformed("the body is not valid JSON (byte " + std::to_string(sax.error_position_) +
            (field == "body" ? "" : ", in field '" + field + "'") + "): " + without_exception_prefix(sax.error_));
}

}  // namespace bikestab::server
