// Validation rules and the JSON forms of a bicycle: exact fields and messages.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/input.h"
#include "test_support.h"

namespace bikestab {
namespace {

using nlohmann::json;

std::vector<FieldError> errors_with(const std::string& field, double value) {
  Params p = test::preset("benchmark");
  p[*param_index(field)] = value;
  return check(p);
}

// Exactly one error, on `field`, with this message.
void expect_single(const std::vector<FieldError>& errors, const std::string& field, const std::string& message) {
  ASSERT_EQ(errors.size(), 1u) << (errors.empty() ? std::string("no error") : errors[0].field + " " + errors[1].field);
  EXPECT_EQ(errors[0].field, field);
  EXPECT_EQ(errors[0].message, message);
}

TEST(Validation, EveryPresetIsRealisable) {
  for (const auto& p : presets()) EXPECT_TRUE(check(p.bicycle).empty()) << p.name;  // either parametrisation
}

TEST(Validation, ScalarRules) {
  expect_single(errors_with("w", 0), "w", "must be > 0");
  expect_single(errors_with("g", -9.81), "g", "must be > 0");
  expect_single(errors_with("mB", 0), "mB", "must be > 0");
  expect_single(errors_with("mH", -1), "mH", "must be > 0");
  expect_single(errors_with("mR", -0.1), "mR", "must be >= 0");
  expect_single(errors_with("mF", -0.1), "mF", "must be >= 0");
  expect_single(errors_with("lam", std::numbers::pi / 2), "lam", "steer axis tilt must satisfy |lam| < pi/2");
  expect_single(errors_with("zB", 0), "zB", "mass centre must be above the ground: z < 0 (z points down)");
  expect_single(errors_with("zH", 0.2), "zH", "mass centre must be above the ground: z < 0 (z points down)");
  expect_single(errors_with("rR", -0.3), "rR", "must be >= 0");
  EXPECT_EQ(errors_with("w", -1)[0].value, "-1");
}

TEST(Validation, NonFiniteNumbersAreRejectedFirst) {
  const auto e = errors_with("c", std::nan(""));
  expect_single(e, "c", "must be a finite number");
  EXPECT_EQ(e[0].value, "NaN");
  EXPECT_EQ(errors_with("IBxx", INFINITY)[0].value, "Infinity");
}

TEST(Validation, InertiaTensors) {
  expect_single(errors_with("IBxx", 0), "IBxx", "rear frame inertia tensor must be positive definite: IBxx > 0");
  // IBxx IBzz - IBxz^2 = 9.2 * 2.8 - 6^2 < 0
  auto e = errors_with("IBxz", 6);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "IBxz");
  EXPECT_NE(e[0].message.find("must be positive definite: IBxx*IBzz - IBxz^2 > 0"), std::string::npos);
  // Principal moments (x-z block 0.05892, 0.00708, -0.00756 and Iyy = 0.5): 0.5 > sum of others.
  e = errors_with("IHyy", 0.5);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "IHyy");
  EXPECT_NE(e[0].message.find("break the triangle inequality"), std::string::npos);
}

TEST(Validation, Wheels) {
  expect_single(errors_with("IRyy", 0.13), "IRyy",
                "rear wheel spin inertia must not exceed twice its diametral inertia: IRyy <= 2*IRxx = 0.1206");
  expect_single(errors_with("IFyy", 0.3), "IFyy",
                "front wheel spin inertia must not exceed twice its diametral inertia: IFyy <= 2*IFxx = 0.281");
  expect_single(errors_with("rF", 0), "IFyy",
                "front wheel of zero radius must have zero spin inertia (rF = 0 needs IFyy = 0)");
  // A thin disc (Iyy = 2 Ixx exactly) is allowed.
  EXPECT_TRUE(errors_with("IRyy", 0.1206).empty());
}

TEST(Validation, ValidateThrowsWithEveryError) {
  Params p = test::preset("benchmark");
  p.w = -1;
  p.mB = 0;
  try {
    validate(p);
    FAIL() << "no throw";
  } catch (const ValidationError& e) {
    ASSERT_EQ(e.errors().size(), 2u);
    EXPECT_EQ(std::string(e.what()), "w = -1: must be > 0; mB = 0: must be > 0");
  }
}

