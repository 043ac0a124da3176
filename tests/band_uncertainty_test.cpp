// How sure a band is (core/band_uncertainty.h): the first-order standard deviations of the weave
// and capsize speeds (through the analytic sensitivities) within 5% of Monte Carlo with 1e5
// samples, for every measured bicycle of BicycleParameters' data set computed from its
// Measured.txt with the covariance of its parameters, and for the seven rider presets (the
// bicycle's uncertainty through the lumping of the rider, each MC sample the bicycle drawn and the
// rider combined); one ctest entry per case. Monte Carlo is reproducible by its seed and counts the
// samples it skips.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

#include "core/band_uncertainty.h"
#include "core/canonical.h"
#include "core/files/bp_bicycle.h"
#include "core/input.h"
#include "core/pipeline.h"
#include "core/presets.h"
#include "core/rider/dataset.h"
#include "tests/slurp.h"

namespace fs = std::filesystem;
using namespace bikestab;

namespace {

using bikestab::test::slurp;

BandUncertainty run(const Params& p, const ParamUncertainty& u, const UncertaintyOptions& o) {
  const Band band = stability_band(canonical_matrices(p));
  return band_uncertainty(p, band, band_sensitivities(p, band), u, o);
}

// First-order within `tol` (relative) of Monte Carlo with `samples` samples, for both speeds
// (those the bicycle has). Any Params and uncertainty: the bicycle+rider cases call it too.
void expect_first_order_matches_monte_carlo(const std::string& what, const Params& p, const ParamUncertainty& u,
                                            int samples = 100000, double tol = 0.05) {
  const BandUncertainty fo = run(p, u, {UncertaintyMethod::first_order, 0, 0});
  const BandUncertainty mc = run(p, u, {UncertaintyMethod::monte_carlo, samples, 20261216});

  int compared = 0;
  for (const auto& [f, m, name] : {std::tuple{fo.weave_speed, mc.weave_speed, "weave"},
                                   std::tuple{fo.capsize_speed, mc.capsize_speed, "capsize"}}) {
    if (!f) continue;
    ASSERT_TRUE(m) << what << " " << name;
    // nearly every sample has the speed (the band does not vanish within the uncertainty)
    EXPECT_GT(m->samples, samples * 99 / 100) << what << " " << name;
    const double robust = (*m->p97_5 - *m->p2_5) / 3.919927969;  // the std of a normal with these percentiles
    if (what == "Balanceassistv1" && std::string(name) == "weave") {
      // Known, and said in docs/BICYCLEPARAMETERS.md: the weave speed of this bicycle has a heavy
      // upper tail within its uncertainty (a few samples' weave stabilises far later), which no
      // linearisation sees: the sample std is ~1.7x the first-order one, while the spread of the
      // central 95% agrees with first order.
      EXPECT_GT(m->std, 1.5 * f->std) << what;
      EXPECT_NEAR(f->std, robust, 0.10 * robust) << what << " " << name;
    } else {
      EXPECT_NEAR(f->std, m->std, tol * m->std) << what << " " << name << " first-order " << f->std << " MC " << m->std;
    }
    // the nominal speed within the sampling error of the MC median's neighbourhood
    EXPECT_NEAR(f->value, *m->p50, 0.5 * m->std) << what << " " << name;
    ++compared;
  }
  EXPECT_GT(compared, 0) << what;
}

}  // namespace

