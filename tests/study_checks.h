// The study suites' shared checks: the first broken rule of a study spec (its field, value and
// message), and two evaluations compared bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/input.h"
#include "studies/evaluation.h"
#include "studies/spec.h"

namespace bikestab::test {

inline FieldError spec_error(const nlohmann::json& doc) {
  try {
    studies::parse_study_spec(doc);
  } catch (const ValidationError& e) {
    return e.errors().at(0);
  }
  ADD_FAILURE() << "no error for " << doc.dump();
  return {};
}

inline void expect_spec_error(const nlohmann::json& doc, const std::string& field, const std::string& value,
                              const std::string& message) {
  const FieldError e = spec_error(doc);
  EXPECT_EQ(e.field, field) << doc.dump();
  EXPECT_EQ(e.value, value) << doc.dump();
  EXPECT_EQ(e.message, message) << doc.dump();
}

inline std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}
inline std::optional<std::uint64_t> bits(const std::optional<double>& x) {
  return x ? std::optional(bits(*x)) : std::nullopt;
}

// Two evaluations hold the same numbers, bit for bit.
inline void expect_same_bits(const studies::Evaluation& a, const studies::Evaluation& b, const std::string& what) {
  ASSERT_EQ(a.realisable, b.realisable) << what;
  ASSERT_EQ(a.stable_intervals.size(), b.stable_intervals.size()) << what;
  for (std::size_t i = 0; i < a.stable_intervals.size(); ++i) {
    EXPECT_EQ(bits(a.stable_intervals[i].lo), bits(b.stable_intervals[i].lo)) << what;
    EXPECT_EQ(bits(a.stable_intervals[i].hi), bits(b.stable_intervals[i].hi)) << what;
  }
  EXPECT_EQ(bits(a.weave_speed), bits(b.weave_speed)) << what;
  EXPECT_EQ(bits(a.capsize_speed), bits(b.capsize_speed)) << what;
  EXPECT_EQ(bits(a.margin), bits(b.margin)) << what;
}

}  // namespace bikestab::test
