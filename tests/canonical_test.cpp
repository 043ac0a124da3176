// The closed-form matrices against the 40-digit values of Meijaard et al. (2007).
#include <gtest/gtest.h>

#include <Eigen/LU>

#include "core/canonical.h"
#include "test_support.h"

namespace bikestab {
namespace {

using test::digits;
using test::kPublished;

TEST(Canonical, BenchmarkMatricesMatchFortyDigitValues) {
  const auto ref = test::reference()["canonical_digits40"];
  const Canonical m = canonical_matrices(test::preset("benchmark"));
  const std::pair<const char*, const Mat2<double>*> mats[] = {{"M", &m.M}, {"C1", &m.C1}, {"K0", &m.K0}, {"K2", &m.K2}};
  for (const auto& [name, A] : mats)
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        EXPECT_NEAR((*A)(i, j), static_cast<double>(digits(ref[name][i][j])), kPublished) << name << "(" << i << "," << j << ")";
  EXPECT_EQ(m.g, 9.81);
}

TEST(Canonical, MassAndGravityStiffnessAreSymmetricAndMassIsPositiveDefinite) {
  for (const auto& p : presets()) {
    if (!p.bicycle.benchmark()) continue;
    const Canonical m = canonical_matrices(*p.bicycle.benchmark());
    EXPECT_EQ(m.M(0, 1), m.M(1, 0)) << p.name;
    EXPECT_EQ(m.K0(0, 1), m.K0(1, 0)) << p.name;
    EXPECT_GT(m.M(0, 0), 0) << p.name;
    EXPECT_GT(m.M.determinant(), 0) << p.name;
    EXPECT_EQ(m.K2(0, 0), 0) << p.name;
    EXPECT_EQ(m.K2(1, 0), 0) << p.name;
    EXPECT_EQ(m.C1(0, 0), 0) << p.name;
  }
}

// A two-mass skate: wheels of zero radius, mass and inertia. The closed form must stay finite
// (the gyroscopic terms are zero, not 0/0).
TEST(Canonical, ZeroRadiusWheelsGiveFiniteMatrices) {
  const Params p = test::skate();
  ASSERT_TRUE(check(p).empty());
  const Canonical m = canonical_matrices(p);
  for (const auto* A : {&m.M, &m.C1, &m.K0, &m.K2}) EXPECT_TRUE(A->allFinite());
  // With no spin inertia, C1(1,0) = -(mu ST + SF cos lam) is zero.
  EXPECT_EQ(m.C1(1, 0), 0);
}

}  // namespace
}  // namespace bikestab

namespace bikestab {
namespace {

// Three measured presets ship a corrected pitch inertia (their measured principal moments break
// the triangle inequality). The pitch inertia does not enter the linearised equations, so the
// matrices must equal those of the measured numbers exactly.
TEST(Canonical, CorrectedPresetsGiveTheMatricesOfTheMeasuredData) {
  for (const char* name : {"browser", "yellow", "yellowrev"}) {
    std::ifstream in(std::string(BIKESTAB_TEST_DATA_DIR) + "/../../core/presets/" + name + ".json");
    const auto j = nlohmann::json::parse(in);
    ASSERT_TRUE(j.contains("corrections")) << name;
    Params measured = test::preset(name);
    for (const auto& [field, c] : j["corrections"].items()) {
      EXPECT_EQ(measured[*param_index(field)], c["shipped"].get<double>());
      measured[*param_index(field)] = c["measured"].get<double>();
    }
    EXPECT_FALSE(check(measured).empty()) << name << ": the measured data should break the rule";
    const Canonical a = canonical_matrices(test::preset(name)), b = canonical_matrices(measured);
    EXPECT_EQ(a.M, b.M);
    EXPECT_EQ(a.C1, b.C1);
    EXPECT_EQ(a.K0, b.K0);
    EXPECT_EQ(a.K2, b.K2);
  }
}

}  // namespace
}  // namespace bikestab