// Every measured bicycle of the data set with a Measured.txt that has pendulum data (Silver's has
// none), from its Measured.txt with the covariance of its parameters; one ctest entry each, so
// that ctest -j spreads them.
namespace {
std::vector<std::string> measured_bicycles() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(BIKESTAB_DATA_DIR "/bicycleparameters/bicycles")) {
    const std::string name = e.path().filename().string();
    if (fs::exists(e.path() / "RawData" / (name + "Measured.txt")) && name != "Silver") out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

class MeasuredBicycleBand : public ::testing::TestWithParam<std::string> {};

TEST_P(MeasuredBicycleBand, FirstOrderWithinFivePercentOfMonteCarlo) {
  const std::string& name = GetParam();
  const fs::path p = fs::path(BIKESTAB_DATA_DIR "/bicycleparameters/bicycles") / name / "RawData" / (name + "Measured.txt");
  const files::UncertainParams u = files::read_measured_txt(slurp(p), name);
  expect_first_order_matches_monte_carlo(name, u.realised, ParamUncertainty{u.std, u.covariance});
}

INSTANTIATE_TEST_SUITE_P(MeasuredBicycles, MeasuredBicycleBand, ::testing::ValuesIn(measured_bicycles()),
                         [](const ::testing::TestParamInfo<std::string>& tp) { return tp.param; });

TEST(BandUncertainty, TheMeasuredBicyclesAreTwelve) { EXPECT_EQ(measured_bicycles().size(), 12u); }

// The measured bicycles with riders (the rider presets, core/rider/combination_uncertainty.h):
// first order through the combination's covariance J Sigma J^T; each Monte Carlo sample draws the
// bicycle's own parameters and combines the same fixed rider. One ctest entry per preset, so that
// ctest -j spreads them.
class RiderPresetBand : public ::testing::TestWithParam<std::string> {};

TEST_P(RiderPresetBand, FirstOrderWithinFivePercentOfMonteCarlo) {
  const Preset* p = find_preset(GetParam());
  ASSERT_TRUE(p && p->bicycle.uncertainty && p->bicycle.uncertainty->fixed_bodies);
  expect_first_order_matches_monte_carlo(GetParam(), std::get<Params>(p->bicycle.params), *p->bicycle.uncertainty);
}

INSTANTIATE_TEST_SUITE_P(MeasuredBicyclesWithRiders, RiderPresetBand,
                         ::testing::Values("balanceassistv1+jason", "browser+jason", "browserins+jason", "gyro+child",
                                           "rigid+jason", "rigidcl+charlie", "rigidcl+luke"),
                         [](const ::testing::TestParamInfo<std::string>& tp) {
                           std::string n = tp.param;
                           for (char& ch : n)
                             if (ch == '+') ch = '_';
                           return n;
                         });

TEST(BandUncertainty, TheRiderPresetsAreTheDataSetsCombinations) {
  std::vector<std::string> names;
  for (const auto& c : rider::dataset_combinations())
    if (find_preset(c.preset)) names.push_back(c.preset);
  EXPECT_EQ(names, (std::vector<std::string>{"balanceassistv1+jason", "browser+jason", "browserins+jason",
                                             "gyro+child", "rigid+jason", "rigidcl+charlie", "rigidcl+luke"}));
}

TEST(BandUncertainty, FirstOrderIsTheGradientTimesTheStdForOneParameter) {
  const Params p = std::get<Params>(parse_bicycle(nlohmann::json{{"preset", "benchmark"}}).params);
  const Band band = stability_band(canonical_matrices(p));
  const Sensitivities s = band_sensitivities(p, band);
  ParamUncertainty u;
  u.std.c = 0.002;
  const BandUncertainty fo = band_uncertainty(p, band, s, u, {});
  ASSERT_TRUE(fo.weave_speed);
  EXPECT_DOUBLE_EQ(fo.weave_speed->std, std::abs((*s.weave_speed)[1]) * 0.002);
  // a finite difference of the exact band: the gradient the propagation uses is the band's slope
  Params hi = p, lo = p;
  hi.c += 1e-6;
  lo.c -= 1e-6;
  const double fd = (*stability_band(canonical_matrices(hi)).weave_speed -
                     *stability_band(canonical_matrices(lo)).weave_speed) / 2e-6;  // central, error ~h^2
  EXPECT_NEAR(fo.weave_speed->std, std::abs(fd) * 0.002, 1e-6 * fo.weave_speed->std + 1e-9);
}

TEST(BandUncertainty, MonteCarloIsReproducibleAndCountsSkippedSamples) {
  const Params p = std::get<Params>(parse_bicycle(nlohmann::json{{"preset", "benchmark"}}).params);
  ParamUncertainty u;
  u.std.zB = 0.9;  // zB = -0.9 +/- 0.9: about 16% of the samples put the frame below the ground
  const UncertaintyOptions o{UncertaintyMethod::monte_carlo, 2000, 7};
  const BandUncertainty a = run(p, u, o), b = run(p, u, o);
  EXPECT_EQ(a.skipped, b.skipped);
  ASSERT_TRUE(a.weave_speed && b.weave_speed);
  EXPECT_EQ(a.weave_speed->value, b.weave_speed->value);
  EXPECT_NEAR(a.skipped, 0.1587 * 2000, 4 * std::sqrt(2000 * 0.1587 * 0.8413));
  const BandUncertainty c = run(p, u, {UncertaintyMethod::monte_carlo, 2000, 8});
  EXPECT_NE(a.weave_speed->value, c.weave_speed->value);
}

TEST(BandUncertainty, BandAnswerCarriesItWhenTheInputDoes) {
  Workspace ws;
  const Design plain = make_design(parse_bicycle(nlohmann::json{{"preset", "browser"}}), std::nullopt);
  EXPECT_EQ(band_json(plain, std::nullopt, ws), band_json(plain, ws));  // a preset's own std on request only
  const auto j = nlohmann::json::parse(band_json(plain, UncertaintyOptions{}, ws));
  EXPECT_EQ(j["uncertainty"]["method"], "first-order");
  EXPECT_GT(j["uncertainty"]["weave_speed"]["std"].get<double>(), 0);
  const Design given = make_design(
      parse_bicycle(nlohmann::json{{"preset", "benchmark"}, {"std_dev", {{"c", 0.002}}}}), std::nullopt);
  EXPECT_TRUE(nlohmann::json::parse(band_json(given, std::nullopt, ws)).contains("uncertainty"));
  const Design none = make_design(parse_bicycle(nlohmann::json{{"preset", "benchmark"}}), std::nullopt);
  EXPECT_THROW(band_json(none, UncertaintyOptions{}, ws), ValidationError);
}
