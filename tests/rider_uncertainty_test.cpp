// How sure a bicycle with a rider is (core/rider/combination_uncertainty.h): the Jacobian of the
// combination against central finite differences, the standard deviations of every rider preset
// against BicycleParameters' own add_rider ufloats (tests/data/rider_uncertainty_reference.json,
// written by tests/rider/gen_rider_uncertainty_reference.py from the peer), the propagation as
// J Sigma J^T against a rider added through the input boundary, and the uncertainty reaching the
// band answer. (The band's first-order std devs against Monte Carlo: band_uncertainty_test.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/input.h"
#include "core/pipeline.h"
#include "core/presets.h"
#include "core/rider/combination_uncertainty.h"
#include "core/rider/dataset.h"
#include "tests/test_support.h"

using namespace bikestab;
using nlohmann::json;

namespace {

const json& reference() {
  static const json j = [] {
    std::ifstream in(BIKESTAB_TEST_DATA_DIR "/rider_uncertainty_reference.json");
    return json::parse(in);
  }();
  return j;
}

const Preset& preset(const std::string& name) {
  const Preset* p = find_preset(name);
  if (!p) throw std::runtime_error("no preset " + name);
  return *p;
}

}  // namespace

TEST(RiderUncertainty, EveryRiderPresetCarriesTheCombinationsUncertainty) {
  int n = 0;
  for (const auto& c : rider::dataset_combinations()) {
    const Preset* p = find_preset(c.preset);
    if (!p) continue;  // stratos+jason: the rider cannot reach its handlebars (docs/RIDERS.md)
    ASSERT_TRUE(p->bicycle.uncertainty) << c.preset;
    ASSERT_TRUE(p->bicycle.uncertainty->fixed_bodies) << c.preset;
    EXPECT_TRUE(p->bicycle.uncertainty->fixed_bodies->rear) << c.preset;
    EXPECT_FALSE(p->bicycle.uncertainty->fixed_bodies->front) << c.preset;
    EXPECT_GT(p->bicycle.uncertainty->std.xB, 0) << c.preset;
    ++n;
  }
  EXPECT_EQ(n, 7);
}

// J against central differences of the combination itself (with_body(combine(...)), the rider's
// body held fixed), every one of the 26 columns, for every rider preset.
TEST(RiderUncertainty, JacobianMatchesFiniteDifferences) {
  for (const auto& c : reference()["combos"]) {
    const Preset* p = find_preset(c["preset"].get<std::string>());
    if (!p) continue;
    const FixedBodies& fb = *p->bicycle.uncertainty->fixed_bodies;
    const rider::ParamJacobian J = rider::fixed_body_jacobian(fb.bicycle, loads::Frame::rear, *fb.rear);
    for (std::size_t k = 0; k < Params::kCount; ++k) {
      const double h = 1e-6 * std::max(1.0, std::abs(fb.bicycle[k]));
      Params hi = fb.bicycle, lo = fb.bicycle;
      hi[k] += h;
      lo[k] -= h;
      const Params ph = rider::with_fixed_bodies(hi, fb), pl = rider::with_fixed_bodies(lo, fb);
      for (std::size_t i = 0; i < Params::kCount; ++i) {
        const double fd = (ph[i] - pl[i]) / (2 * h);  // truncation ~h^2, round-off ~1e-16 |p_i| / h
        const double tol = 1e-7 * std::max(1.0, std::abs(J(long(i), long(k))));
        EXPECT_NEAR(J(long(i), long(k)), fd, tol)
            << c["preset"] << " d " << kParamNames[i] << " / d " << kParamNames[k];
      }
    }
    // the bodies recovered from the preset's numbers give the preset again
    const Params again = rider::with_fixed_bodies(fb.bicycle, fb);
    const Params& preset_params = std::get<Params>(p->bicycle.params);
    for (std::size_t i = 0; i < Params::kCount; ++i)
      EXPECT_NEAR(again[i], preset_params[i], 1e-12 * std::max(1.0, std::abs(preset_params[i]))) << kParamNames[i];
  }
}

