// Exact stability bands, critical speeds and their sensitivities.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "core/input.h"
#include "core/stability.h"
#include "test_support.h"

namespace bikestab {
namespace {

using test::digits;
using test::kPublished;

// Stability by a second algorithm: Eigen's general eigensolver on the 4x4 state matrix.
bool stable_by_eigensolver(const Canonical& m, double v) {
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  const Eigen::Matrix2d Minv = m.M.inverse();
  A.block<2, 2>(0, 2) = Eigen::Matrix2d::Identity();
  A.block<2, 2>(2, 0) = -Minv * (m.g * m.K0 + v * v * m.K2);
  A.block<2, 2>(2, 2) = -Minv * (v * m.C1);
  Eigen::EigenSolver<Eigen::Matrix4d> es(A, false);
  return (es.eigenvalues().real().array() < 0).all();
}

bool inside(const Band& b, double v) {
  for (const auto& iv : b.stable_intervals)
    if (v > iv.lo && (!iv.hi || v < *iv.hi)) return true;
  return false;
}

double distance_to_edge(const Band& b, double v) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& iv : b.stable_intervals) {
    d = std::min(d, std::abs(v - iv.lo));
    if (iv.hi) d = std::min(d, std::abs(v - *iv.hi));
  }
  return d;
}

// The exact band against an eigenvalue scan (the scan is only the check, never the method).
void expect_band_matches_scan(const Params& p, const std::string& what) {
  const Canonical m = canonical_matrices(p);
  const Band b = stability_band(m);
  for (double v = 0.005; v < 30; v += 0.01) {
    if (distance_to_edge(b, v) < 1e-6) continue;
    EXPECT_EQ(inside(b, v), stable_by_eigensolver(m, v)) << what << " at v=" << v;
  }
}

TEST(Band, BenchmarkCriticalSpeedsMatchFortyDigitValues) {
  const auto ref = test::reference()["critical_speeds"];
  const Band b = stability_band(canonical_matrices(test::preset("benchmark")));
  ASSERT_TRUE(b.weave_speed && b.capsize_speed && b.weave_birth_speed);
  EXPECT_NEAR(*b.weave_speed, static_cast<double>(digits(ref["weave_speed"]["digits40"])), kPublished);
  EXPECT_NEAR(*b.capsize_speed, static_cast<double>(digits(ref["capsize_speed"]["digits40"])), kPublished);
  EXPECT_NEAR(*b.weave_birth_speed, static_cast<double>(digits(ref["weave_pair_birth_speed_v_d"]["digits40"])),
              kPublished);
  ASSERT_EQ(b.stable_intervals.size(), 1u);
  EXPECT_EQ(b.stable_intervals[0].lo, *b.weave_speed);
  EXPECT_EQ(*b.stable_intervals[0].hi, *b.capsize_speed);
  ASSERT_EQ(b.crossings.size(), 2u);
  EXPECT_EQ(b.crossings[0].mode, Mode::weave);
  EXPECT_TRUE(b.crossings[0].becomes_stable);
  EXPECT_EQ(b.crossings[1].mode, Mode::capsize);
  EXPECT_FALSE(b.crossings[1].becomes_stable);
}

// Every band edge of every preset: stable just inside, unstable just outside (by eigenvalues).
TEST(Band, EveryPresetEdgeIsConfirmedByEigenvaluesEitherSide) {
  for (const auto& p : presets()) {
    if (!p.bicycle.benchmark()) continue;
    const Canonical m = canonical_matrices(*p.bicycle.benchmark());
    const Band b = stability_band(m);
    EXPECT_FALSE(b.stable_intervals.empty()) << p.name << " has no stable speed";
    for (const auto& iv : b.stable_intervals) {
      const double h = 1e-7;
      EXPECT_TRUE(stable_by_eigensolver(m, iv.lo * (1 + h))) << p.name << " just above " << iv.lo;
      EXPECT_FALSE(stable_by_eigensolver(m, iv.lo * (1 - h))) << p.name << " just below " << iv.lo;
      if (iv.hi) {
        EXPECT_TRUE(stable_by_eigensolver(m, *iv.hi * (1 - h))) << p.name << " just below " << *iv.hi;
        EXPECT_FALSE(stable_by_eigensolver(m, *iv.hi * (1 + h))) << p.name << " just above " << *iv.hi;
      }
    }
  }
}

TEST(Band, EveryPresetMatchesAnEigenvalueScan) {
  for (const auto& p : presets())
    if (p.bicycle.benchmark()) expect_band_matches_scan(*p.bicycle.benchmark(), p.name);
}

TEST(Band, YellowrevHasNoCapsizeSpeedAndAnUnboundedLastInterval) {
  const Band b = stability_band(canonical_matrices(test::preset("yellowrev")));
  EXPECT_FALSE(b.capsize_speed);
  ASSERT_TRUE(b.weave_speed);
  ASSERT_FALSE(b.stable_intervals.empty());
  EXPECT_FALSE(b.stable_intervals.back().hi);
  EXPECT_EQ(b.stable_intervals.back().lo, *b.weave_speed);
}

