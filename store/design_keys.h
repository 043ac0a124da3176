// Cache keys for many designs that share everything but their benchmark parameters (the
// evaluations of one study), identical to result_key() at a fraction of its cost.
//
// In a canonical key each number takes a fixed 9 bytes (store/result_cache.h), so DesignKeys
// asks result_key() once for the base design, finds where its 26 numbers sit, and afterwards
// copies that key and overwrites the numbers that changed before hashing it. The construction
// checks the rewrite against result_key() on a perturbed design and falls back to result_key()
// for every key should the two ever differ, so a key is never wrong.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "store/result_cache.h"

namespace bikestab::store {

class DesignKeys {
 public:
  // `base` must have the benchmark parametrisation.
  DesignKeys(std::string kind, const Bike& base, Model model, std::vector<double> speeds = {});

  // == result_key(kind, base with parameters p, model, speeds)
  CacheKey key(const Params& p) const;

  bool fast() const { return fast_; }

 private:
  CacheKey rewrite(const Params& p) const;

  std::string kind_;
  Bike base_;
  Model model_;
  std::vector<double> speeds_;
  std::string base_key_;                          // result_key(...).canonical of the base design
  std::array<std::size_t, Params::kCount> at_{};  // where number i's mark sits in it
  bool fast_ = false;
};

}  // namespace bikestab::store
