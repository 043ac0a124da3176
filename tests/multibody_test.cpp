// The multibody engine (core/multibody) against independent references: the closed form
// (core/canonical.h), the published benchmark values (tests/data/meijaard2007.json), hand
// formulas for the sevilla geometry, central finite differences, and the power balance of the
// nonlinear equations at states far from upright.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <random>

#include "core/input.h"
#include "core/multibody/convert.h"
#include "core/multibody/equilibrium.h"
#include "core/multibody/linearise.h"
#include "core/multibody/sevilla.h"
#include "core/pipeline.h"
#include "core/stability.h"
#include "test_support.h"

namespace bikestab {
namespace {

using namespace multibody;
using test::digits;

// Tolerance tiers.
// The same model by two derivations (closed form of Meijaard 2007 Appendix A against the AD
// linearisation of the nonlinear multibody equations), benchmark bicycle: 1e-10 absolute on
// entries of size 0.3..100 and on critical speeds (the requirement; both are exact
// formulas in double, observed differences are ~1e-14).
constexpr double kSameModel = 1e-10;
// Random designs and the two sevilla routes: 1e-9 relative to the largest entry of each matrix.
// Conditioning varies across designs (round-off ~1e-15 times a condition number of the
// constraint solve and of the Kane sums); 1e-9 is the cross-algorithm tier of test_support.h.
constexpr double kTwoAlgorithms = test::kTwoAlgorithms;
// Identities that hold exactly in exact arithmetic and differ only by round-off of O(10..100)
// operations in double (C(v) = v C1, K(v) = g K0 + v^2 K2, mapping round trips): 1e-12 relative.
constexpr double kRoundOff = 1e-12;
// Central differences with step h on F(q, q', q''): F is linear in q'' and quadratic in q', so
// for M and C the central difference is exact up to round-off eps |F| / h; for K the truncation
// error h^2 |F'''| / 6 adds. With h = 1e-5 rad and |F|, |F'''| ~ 100 (entries of K), both are
// ~1e-9 absolute, i.e. ~1e-11 relative to the matrix scale (observed up to ~4e-10 far from
// upright, printed by the test): 1e-8 of the stiffness scale is the accuracy central
// differences allow here, with a factor of 25 to spare.
constexpr double kFdStep = 1e-5;
constexpr double kFiniteDifference = 1e-8;
// Time derivatives along a path (accelerations, the power balance dE/dt = Q . u) by the
// five-point central stencil with step h = 5e-4 s: truncation h^4 |x^(5)| / 30 dominates for the
// most violent test motion (observed ~1e-10 of the scale); round-off eps |x| / h (E ~ 1e3 J) is
// ~1e-12 of powers of 10..1000 W. 1e-8 relative to the scale leaves a factor of 100.
constexpr double kTimeStep = 5e-4;
constexpr double kTimeDerivative = 1e-8;

double scale_of(const Mat2<double>& A) {
  return std::max(A.cwiseAbs().maxCoeff(), 1e-300);
}

// max |A - B| / max |B|
double relative_difference(const Mat2<double>& A, const Mat2<double>& B) {
  return (A - B).cwiseAbs().maxCoeff() / scale_of(B);
}

const std::array<const char*, 4> kMatrixNames = {"M", "C1", "K0", "K2"};
std::array<const Mat2<double>*, 4> matrices(const Canonical& c) {
  return {&c.M, &c.C1, &c.K0, &c.K2};
}

SevillaParams thesis() {
  return std::get<SevillaParams>(find_preset("sevilla-thesis")->bicycle.params);
}

std::map<std::string, double> thesis_values() {
  std::map<std::string, double> out;
  const SevillaParams s = thesis();
  for (std::size_t i = 0; i < SevillaParams::kCount; ++i) out[std::string(kSevillaNames[i])] = s[i];
  return out;
}

// Sevilla numbers by name through the input boundary (core/input.h), each error's field named
// by the parameter alone (the boundary names it "parameters.<name>").
SevillaParams sevilla_from_values(const std::map<std::string, double>& values) {
  FieldErrors errors;
  const auto b = read_bicycle({{"parametrisation", "sevilla"}, {"parameters", values}}, "", errors);
  if (errors.empty()) return std::get<SevillaParams>(b->params);
  try {
    errors.throw_if_any();
  } catch (const ValidationError& e) {
    auto list = e.errors();
    for (auto& err : list)
      if (err.field.rfind("parameters.", 0) == 0) err.field.erase(0, std::string("parameters.").size());
    throw ValidationError(std::move(list));
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
// The benchmark bicycle through the multibody engine.

TEST(Multibody, BenchmarkEqualsClosedFormAndPublishedMatrices) {
  const Params& p = test::preset("benchmark");
  const Whipple model = model_from_benchmark(p);
  EXPECT_NEAR(equilibrium_pitch(model), 0.0, 1e-15);  // frame 3 is level in the benchmark mapping
  const Canonical mb = linearise(model);
  const Canonical cf = canonical_matrices(p);
  const auto ref = test::reference()["canonical_digits40"];
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        const double x = (*matrices(mb)[k])(i, j);
        EXPECT_NEAR(x, (*matrices(cf)[k])(i, j), kSameModel) << kMatrixNames[k] << "(" << i << "," << j << ")";
        EXPECT_NEAR(x, static_cast<double>(digits(ref[kMatrixNames[k]][i][j])), test::kPublished)
            << kMatrixNames[k] << "(" << i << "," << j << ") against the 40-digit value";
      }
  EXPECT_EQ(mb.g, p.g);
}

TEST(Multibody, BenchmarkCriticalSpeedsEqualClosedFormAndPublished) {
  const Params& p = test::preset("benchmark");
  const Band mb = stability_band(linearise(model_from_benchmark(p)));
  const Band cf = stability_band(canonical_matrices(p));
  ASSERT_TRUE(mb.weave_speed && mb.capsize_speed && cf.weave_speed && cf.capsize_speed);
  EXPECT_NEAR(*mb.weave_speed, *cf.weave_speed, kSameModel);
  EXPECT_NEAR(*mb.capsize_speed, *cf.capsize_speed, kSameModel);
  const auto ref = test::reference()["critical_speeds"];
  EXPECT_NEAR(*mb.weave_speed, static_cast<double>(digits(ref["weave_speed"]["digits40"])), kSameModel);
  EXPECT_NEAR(*mb.capsize_speed, static_cast<double>(digits(ref["capsize_speed"]["digits40"])), kSameModel);
  ASSERT_EQ(mb.stable_intervals.size(), 1u);
  ASSERT_TRUE(mb.stable_intervals[0].hi);
  EXPECT_NEAR(mb.stable_intervals[0].lo, *cf.weave_speed, kSameModel);
  EXPECT_NEAR(*mb.stable_intervals[0].hi, *cf.capsize_speed, kSameModel);
}

// Entries that vanish analytically come out as round-off and are snapped to exactly zero.
TEST(Multibody, AnalyticZerosAreRoundOffAndSnappedToZero) {
  for (const Whipple& model : {model_from_benchmark(test::preset("benchmark")), model_from_sevilla(thesis())}) {
    const Canonical raw = linearise(model, true);
    EXPECT_LT(std::abs(raw.C1(0, 0)), kZeroSnap * scale_of(raw.C1));
    EXPECT_LT(std::abs(raw.K2(0, 0)), kZeroSnap * scale_of(raw.K2));
    EXPECT_LT(std::abs(raw.K2(1, 0)), kZeroSnap * scale_of(raw.K2));
    const Canonical c = linearise(model);
    EXPECT_EQ(c.C1(0, 0), 0.0);
    EXPECT_EQ(c.K2(0, 0), 0.0);
    EXPECT_EQ(c.K2(1, 0), 0.0);
    // Symmetric where the physics says so: M is a generalised inertia matrix, K0 a Hessian.
    EXPECT_NEAR(c.M(0, 1), c.M(1, 0), kRoundOff * scale_of(c.M));
    EXPECT_NEAR(c.K0(0, 1), c.K0(1, 0), kRoundOff * scale_of(c.K0));
  }
}

TEST(Multibody, RepeatedCallsAreIdentical) {
  const Whipple model = model_from_sevilla(thesis());
  const Canonical a = linearise(model), b = linearise(model);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(*matrices(a)[k], *matrices(b)[k]) << kMatrixNames[k];
}

// ---------------------------------------------------------------------------------------------
// 1000 realisable random designs around the measured bicycles.

TEST(Multibody, ThousandRandomDesignsAgreeWithClosedForm) {
  std::vector<Params> measured;
  for (const auto& p : presets())
    if (p.bicycle.benchmark() && p.name != "benchmark") measured.push_back(*p.bicycle.benchmark());
  ASSERT_GE(measured.size(), 10u);
  std::mt19937_64 rng(20070927);
  std::uniform_real_distribution<double> rel(-0.25, 0.25), tilt(-0.15, 0.15);
  std::uniform_int_distribution<std::size_t> pick(0, measured.size() - 1);
  const std::size_t lam = *param_index("lam"), g = *param_index("g");
  int accepted = 0, rejected = 0;
  std::array<double, 4> worst{};
  while (accepted < 1000) {
    Params p = measured[pick(rng)];
    for (std::size_t i = 0; i < Params::kCount; ++i)
      if (i != g) p[i] = (i == lam) ? p[i] + tilt(rng) : p[i] * (1 + rel(rng));
    if (!check(p).empty()) {
      ++rejected;
      continue;
    }
    ++accepted;
    const Canonical mb = linearise(model_from_benchmark(p));
    const Canonical cf = canonical_matrices(p);
    for (int k = 0; k < 4; ++k) {
      const double d = relative_difference(*matrices(mb)[k], *matrices(cf)[k]);
      worst[k] = std::max(worst[k], d);
      ASSERT_LE(d, kTwoAlgorithms) << kMatrixNames[k] << " of design " << accepted << ": " << params_to_json(p).dump();
    }
  }
  std::printf(
      "[ info ] 1000 designs accepted, %d rejected by check(); worst relative difference "
      "M %.1e, C1 %.1e, K0 %.1e, K2 %.1e\n",
      rejected, worst[0], worst[1], worst[2], worst[3]);
  EXPECT_GT(rejected, 0);  // the draw does reach unrealisable designs, and check() removes them
}

// ---------------------------------------------------------------------------------------------
// The sevilla parametrisation.

TEST(Sevilla, ThesisEquilibriumPitchSolvesTheFrontContact) {
  const Whipple model = model_from_sevilla(thesis());
  const double beta = equilibrium_pitch(model);
  // "about -18 degrees" (sevilla-model.md): a sanity range, not the reference value.
  EXPECT_GT(beta, -19 * std::numbers::pi / 180);
  EXPECT_LT(beta, -17 * std::numbers::pi / 180);
  EXPECT_NEAR(front_contact_height(model, 0.0, beta, 0.0), 0.0, 1e-15);
  // The hand formula: the front wheel centre is Rd above the ground, upright.
  const SevillaParams s = thesis();
  const double height = s.Rt - std::sin(beta) * (s.x4 + s.x5) + std::cos(beta) * (s.z4 + s.z5);
  EXPECT_NEAR(height, s.Rd, 1e-15);
}

// The converter against the geometry worked out by hand from sevilla-model.md.
TEST(Sevilla, ConverterMatchesHandGeometry) {
  const SevillaParams s = thesis();
  const double b = equilibrium_pitch(model_from_sevilla(s));
  const double cb = std::cos(b), sb = std::sin(b);
  const Params p = benchmark_from_sevilla(s);
  auto x = [&](double u, double w) { return cb * u + sb * w; };         // level x of a frame-3 vector
  auto z = [&](double u, double w) { return s.Rt - sb * u + cb * w; };  // height above ground of G2 + it
  const double X4 = x(s.x4, s.z4), Z4 = z(s.x4, s.z4);
  EXPECT_NEAR(p.w, x(s.x4 + s.x5, s.z4 + s.z5), kRoundOff);
  EXPECT_NEAR(p.lam, -b, kRoundOff);  // the steer axis is z of frame 3
  EXPECT_NEAR(p.c, X4 - Z4 * std::tan(b) - p.w, kRoundOff);
  EXPECT_NEAR(p.xB, x(s.x3, s.z3), kRoundOff);
  EXPECT_NEAR(p.zB, -z(s.x3, s.z3), kRoundOff);
  EXPECT_NEAR(p.xH, X4, kRoundOff);
  EXPECT_NEAR(p.zH, -Z4, kRoundOff);
  // Frame inertia rotated by the pitch, then Ixz flipped for z down.
  auto rotated = [&](double Ixx, double Izz, double Ixz) {
    return std::array<double, 3>{cb * cb * Ixx + 2 * cb * sb * Ixz + sb * sb * Izz,
                                 sb * sb * Ixx - 2 * cb * sb * Ixz + cb * cb * Izz,
                                 -(-cb * sb * Ixx + (cb * cb - sb * sb) * Ixz + cb * sb * Izz)};
  };
  const auto B = rotated(s.I3x, s.I3z, s.I3zx), H = rotated(s.I4x, s.I4z, s.I4xz);
  EXPECT_NEAR(p.IBxx, B[0], kRoundOff);
  EXPECT_NEAR(p.IBzz, B[1], kRoundOff);
  EXPECT_NEAR(p.IBxz, B[2], kRoundOff);
  EXPECT_NEAR(p.IHxx, H[0], kRoundOff);
  EXPECT_NEAR(p.IHzz, H[1], kRoundOff);
  EXPECT_NEAR(p.IHxz, H[2], kRoundOff);
  EXPECT_EQ(p.IByy, s.I3y);
  EXPECT_EQ(p.IHyy, s.I4y);
  EXPECT_EQ(p.rR, s.Rt);
  EXPECT_EQ(p.rF, s.Rd);
  EXPECT_EQ(p.mB, s.m3);
  EXPECT_EQ(p.mH, s.m4);
  EXPECT_EQ(p.IFyy, s.I5y);
  EXPECT_TRUE(check(p).empty());
  // Not the benchmark bicycle (sevilla-model.md): the trail differs.
  EXPECT_GT(std::abs(p.c - test::preset("benchmark").c), 0.01);
}

TEST(Sevilla, MultibodyOnSevillaEqualsClosedFormOnConverted) {
  const SevillaParams s = thesis();
  const Canonical mb = linearise(model_from_sevilla(s));
  const Canonical cf = canonical_matrices(benchmark_from_sevilla(s));
  for (int k = 0; k < 4; ++k)
    EXPECT_LE(relative_difference(*matrices(mb)[k], *matrices(cf)[k]), kTwoAlgorithms) << kMatrixNames[k];
  const Band bm = stability_band(mb), bc = stability_band(cf);
  ASSERT_TRUE(bm.weave_speed && bm.capsize_speed && bc.weave_speed && bc.capsize_speed);
  EXPECT_NEAR(*bm.weave_speed, *bc.weave_speed, kTwoAlgorithms * *bc.weave_speed);
  EXPECT_NEAR(*bm.capsize_speed, *bc.capsize_speed, kTwoAlgorithms * *bc.capsize_speed);
  ASSERT_EQ(bm.stable_intervals.size(), bc.stable_intervals.size());
  for (double v = 0.25; v <= 10.0; v += 0.25) {
    const EigenResult em = eigen_at(mb, v), ec = eigen_at(cf, v);
    EXPECT_EQ(em.stable, ec.stable) << v;
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(em.modes[i].mode, ec.modes[i].mode) << v;
      // Eigenvalues are as well conditioned as the matrices except near a double root (the
      // weave pair's birth), where they move with the square root of a perturbation.
      if (std::abs(v - *bc.weave_birth_speed) > 0.05) {
        EXPECT_NEAR(std::abs(em.modes[i].s - ec.modes[i].s), 0.0, kTwoAlgorithms * 10) << v;
      }
    }
  }
}

// Through the engine: every route gives the benchmark convention, and the defaults.
TEST(Sevilla, EngineRoutesAndDefaults) {
  const Bicycle bike = find_preset("sevilla-thesis")->bicycle;
  EXPECT_EQ(default_model(bike.parametrisation()), Model::multibody);
  Workspace ws;
  const Canonical mb = bikestab::linearise(Design{bike, Model::multibody}, ws);
  const Canonical cf = bikestab::linearise(Design{bike, Model::closed_form}, ws);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(*matrices(mb)[k], *matrices(linearise(model_from_sevilla(thesis())))[k]);
    EXPECT_LE(relative_difference(*matrices(mb)[k], *matrices(cf)[k]), kTwoAlgorithms);
  }
  Params bench = test::preset("benchmark");
  EXPECT_EQ(default_model(Parametrisation::benchmark), Model::closed_form);
  const Canonical b = bikestab::linearise(Design{{"", bench}, Model::multibody}, ws);
  EXPECT_NEAR(b.K2(0, 1), canonical_matrices(bench).K2(0, 1), kSameModel);
  // A skate has no rolling wheel for the multibody model.
  bench.rR = 0;
  bench.mR = bench.IRxx = bench.IRyy = 0;
  ASSERT_TRUE(check(bench).empty());
  try {
    bikestab::linearise(Design{{"", bench}, Model::multibody}, ws);
    ADD_FAILURE() << "no error";
  } catch (const ValidationError& e) {
    ASSERT_EQ(e.errors().size(), 1u);
    EXPECT_EQ(e.errors()[0].field, "rR");
    EXPECT_EQ(e.errors()[0].value, "0");
    EXPECT_EQ(e.errors()[0].message,
              "the multibody model needs a rolling rear wheel: rR > 0 (a zero radius is a skate; use the "
              "closed-form model)");
  }
}

// The benchmark mapping and the converter are inverse to each other.
TEST(Sevilla, BenchmarkToBodiesAndBackIsTheIdentity) {
  for (const auto& preset : presets()) {
    const Params* p = preset.bicycle.benchmark();
    if (!p) continue;
    const Params back = benchmark_from_model(model_from_benchmark(*p));
    for (std::size_t i = 0; i < Params::kCount; ++i)
      EXPECT_NEAR(back[i], (*p)[i], kRoundOff * std::max(1.0, std::abs((*p)[i])))
          << preset.name << " " << kParamNames[i];
  }
}

// ---------------------------------------------------------------------------------------------
// Validation of sevilla parameters: the exact field, value and rule.

FieldError only_error(const std::map<std::string, double>& values) {
  try {
    validate(sevilla_from_values(values));
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.errors().size(), 1u) << e.what();
    return e.errors().at(0);
  }
  ADD_FAILURE() << "no error";
  return {};
}

