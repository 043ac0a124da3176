// The first broken rule of a study spec, and a check of its field, value and message: the study
// suites' way to test studies/spec.h's reader.
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "core/input.h"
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

}  // namespace bikestab::test