TEST(Band, NegativeTrailIsNeverSelfStable) {
  Params p = test::preset("benchmark");
  p.c = -0.05;
  const Band b = stability_band(canonical_matrices(p));
  EXPECT_TRUE(b.stable_intervals.empty());
  expect_band_matches_scan(p, "benchmark with c = -0.05");
}

// Random realisable designs around the measured bicycles: the exact band agrees with the scan,
// including designs with several stable intervals or none (counted, and required to occur).
TEST(Band, RandomDesignsMatchAnEigenvalueScan) {
  std::mt19937_64 rng(20261214);
  std::vector<const Preset*> bases;
  for (const auto& p : presets())
    if (p.bicycle.benchmark()) bases.push_back(&p);
  int none = 0, several = 0, tested = 0;
  for (int trial = 0; trial < 4000 && tested < 150; ++trial) {
    Params p = *bases[trial % bases.size()]->bicycle.benchmark();
    std::uniform_real_distribution<double> scale(0.6, 1.4);
    for (std::size_t i = 0; i < Params::kCount; ++i)
      if (kParamNames[i] != "g") p[i] *= scale(rng);
    p.c = std::uniform_real_distribution<double>(-0.05, 0.25)(rng);
    if (!check(p).empty()) continue;
    const Band b = stability_band(canonical_matrices(p));
    none += b.stable_intervals.empty();
    several += b.stable_intervals.size() > 1;
    expect_band_matches_scan(p, "random design " + std::to_string(trial));
    ++tested;
  }
  EXPECT_EQ(tested, 150);
  EXPECT_GT(none, 0);
  RecordProperty("designs_without_band", none);
  RecordProperty("designs_with_several_intervals", several);
}

// d(critical speed)/dp by implicit differentiation against central finite differences of the
// whole band computation. With h = 1e-6 |p| the truncation error is O(h^2), ~1e-12 relative,
// and the rounding error is about (speed accuracy 1e-14 m/s) / h. The tolerance is 1e-6
// relative plus that rounding bound: far above both errors, far below any formula error.
TEST(Band, SensitivitiesMatchCentralFiniteDifferences) {
  for (const char* name : {"benchmark", "browser", "yellowrev", "pista"}) {
    const Params p0 = test::preset(name);
    const Band b0 = stability_band(canonical_matrices(p0));
    const Sensitivities s = band_sensitivities(p0, b0);
    ASSERT_TRUE(s.weave_speed) << name;
    EXPECT_EQ(s.capsize_speed.has_value(), b0.capsize_speed.has_value()) << name;
    for (std::size_t i = 0; i < Params::kCount; ++i) {
      const double h = 1e-6 * std::max(1e-3, std::abs(p0[i]));
      Params lo = p0, hi = p0;
      lo[i] -= h;
      hi[i] += h;
      const Band bl = stability_band(canonical_matrices(lo)), bh = stability_band(canonical_matrices(hi));
      const double rounding = 1e-14 / h;
      const double fd_w = (*bh.weave_speed - *bl.weave_speed) / (2 * h);
      EXPECT_NEAR((*s.weave_speed)[i], fd_w, 1e-6 * std::abs(fd_w) + rounding)
          << name << " d(weave)/d" << kParamNames[i];
      if (s.capsize_speed) {
        const double fd_c = (*bh.capsize_speed - *bl.capsize_speed) / (2 * h);
        EXPECT_NEAR((*s.capsize_speed)[i], fd_c, 1e-6 * std::abs(fd_c) + rounding)
            << name << " d(capsize)/d" << kParamNames[i];
      }
    }
  }
}

TEST(Band, SkateWithZeroRadiusWheelsIsAnalysed) {
  const Params p = test::skate();
  ASSERT_TRUE(check(p).empty());
  expect_band_matches_scan(p, "two-mass skate");
}

}  // namespace
}  // namespace bikestab

namespace bikestab {
namespace {

// Designs with two stable intervals (one of them 5 mm/s wide): every edge confirmed by
// eigenvalues either side, and the whole band by the scan.
TEST(Band, DesignsWithSeveralStableIntervals) {
  std::ifstream in(std::string(BIKESTAB_TEST_DATA_DIR) + "/several_bands.json");
  const auto designs = nlohmann::json::parse(in)["designs"];
  ASSERT_EQ(designs.size(), 2u);
  for (const auto& d : designs) {
    const Params p = std::get<Params>(parse_bicycle({{"parameters", d["parameters"]}}).params);
    ASSERT_TRUE(check(p).empty());
    const Canonical m = canonical_matrices(p);
    const Band b = stability_band(m);
    ASSERT_EQ(b.stable_intervals.size(), 2u);
    EXPECT_FALSE(b.stable_intervals[1].hi);
    for (const auto& iv : b.stable_intervals) {
      const double h = 1e-8;
      EXPECT_TRUE(stable_by_eigensolver(m, iv.lo * (1 + h)));
      EXPECT_FALSE(stable_by_eigensolver(m, iv.lo * (1 - h)));
      if (iv.hi) {
        EXPECT_TRUE(stable_by_eigensolver(m, *iv.hi * (1 - h)));
        EXPECT_FALSE(stable_by_eigensolver(m, *iv.hi * (1 + h)));
      }
    }
    expect_band_matches_scan(p, "several-band design");
  }
}

}  // namespace
}  // namespace bikestab