std::map<std::string, double> thesis_with(const std::string& field, double value) {
  auto v = thesis_values();
  v[field] = value;
  return v;
}

void expect_error(const FieldError& e, const std::string& field, const std::string& value, const std::string& message) {
  EXPECT_EQ(e.field, field);
  EXPECT_EQ(e.value, value);
  EXPECT_EQ(e.message, message);
}

TEST(SevillaValidation, ThesisIsValid) {
  EXPECT_TRUE(check(thesis()).empty());
}

TEST(SevillaValidation, MissingAndUnknownFields) {
  auto v = thesis_values();
  v.erase("x3");
  expect_error(only_error(v), "x3", "missing", "required field");
  v = thesis_with("xx3", 1);
  // The value as JSON shows it (a C++ double 1 is the JSON number 1.0).
  expect_error(only_error(v), "xx3", "1.0", "unknown field (expected one of the 25 sevilla parameters)");
}

TEST(SevillaValidation, NumbersAndMasses) {
  expect_error(only_error(thesis_with("m3", std::nan(""))), "m3", "NaN", "must be a finite number");
  expect_error(only_error(thesis_with("I4x", INFINITY)), "I4x", "Infinity", "must be a finite number");
  expect_error(only_error(thesis_with("m3", 0)), "m3", "0", "must be > 0");
  expect_error(only_error(thesis_with("m4", -4)), "m4", "-4", "must be > 0");
  expect_error(only_error(thesis_with("m2", -1)), "m2", "-1", "must be >= 0");
  expect_error(only_error(thesis_with("g", 0)), "g", "0", "must be > 0");
  expect_error(only_error(thesis_with("Rt", 0)), "Rt", "0", "must be > 0");
  expect_error(only_error(thesis_with("Rd", -0.35)), "Rd", "-0.35", "must be > 0");
}