// The 26 standard deviations of each rider preset equal BicycleParameters' add_rider ufloats
// (the bicycle's Benchmark.txt +/- independent, or its Measured.txt computation's correlated
// ones) to a relative 1e-6. The three on bicycles measured by perpendicular distances (gyro+child,
// rigidcl+charlie, rigidcl+luke) are compared with the peer's add_rider run with lam's linear
// propagation ("std_linear"): the peer as it is gives lam the std of its Newton starting guess
// (tests/bicycleparameters_reference.py), and what depends on lam differs from it (said in
// docs/RIDERS.md).
TEST(RiderUncertainty, StandardDeviationsEqualBicycleParametersAddRider) {
  int n = 0;
  for (const auto& c : reference()["combos"]) {
    const std::string name = c["preset"].get<std::string>();
    const Preset* p = find_preset(name);
    if (!p) {
      EXPECT_EQ(name, "stratos+jason");  // the one the placement rejects (docs/RIDERS.md)
      continue;
    }
    const Params& par = std::get<Params>(p->bicycle.params);
    const Params& std_dev = p->bicycle.uncertainty->std;
    for (std::size_t i = 0; i < Params::kCount; ++i) {
      const std::string k(kParamNames[i]);
      const bool linear = c.contains("std_linear");
      const double ref = c[linear ? "std_linear" : "std"][k].get<double>(),
                   nominal = c["parameters"][k].get<double>();
      EXPECT_NEAR(par[i], nominal, 1e-9 * std::abs(nominal)) << name << " " << k;
      EXPECT_NEAR(std_dev[i], ref, 1e-6 * ref) << name << " " << k;
      if (ref == 0) {
        EXPECT_EQ(std_dev[i], 0) << name << " " << k;
      }
    }
    if (c.contains("std_linear")) {  // the peer's own lam std is not the linear one: the case is real
      EXPECT_GT(std::abs(std_dev.lam - c["std"]["lam"].get<double>()), 1e-5 * std_dev.lam) << name;
    }
    ++n;
  }
  EXPECT_EQ(n, 7);
}

// A rider put on a preset bicycle through the input boundary ("rider": {"preset": ...}) carries
// the same uncertainty as the rider preset; added loads compose with it; the bare bicycle's
// covariance maps as J Sigma J^T.
TEST(RiderUncertainty, RiderThroughTheInputBoundaryCarriesTheSameUncertainty) {
  const Bicycle b = parse_bicycle(json{{"preset", "browser"}, {"rider", {{"preset", "jason"}}}});
  const Bicycle& pre = preset("browser+jason").bicycle;
  ASSERT_TRUE(b.uncertainty && pre.uncertainty);
  // the preset "browser" reads BrowserBenchmark.txt's +/- as the data set does
  const ParamUncertainty& bare = *preset("browser").bicycle.uncertainty;
  for (std::size_t i = 0; i < Params::kCount; ++i)
    EXPECT_NEAR(b.uncertainty->std[i], pre.uncertainty->std[i], 1e-9 * pre.uncertainty->std[i] + 1e-15)
        << kParamNames[i];
  const FixedBodies& fb = *b.uncertainty->fixed_bodies;
  const rider::ParamJacobian J = rider::fixed_body_jacobian(fb.bicycle, loads::Frame::rear, *fb.rear);
  const ParamCovariance expect = J * bare.matrix() * J.transpose();
  EXPECT_LT((*b.uncertainty->covariance - expect).norm(), 1e-12 * expect.norm());
  // only the rear frame's entries change, and the others keep their std devs
  for (const char* k : {"w", "c", "lam", "rR", "mR", "xH", "mH", "IHxx", "rF", "IFyy"}) {
    const std::size_t i = *param_index(k);
    EXPECT_EQ(b.uncertainty->std[i], bare.std[i]) << k;
  }
  // mB's std is the bicycle's (the rider's mass is exact); xB's shrinks by the mass ratio (plus
  // the mB term)
  EXPECT_DOUBLE_EQ(b.uncertainty->std.mB, bare.std.mB);
  EXPECT_LT(b.uncertainty->std.xB, bare.std.xB);
  // loads on the rider preset: the bodies compose and the uncertain numbers stay the bicycle's
  const Bicycle loaded = parse_bicycle(json{{"preset", "browser+jason"},
                                            {"loads", json::array({{{"body", "front"},
                                                                    {"shape", "point"},
                                                                    {"mass", 2},
                                                                    {"position", {0.9, -0.8}}}})}});
  ASSERT_TRUE(loaded.uncertainty && loaded.uncertainty->fixed_bodies);
  EXPECT_TRUE(loaded.uncertainty->fixed_bodies->front);
  for (std::size_t i = 0; i < Params::kCount; ++i)
    EXPECT_EQ(loaded.uncertainty->fixed_bodies->bicycle[i], pre.uncertainty->fixed_bodies->bicycle[i])
        << kParamNames[i];
  EXPECT_NEAR(loaded.uncertainty->std.xB, pre.uncertainty->std.xB, 1e-9 * pre.uncertainty->std.xB);
  EXPECT_LT(loaded.uncertainty->std.xH, bare.std.xH);
}