TEST(BikeJson, FlatParametersWithLambdaAlias) {
  json j = params_to_json(test::preset("benchmark"));
  j["lambda"] = j["lam"];
  j.erase("lam");
  const Params p = std::get<Params>(parse_bicycle(j).params);  // the flat object of the 26 numbers
  EXPECT_EQ(p.lam, test::preset("benchmark").lam);
}

TEST(BikeJson, MissingUnknownAndWrongTypeFieldsAreNamed) {
  json j = {{"parameters", params_to_json(test::preset("benchmark"))}};
  j["parameters"].erase("w");
  j["parameters"]["colour"] = 1;
  j["parameters"]["c"] = "0.08";
  try {
    parse_bicycle(j);
    FAIL() << "no throw";
  } catch (const ValidationError& e) {
    ASSERT_EQ(e.errors().size(), 3u);
    std::map<std::string, FieldError> by_field;
    for (const auto& err : e.errors()) by_field[err.field] = err;
    EXPECT_EQ(by_field.at("parameters.w").value, "missing");
    EXPECT_EQ(by_field.at("parameters.w").message, "required field");
    EXPECT_EQ(by_field.at("parameters.colour").message, "unknown field (expected one of the 26 benchmark parameters)");
    EXPECT_EQ(by_field.at("parameters.c").message, "must be a number");
    EXPECT_EQ(by_field.at("parameters.c").value, "\"0.08\"");
  }
}

TEST(BikeJson, PresetWithOverridesIsValidated) {
  const Bicycle b = parse_bicycle({{"preset", "benchmark"}, {"overrides", {{"c", 0.1}}}});
  EXPECT_EQ(b.benchmark()->c, 0.1);
  EXPECT_EQ(b.benchmark()->w, 1.02);
  try {
    parse_bicycle({{"preset", "benchmark"}, {"overrides", {{"w", -2}}}});
    FAIL();
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.errors()[0].field, "overrides.w");  // where the user gave it
    EXPECT_EQ(e.errors()[0].message, "must be > 0");
  }
  try {
    parse_bicycle({{"preset", "tandem"}});
    FAIL();
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.errors()[0].field, "preset");
    EXPECT_EQ(e.errors()[0].value, "\"tandem\"");
  }
  try {
    parse_bicycle({{"preset", "benchmark"}, {"overrides", {{"wheelbase", 1}}}});
    FAIL();
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.errors()[0].field, "overrides.wheelbase");
    EXPECT_EQ(e.errors()[0].message, "unknown benchmark parameter");
  }
}

TEST(BikeJson, RejectsUnknownTopLevelFieldsAndNonObjects) {
  EXPECT_THROW(parse_bicycle({{"preset", "benchmark"}, {"speed", 3}}), ValidationError);
  EXPECT_THROW(parse_bicycle(json::array()), ValidationError);
  EXPECT_THROW(parse_bicycle({{"name", "x"}}), ValidationError);
}

TEST(Presets, AllMeasuredBicyclesAndTheBenchmarkAreShipped) {
  for (const char* name : {"benchmark", "balanceassistv1", "browser", "browserins", "crescendo", "fisher", "gyro",
                           "pista", "rigid", "rigidcl", "silver", "stratos", "yellow", "yellowrev"})
    EXPECT_NE(find_preset(name), nullptr) << name;
  EXPECT_EQ(find_preset("nonesuch"), nullptr);
}

}  // namespace
}  // namespace bikestab

namespace bikestab {
namespace {

TEST(BikeJson, SevillaBicyclesAreValidatedWhenParsed) {
  const Preset* p = find_preset("sevilla-thesis");
  ASSERT_NE(p, nullptr);
  nlohmann::json values = params_to_json(p->bicycle.params);
  values["m3"] = -85.0;
  try {
    parse_bicycle({{"parametrisation", "sevilla"}, {"parameters", values}});
    FAIL() << "no throw";
  } catch (const ValidationError& e) {
    ASSERT_FALSE(e.errors().empty());
    EXPECT_EQ(e.errors()[0].field, "parameters.m3");
  }
  EXPECT_NO_THROW(parse_bicycle({{"parametrisation", "sevilla"}, {"parameters", params_to_json(p->bicycle.params)}}));
}

}  // namespace
}  // namespace bikestab