TEST(SevillaValidation, Inertias) {
  expect_error(only_error(thesis_with("I3zx", -6)), "I3zx", "-6",
               "rear frame inertia tensor must be positive definite: I3x*I3z - I3zx^2 > 0 (it is " +
                   format_number(9.2 * 2.8 - 6.0 * 6.0) + ")");
  expect_error(only_error(thesis_with("I4y", 0)), "I4y", "0",
               "front frame inertia tensor must be positive definite: I4y > 0");
  // Principal moments of the x-z block: mean -+ radius of Mohr's circle.
  const SevillaParams s = thesis();
  const double mean = 0.5 * (s.I3x + s.I3z), radius = std::hypot(0.5 * (s.I3x - s.I3z), s.I3zx);
  expect_error(only_error(thesis_with("I3y", 30)), "I3y", "30",
               "principal moments of the rear frame inertia tensor (" + format_number(mean - radius) + ", 30, " +
                   format_number(mean + radius) +
                   ") break the triangle inequality: the largest must not exceed the sum of the other two");
  expect_error(only_error(thesis_with("I5y", 0.3)), "I5y", "0.3",
               "front wheel spin inertia must not exceed twice its diametral inertia: I5y <= 2*I5x = 0.281");
  expect_error(only_error(thesis_with("I2x", -0.01)), "I2x", "-0.01", "must be >= 0");
}