// The band answer of a rider preset: the +/- on request (as for every preset), first order and
// Monte Carlo; a rider preset's own numbers are shown with "std_dev" given.
TEST(RiderUncertainty, BandAnswerOfARiderPresetCarriesThePlusMinus) {
  Workspace ws;
  const Design d = make_design(parse_bicycle(json{{"preset", "browser+jason"}}), std::nullopt);
  const auto fo = json::parse(band_json(d, UncertaintyOptions{}, ws));
  ASSERT_TRUE(fo.contains("uncertainty"));
  EXPECT_EQ(fo["uncertainty"]["method"], "first-order");
  EXPECT_GT(fo["uncertainty"]["weave_speed"]["std"].get<double>(), 0);
  EXPECT_GT(fo["uncertainty"]["capsize_speed"]["std"].get<double>(), 0);
  const auto mc = json::parse(band_json(d, UncertaintyOptions{UncertaintyMethod::monte_carlo, 2000, 3}, ws));
  EXPECT_EQ(mc["uncertainty"]["method"], "monte-carlo");
  EXPECT_GT(mc["uncertainty"]["weave_speed"]["samples"].get<int>(), 1900);
  EXPECT_LT(mc["uncertainty"]["weave_speed"]["p2_5"].get<double>(), fo["weave_speed"].get<double>());
  EXPECT_GT(mc["uncertainty"]["weave_speed"]["p97_5"].get<double>(), fo["weave_speed"].get<double>());
}

// Overrides on a rider preset: Monte Carlo centres on the overridden bicycle (the combination's
// deviations about it), not on the preset's own numbers.
TEST(RiderUncertainty, MonteCarloOfAnOverriddenRiderPresetCentresOnIt) {
  Workspace ws;
  const Design d = make_design(parse_bicycle(json{{"preset", "browser+jason"}, {"overrides", {{"c", 0.12}}}}),
                               std::nullopt);
  const auto fo = json::parse(band_json(d, UncertaintyOptions{}, ws));
  const auto mc = json::parse(band_json(d, UncertaintyOptions{UncertaintyMethod::monte_carlo, 4000, 5}, ws));
  const auto plain = json::parse(band_json(make_design(parse_bicycle(json{{"preset", "browser+jason"}}), std::nullopt),
                                           std::nullopt, ws));
  const double w = fo["weave_speed"].get<double>(), s = fo["uncertainty"]["weave_speed"]["std"].get<double>();
  ASSERT_GT(std::abs(w - plain["weave_speed"].get<double>()), 5 * s);  // the override moves the band
  EXPECT_NEAR(mc["uncertainty"]["weave_speed"]["p50"].get<double>(), w, 0.5 * s);
  EXPECT_NEAR(mc["uncertainty"]["weave_speed"]["std"].get<double>(), s, 0.1 * s);  // 4000 samples: ~2 % error
}

// The CLI gives the rider preset's band the same +/- (one pipeline: band_json), first order and
// Monte Carlo with its seed.
TEST(RiderUncertainty, TheCliGivesTheSamePlusMinus) {
  Workspace ws;
  const Design d = make_design(parse_bicycle(json{{"preset", "rigidcl+luke"}}), std::nullopt);
  const auto fo = test::run_cli("band --bike rigidcl+luke --json --uncertainty first-order");
  ASSERT_EQ(fo.status, 0) << fo.out;
  EXPECT_EQ(json::parse(fo.out), json::parse(band_json(d, UncertaintyOptions{}, ws)));
  const auto mc = test::run_cli("band --bike rigidcl+luke --json --uncertainty monte-carlo --samples 500 --seed 9");
  ASSERT_EQ(mc.status, 0) << mc.out;
  EXPECT_EQ(json::parse(mc.out)["uncertainty"],
            json::parse(band_json(d, UncertaintyOptions{UncertaintyMethod::monte_carlo, 500, 9}, ws))["uncertainty"]);
  EXPECT_GT(json::parse(fo.out)["uncertainty"]["capsize_speed"]["std"].get<double>(), 0);
}
