// Cache keys for many designs that share everything but their benchmark parameters (the
// evaluations of one study), identical to result_key() at a fraction of its cost.
//
// result_key() formats 26 numbers with printf("%.17g") and hashes the text: about 8 us, more
// than the band computation it keys. DesignKeys asks result_key() once for the base design,
// finds the 26 numbers in its canonical text and afterwards only rewrites them, with
// std::to_chars(general, 17), which the standard defines to print exactly what %.17g prints.
// The construction checks the rewrite against result_key() on a perturbed design and falls
// back to result_key() for every key should the two ever differ, so a key is never wrong.
#pragma once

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
  // The canonical text around the 26 numbers: pieces_[i] precedes number i, pieces_[26] ends it.
  std::vector<std::string> pieces_;
  std::vector<std::string> base_numbers_;  // the base design's 26 numbers as printed
  bool fast_ = false;
};

}  // namespace bikestab::store