TEST(SevillaValidation, Geometry) {
  const SevillaParams s = thesis();
  const double rho = std::hypot(s.x4 + s.x5, s.z4 + s.z5);
  expect_error(only_error(thesis_with("Rd", 2)), "Rd", "2",
               "front contact impossible: the front wheel centre is " + format_number(rho) +
                   " m from the rear wheel centre (|(x4 + x5, z4 + z5)|), which must exceed |Rd - Rt| = " +
                   format_number(2 - s.Rt));
  const FieldError low = only_error(thesis_with("z3", -1.5));
  EXPECT_EQ(low.field, "z3");
  EXPECT_EQ(low.value, "-1.5");
  EXPECT_EQ(low.message.rfind("rear frame mass centre must be above the ground at the equilibrium pitch beta = ", 0),
            0u)
      << low.message;
  // Front frames kilometres from the rear wheel: no pitch puts the front wheel on the ground
  // (to double precision), a rule on the field that placed it, not a failure of the model.
  for (const auto& [field, value] : {std::pair{"z4", 1e4}, std::pair{"x4", -1e6}, std::pair{"x4", -1e9}}) {
    const FieldError far = only_error(thesis_with(field, value));
    EXPECT_EQ(far.field, field);
    EXPECT_EQ(far.value, format_number(value));
    EXPECT_EQ(far.message.rfind("no pitch puts the front wheel on the ground with x4 = ", 0), 0u) << far.message;
  }
  // A JSON bicycle goes through the input boundary, which names the field where it was given.
  FieldErrors errors;
  EXPECT_FALSE(read_bicycle({{"parametrisation", "sevilla"}, {"parameters", thesis_with("m3", 0)}}, "bicycle", errors));
  ASSERT_EQ(errors.size(), 1u);
  try {
    errors.throw_if_any();
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.errors()[0].field, "bicycle.parameters.m3");
  }
  const nlohmann::json j = {{"parametrisation", "sevilla"}, {"parameters", params_to_json(BicycleParams(thesis()))}};
  Workspace ws;
  EXPECT_EQ(bikestab::linearise(Design{parse_bicycle(j), Model::multibody}, ws).M,
            linearise(model_from_sevilla(thesis())).M);
}

