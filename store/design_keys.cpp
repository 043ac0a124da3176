#include "store/design_keys.h"

#include <bit>
#include <cmath>
#include <cstdint>

namespace bikestab::store {

DesignKeys::DesignKeys(std::string kind, const Bike& base, Model model, std::vector<double> speeds)
    : kind_(std::move(kind)), base_(base), model_(model), speeds_(std::move(speeds)) {
  if (base_.parametrisation != "benchmark") return;
  base_key_ = result_key(kind_, base_, model_, speeds_).canonical;
  // Each number sits on its own line, "<name> <mark><8 bytes>\n", in the order of kParamNames.
  std::size_t from = 0;
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    std::string label = "\n";  // appended piecewise: GCC 12 gives a false -Wrestrict on "\n" + string
    label.append(kParamNames[i]).append(" ").append(1, kNumberMark);
    const std::size_t line = base_key_.find(label, from);
    if (line == std::string::npos) return;
    at_[i] = line + label.size() - 1;
    from = at_[i] + 9;
  }
  // The base design, and a design with every number changed (one to a negative zero), must
  // give result_key()'s keys.
  Params probe = base_.params;
  for (std::size_t i = 0; i < Params::kCount; ++i) probe[i] = std::nextafter(probe[i] * 1.25 + 1e-3, 1e300);
  probe[1] = -0.0;
  Bike b = base_;
  b.params = probe;
  const CacheKey want = result_key(kind_, b, model_, speeds_);
  const CacheKey got = rewrite(probe);
  fast_ = got.canonical == want.canonical && got.hash == want.hash && rewrite(base_.params).canonical == base_key_;
}

CacheKey DesignKeys::rewrite(const Params& p) const {
  CacheKey key{kind_, std::string(model_name(model_)), base_key_, {}};
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    const auto bits = std::bit_cast<std::uint64_t>(p[i]);
    if (bits == std::bit_cast<std::uint64_t>(base_.params[i])) continue;  // a study changes a few
    for (int b = 0; b < 8; ++b) key.canonical[at_[i] + 1 + b] = static_cast<char>(bits >> (8 * b) & 0xff);
  }
  key.hash = key_hash(key.canonical);
  return key;
}

CacheKey DesignKeys::key(const Params& p) const {
  if (fast_) return rewrite(p);
  Bike b = base_;
  b.params = p;
  return result_key(kind_, b, model_, speeds_);
}

}  // namespace bikestab::store
