// A JSON text writer for the engine's results: appends to one string as it goes, with no
// document tree (building an nlohmann::json tree and dumping it cost ~10x the eigen-analysis
// it reported). Numbers are written as nlohmann::json writes them: the shortest digits that
// read back to the same double, fixed notation for decimal exponents -4 < n <= 15 ("5.0",
// "0.0001", "-1.5e-07" otherwise), and null for NaN and infinity. The caller writes object
// keys in the order it wants them (results_json.cpp keeps them sorted, as nlohmann does).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace bikestab {

// The number as described above, appended to `out`.
void append_json_number(std::string& out, double x);

// The shortest digits that read back to the same double, in std::to_chars' own notation
// ("0.1", "1e+100", "-0"): the text of a number in cache keys and error messages.
void append_shortest(std::string& out, double x);
// The string quoted, with '"', '\\' and control characters escaped.
void append_json_string(std::string& out, std::string_view s);

class JsonWriter {
 public:
  explicit JsonWriter(std::string& out) : out_(out) {}

  JsonWriter& begin_object() { return open('{'); }
  JsonWriter& end_object() { return close('}'); }
  JsonWriter& begin_array() { return open('['); }
  JsonWriter& end_array() { return close(']'); }
  // The key of the next value in an object.
  JsonWriter& key(std::string_view k) {
    separate();
    append_json_string(out_, k);
    out_ += ':';
    after_key_ = true;
    return *this;
  }
  JsonWriter& number(double x) {
    separate();
    append_json_number(out_, x);
    return *this;
  }
  JsonWriter& integer(long long i) {
    separate();
    out_ += std::to_string(i);
    return *this;
  }
  JsonWriter& string(std::string_view s) {
    separate();
    append_json_string(out_, s);
    return *this;
  }
  JsonWriter& boolean(bool b) {
    separate();
    out_ += b ? "true" : "false";
    return *this;
  }
  JsonWriter& null() {
    separate();
    out_ += "null";
    return *this;
  }

 private:
  // A comma before every value of a container but its first (not between a key and its value).
  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    const std::uint64_t bit = std::uint64_t{1} << (depth_ & 63);
    if (started_ & bit) out_ += ',';
    started_ |= bit;
  }
  JsonWriter& open(char c) {
    separate();
    out_ += c;
    ++depth_;
    started_ &= ~(std::uint64_t{1} << (depth_ & 63));
    return *this;
  }
  JsonWriter& close(char c) {
    out_ += c;
    --depth_;
    return *this;
  }

  std::string& out_;
  std::uint64_t started_ = 0;  // bit d: the container at depth d has a value already
  unsigned depth_ = 0;         // results nest a few levels deep, far below 64
  bool after_key_ = false;
};

}  // namespace bikestab