// ---------------------------------------------------------------------------------------------
// Automatic differentiation against central finite differences, upright and far from it.

State<double> state(double lean, double steer, double lean_rate, double steer_rate, double lean_acc, double steer_acc,
                    double spin) {
  State<double> x;
  x.q << lean, steer;
  x.qd << lean_rate, steer_rate;
  x.qdd << lean_acc, steer_acc;
  x.spin = spin;
  return x;
}

struct FdJacobians {
  Mat2<double> dq, dqd, dqdd;
};

FdJacobians central_differences(const Whipple& m, const State<double>& x, double pitch_guess) {
  FdJacobians fd;
  for (int j = 0; j < 2; ++j) {
    for (int which = 0; which < 3; ++which) {
      State<double> plus = x, minus = x;
      Vec2<double>& up = which == 0 ? plus.q : which == 1 ? plus.qd : plus.qdd;
      Vec2<double>& dn = which == 0 ? minus.q : which == 1 ? minus.qd : minus.qdd;
      up(j) += kFdStep;
      dn(j) -= kFdStep;
      const Vec2<double> d =
          (reduced_equations(m, plus, pitch_guess) - reduced_equations(m, minus, pitch_guess)) / (2 * kFdStep);
      (which == 0 ? fd.dq : which == 1 ? fd.dqd : fd.dqdd).col(j) = d;
    }
  }
  return fd;
}

