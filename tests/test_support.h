// Shared test helpers: the published reference data and the tolerance tiers.
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/presets.h"

namespace bikestab::test {

// Tolerance tiers (docs/notation.md, "Tolerances"):
// published 40-digit benchmark values: 1e-12 absolute. The reference file's 40-digit values are
// exact for lam = pi/10; double arithmetic on O(1..100) numbers keeps ~1e-14, so 1e-12 leaves
// two digits of margin and still fails on any real formula error.
inline constexpr double kPublished = 1e-12;
// Two algorithms for the same quantity in double precision (our quartic solver against Eigen's
// general eigensolver, exact bands against an eigenvalue scan): 1e-9 relative.
inline constexpr double kTwoAlgorithms = 1e-9;

inline nlohmann::json reference() {
  std::ifstream in(std::string(BIKESTAB_TEST_DATA_DIR) + "/meijaard2007.json");
  return nlohmann::json::parse(in);
}

inline long double digits(const nlohmann::json& s) { return std::stold(s.get<std::string>()); }

inline const Params& preset(const std::string& name) { return find_preset(name)->params; }

}  // namespace bikestab::test
