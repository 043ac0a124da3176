#include "store/design_keys.h"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>

#include "store/sha256.h"

namespace bikestab::store {

namespace {

// What "%.17g" prints (C++17 [charconv.to.chars]: as if by printf in the "C" locale).
void append_exact(std::string& out, double x) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 17);
  out.append(buf, r.ptr);
}

}  // namespace

DesignKeys::DesignKeys(std::string kind, const Bike& base, Model model, std::vector<double> speeds)
    : kind_(std::move(kind)), base_(base), model_(model), speeds_(std::move(speeds)) {
  if (base_.parametrisation != "benchmark") return;
  const std::string text = result_key(kind_, base_, model_, speeds_).canonical;
  // Each number sits on its own line, "<name> <number>\n", in the order of kParamNames.
  std::size_t at = 0;
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    std::string label = "\n";  // appended piecewise: GCC 12 gives a false -Wrestrict on "\n" + string
    label.append(kParamNames[i]).append(" ");
    const std::size_t line = text.find(label, at);
    if (line == std::string::npos) return;
    const std::size_t number = line + label.size();
    const std::size_t end = text.find('\n', number);
    if (end == std::string::npos) return;
    std::string expected;
    append_exact(expected, base_.params[i]);
    if (text.compare(number, end - number, expected) != 0) return;
    pieces_.push_back(text.substr(at, number - at));
    base_numbers_.push_back(std::move(expected));
    at = end;
  }
  pieces_.push_back(text.substr(at));
  // The base design, and a design with every number changed (one to a negative zero), must
  // give result_key()'s keys.
  Params probe = base_.params;
  for (std::size_t i = 0; i < Params::kCount; ++i) probe[i] = std::nextafter(probe[i] * 1.25 + 1e-3, 1e300);
  probe[1] = -0.0;
  Bike b = base_;
  b.params = probe;
  fast_ = rewrite(probe).hash == result_key(kind_, b, model_, speeds_).hash && rewrite(base_.params).canonical == text;
}

CacheKey DesignKeys::rewrite(const Params& p) const {
  CacheKey key{kind_, std::string(model_name(model_)), {}, {}};
  std::string& t = key.canonical;
  t.reserve(pieces_.back().size() + 40 * pieces_.size() + 64);
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    t += pieces_[i];
    // A study changes a few parameters: the others keep the base design's text (bit-equal
    // doubles print alike).
    if (std::bit_cast<std::uint64_t>(p[i]) == std::bit_cast<std::uint64_t>(base_.params[i])) {
      t += base_numbers_[i];
    } else {
      append_exact(t, p[i]);
    }
  }
  t += pieces_.back();
  key.hash = sha256_hex(t);
  return key;
}

CacheKey DesignKeys::key(const Params& p) const {
  if (fast_) return rewrite(p);
  Bike b = base_;
  b.params = p;
  return result_key(kind_, b, model_, speeds_);
}

}  // namespace bikestab::store