std::vector<Whipple> fd_models() {
  std::vector<Whipple> out = {model_from_benchmark(test::preset("benchmark")), model_from_sevilla(thesis())};
  for (const char* name : {"browser", "pista", "yellowrev"}) out.push_back(model_from_benchmark(test::preset(name)));
  return out;
}

TEST(MultibodyDerivatives, AutomaticDifferentiationMatchesCentralDifferences) {
  double worst = 0;
  for (const Whipple& m : fd_models()) {
    const double pitch = equilibrium_pitch(m);
    const double r = m.rear_wheel.r;
    const std::vector<State<double>> states = {
        state(0, 0, 0, 0, 0, 0, 0),                       // upright at rest
        state(0, 0, 0, 0, 0, 0, 4.5 / r),                 // upright at 4.5 m/s
        state(0.3, -0.4, 0.7, -1.1, 0.5, 2.0, 3.0 / r),   // leaning, steered, moving
        state(-0.6, 0.8, -0.2, 0.9, -3.0, 1.0, 7.0 / r),  // far from upright
    };
    for (const State<double>& x : states) {
      const ReducedJacobians ad = reduced_jacobians(m, x, pitch);
      const FdJacobians fd = central_differences(m, x, pitch);
      for (const auto& [a, f, name] : {std::tuple{&ad.dq, &fd.dq, "dF/dq"}, std::tuple{&ad.dqd, &fd.dqd, "dF/dq'"},
                                       std::tuple{&ad.dqdd, &fd.dqdd, "dF/dq''"}}) {
        const double d = (*a - *f).cwiseAbs().maxCoeff() / scale_of(ad.dq);  // scale: the stiffness
        worst = std::max(worst, d);
        EXPECT_LE(d, kFiniteDifference) << name << " at lean " << x.q(0) << " steer " << x.q(1);
      }
    }
  }
  std::printf("[ info ] AD vs central differences (h = %g): worst difference %.1e of the stiffness scale\n", kFdStep,
              worst);
}

// C(v) = v C1 and K(v) = g K0 + v^2 K2: the linearisation at other speeds has the structure.
TEST(MultibodyDerivatives, DampingIsLinearAndStiffnessQuadraticInSpeed) {
  for (const Whipple& m : fd_models()) {
    const Canonical c = linearise(m, true);
    for (double v : {0.0, 0.7, 3.0, 6.5, 12.0}) {
      const Linearisation l = linearise_at(m, v);
      const Mat2<double> M = to_benchmark_convention(l.M), C = to_benchmark_convention(l.C),
                         K = to_benchmark_convention(l.K);
      const Mat2<double> K_expected = c.g * c.K0 + v * v * c.K2;
      EXPECT_LE((M - c.M).cwiseAbs().maxCoeff(), kRoundOff * scale_of(c.M)) << v;
      EXPECT_LE((C - v * c.C1).cwiseAbs().maxCoeff(), kRoundOff * std::max(1.0, v) * scale_of(c.C1)) << v;
      EXPECT_LE((K - K_expected).cwiseAbs().maxCoeff(), kRoundOff * scale_of(K_expected)) << v;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The nonlinear equations at states far from upright.

// Along q(t) = q0 + q0' t + q0'' t^2 / 2 (rear spin constant), the state at time t.
State<double> along(const State<double>& x0, double t) {
  State<double> x = x0;
  x.q = x0.q + x0.qd * t + 0.5 * x0.qdd * t * t;
  x.qd = x0.qd + x0.qdd * t;
  return x;
}

TEST(MultibodyNonlinear, ConstraintsHoldAndPowerBalances) {
  double worst = 0, worst_acc = 0;
  for (const Whipple& m : fd_models()) {
    const double pitch = equilibrium_pitch(m);
    const double r = m.rear_wheel.r;
    for (const State<double>& x :
         {state(0.3, -0.4, 0.7, -1.1, 0.5, 2.0, 3.0 / r), state(-0.6, 0.8, -0.2, 0.9, -3.0, 1.0, 7.0 / r),
          state(0.1, 0.05, -1.5, 3.0, 10.0, -20.0, 1.0 / r)}) {
      const Motion<double> mo = motion(m, x, pitch);
      // The contacts: front wheel on the ground, no slip at either wheel, no slip acceleration.
      EXPECT_NEAR(mo.kin.front_contact.z(), 0.0, 1e-13);
      EXPECT_NEAR(front_contact_height(m, x.q(0), mo.pose.pitch, x.q(1)), 0.0, 1e-13);
      EXPECT_LE(mo.slip.cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LE(mo.slip_rate.cwiseAbs().maxCoeff(), 1e-11);
      // Rear contact rolls: forward speed rR spin along the heading.
      EXPECT_NEAR(mo.rates(kX), r * x.spin, 1e-12);

      // Accelerations against central differences of the velocities in time. At t the yaw is
      // 0 (the equations are yaw-invariant); at t + s it has turned by yaw' s + yaw'' s^2 / 2 to
      // second order, so velocities are compared in a frame that turns with it.
      auto turn = [&](double t) { return Mat3d(rot_z(mo.rates(kYaw) * t + 0.5 * mo.accels(kYaw) * t * t)); };
      const double h = kTimeStep;
      const std::array<double, 4> steps = {-2 * h, -h, h, 2 * h};
      const std::array<double, 4> weights = {1 / (12 * h), -8 / (12 * h), 8 / (12 * h), -1 / (12 * h)};
      std::array<Vec3d, kBodies> a_fd, alpha_fd;
      for (int b = 0; b < kBodies; ++b) a_fd[b] = alpha_fd[b] = Vec3d::Zero();
      double dE = 0;
      for (int i = 0; i < 4; ++i) {
        const Motion<double> mi = motion(m, along(x, steps[i]), pitch);
        const Mat3d R = turn(steps[i]);
        for (int b = 0; b < kBodies; ++b) {
          a_fd[b] += weights[i] * (R * mi.v[b]);
          alpha_fd[b] += weights[i] * (R * mi.w[b]);
        }
        dE += weights[i] * energy(m, mi);
      }
      for (int b = 0; b < kBodies; ++b) {
        const double scale = 1 + mo.a[b].norm() + mo.alpha[b].norm();
        worst_acc =
            std::max(worst_acc, std::max((a_fd[b] - mo.a[b]).norm(), (alpha_fd[b] - mo.alpha[b]).norm()) / scale);
        EXPECT_LE((a_fd[b] - mo.a[b]).norm(), kTimeDerivative * scale) << "body " << b;
        EXPECT_LE((alpha_fd[b] - mo.alpha[b]).norm(), kTimeDerivative * scale) << "body " << b;
      }

      // Power: dE/dt = Q . u, Q including the torque that holds the rear wheel's spin.
      const GeneralisedForces<double> Q = generalised_forces(m, mo);
      const Vec3d Qt = Q.inertial + m.g * Q.gravity;
      const Vec3d u(x.qd(0), x.qd(1), x.spin);
      const double power = Qt.dot(u);
      const double scale = Qt.cwiseAbs().dot(u.cwiseAbs());
      worst = std::max(worst, std::abs(dE - power) / scale);
      EXPECT_NEAR(dE, power, kTimeDerivative * scale) << "lean " << x.q(0);
    }
  }
  std::printf(
      "[ info ] time derivatives (h = %g s): worst acceleration difference %.1e, power balance %.1e, "
      "of their scales\n",
      kTimeStep, worst_acc, worst);
}

// Left-right symmetry: the mirror image of a motion needs the mirrored torques.
TEST(MultibodyNonlinear, MirrorSymmetry) {
  const Whipple m = model_from_sevilla(thesis());
  const double pitch = equilibrium_pitch(m);
  const State<double> x = state(0.3, -0.4, 0.7, -1.1, 0.5, 2.0, 10.0);
  State<double> mirrored = x;
  mirrored.q = -x.q;
  mirrored.qd = -x.qd;
  mirrored.qdd = -x.qdd;
  const Vec2<double> F = reduced_equations(m, x, pitch), Fm = reduced_equations(m, mirrored, pitch);
  EXPECT_LE((F + Fm).cwiseAbs().maxCoeff(), 1e-12 * F.cwiseAbs().maxCoeff());
  EXPECT_GT(F.cwiseAbs().maxCoeff(), 1.0);  // far from equilibrium, the torques are not small
  // Upright straight running is an equilibrium at every speed.
  for (double spin : {0.0, 5.0, 30.0})
    EXPECT_LE(reduced_equations(m, state(0, 0, 0, 0, 0, 0, spin), pitch).cwiseAbs().maxCoeff(), 1e-12);
}

// ---------------------------------------------------------------------------------------------
// The command line: convert, and --model on the analyses.

using test::CliRun;

CliRun run(const std::string& args) {
  return test::run_cli(args, true);
}

TEST(MultibodyCli, ConvertGivesALoadableBenchmarkBicycle) {
  const CliRun r = run("convert --bike sevilla-thesis --to benchmark --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["parametrisation"], "benchmark");
  const Params p = std::get<Params>(parse_bicycle({{"parameters", j["parameters"]}}).params);
  const Params expected = benchmark_from_sevilla(thesis());
  for (std::size_t i = 0; i < Params::kCount; ++i) EXPECT_EQ(p[i], expected[i]) << kParamNames[i];

  const std::string path = testing::TempDir() + "/sevilla_thesis_benchmark.json";
  std::ofstream(path) << r.out;
  const auto band_cf = nlohmann::json::parse(run("band --bike " + path + " --json").out);
  const auto band_mb = nlohmann::json::parse(run("band --bike sevilla-thesis --json").out);
  EXPECT_EQ(band_mb["model"], "multibody");
  EXPECT_EQ(band_mb["parametrisation"], "sevilla");
  EXPECT_EQ(band_cf["model"], "closed-form");
  EXPECT_NEAR(band_cf["weave_speed"].get<double>(), band_mb["weave_speed"].get<double>(),
              kTwoAlgorithms * band_mb["weave_speed"].get<double>());
  EXPECT_NEAR(band_cf["capsize_speed"].get<double>(), band_mb["capsize_speed"].get<double>(),
              kTwoAlgorithms * band_mb["capsize_speed"].get<double>());
  // (band_mb is const: operator[] on a missing key is an assertion, so contains() comes first)
  EXPECT_TRUE(!band_mb.contains("sensitivities") || band_mb["sensitivities"].is_null() ||
              !band_mb["sensitivities"].contains("weave_speed") || band_mb["sensitivities"]["weave_speed"].is_null());

  const CliRun bad = run("convert --bike sevilla-thesis --to sevilla");
  EXPECT_EQ(bad.status, 3);
  EXPECT_NE(bad.out.find("--to = \"sevilla\": must be \"benchmark\""), std::string::npos) << bad.out;
}

TEST(MultibodyCli, ModelOptionOnEveryAnalysis) {
  for (const std::string cmd : {"eig --speed 5", "band", "sweep --from 0 --to 10 --step 1", "matrices"}) {
    const CliRun mb = run(cmd + " --bike benchmark --model multibody --json");
    const CliRun cf = run(cmd + " --bike benchmark --model closed-form --json");
    ASSERT_EQ(mb.status, 0) << cmd << ": " << mb.out;
    ASSERT_EQ(cf.status, 0) << cmd << ": " << cf.out;
    const auto jm = nlohmann::json::parse(mb.out), jc = nlohmann::json::parse(cf.out);
    EXPECT_EQ(jm["model"], "multibody") << cmd;
    EXPECT_EQ(jc["model"], "closed-form") << cmd;
    EXPECT_NE(jm["convention"].get<std::string>().find("benchmark"), std::string::npos) << cmd;
    EXPECT_NE(jm["convention"].get<std::string>().find("Meijaard"), std::string::npos) << cmd;
  }
  const CliRun m = run("matrices --bike sevilla-thesis");
  EXPECT_NE(m.out.find("(multibody), q = [lean, steer], benchmark convention"), std::string::npos) << m.out;
  EXPECT_EQ(run("matrices --bike sevilla-thesis --model closed-form").status, 0);
  EXPECT_EQ(run("eig --bike sevilla-thesis --speed 5 --model fast").status, 3);
}

}  // namespace
}  // namespace bikestab
