// The bicycle files of BicycleParameters (core/files/bp_bicycle.h): every bicycle of its data set,
// read from its Benchmark.txt and computed from its Measured.txt, equals the peer's own numbers
// (tests/data/bicycleparameters_reference.json, made by tests/bicycleparameters_reference.py
// running moorepants/BicycleParameters e061bc9) to a relative 1e-9, their standard deviations to
// 1e-6; bad files are errors naming the file, the line and the rule.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/files/bp_bicycle.h"
#include "core/input.h"
#include "core/presets.h"
#include "core/steer_axis_inertia.h"
#include "tests/slurp.h"

namespace fs = std::filesystem;
using bikestab::Params;
using bikestab::ValidationError;
using namespace bikestab::files;

namespace {

using bikestab::test::slurp;

const nlohmann::json& reference() {
  static const nlohmann::json j = nlohmann::json::parse(slurp(BIKESTAB_TEST_DATA_DIR "/bicycleparameters_reference.json"));
  return j;
}

const fs::path kData = BIKESTAB_DATA_DIR "/bicycleparameters/bicycles";

void expect_equal(const UncertainParams& got, const nlohmann::json& ref, const std::string& what, bool check_std) {
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    const std::string n(bikestab::kParamNames[i]);
    const double v = ref.at(n)[0], s = ref.at(n)[1];
    EXPECT_LE(std::abs(got.value[i] - v), 1e-9 * std::abs(v)) << what << " " << n << " " << got.value[i] << " vs " << v;
    if (check_std) {
      EXPECT_LE(std::abs(got.std[i] - s), 1e-6 * s + 1e-300) << what << " std " << n << " " << got.std[i] << " vs " << s;
    }
  }
}

std::vector<bikestab::FieldError> errors_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ValidationError& e) {
    return e.errors();
  }
  return {};
}

}  // namespace

TEST(BicycleParametersFiles, EveryBenchmarkTxtEqualsThePeers) {
  int n = 0;
  for (const auto& [name, entry] : reference().at("bicycles").items()) {
    if (!entry.contains("benchmark")) continue;
    const fs::path p = kData / name / "Parameters" / (name + "Benchmark.txt");
    expect_equal(read_benchmark_txt(slurp(p), p.filename().string(), false), entry["benchmark"], name, true);
    if (name == "Tms") {  // the two-mass skate: frames without inertia break a rule
      const auto errs = errors_of([&] { read_benchmark_txt(slurp(p), "TmsBenchmark.txt"); });
      ASSERT_FALSE(errs.empty());
      EXPECT_EQ(errs[0].field, "TmsBenchmark.txt:12: IBxx");
    } else {
      expect_equal(read_benchmark_txt(slurp(p), p.filename().string()), entry["benchmark"], name + " (rules)", false);
    }
    ++n;
  }
  EXPECT_EQ(n, 12);
}

TEST(BicycleParametersFiles, EveryMeasuredTxtEqualsThePeers) {
  int n = 0;
  for (const auto& [name, entry] : reference().at("bicycles").items()) {
    if (!entry.contains("measured")) continue;
    const fs::path p = kData / name / "RawData" / (name + "Measured.txt");
    const UncertainParams got = read_measured_txt(slurp(p), p.filename().string());
    // The peer gives lam of a bicycle measured by perpendicular distances the standard deviation of
    // its Newton starting guess; its linear propagation is "measured_linear" (the .py explains).
    const bool abc = entry.contains("measured_linear");
    expect_equal(got, entry["measured"], name, !abc);
    if (abc) expect_equal(got, entry["measured_linear"], name + " (linear lam)", true);
    ++n;
  }
  EXPECT_EQ(n, 12);
}

TEST(BicycleParametersFiles, CovarianceDiagonalIsTheVariance) {
  const fs::path p = kData / "Browser" / "RawData" / "BrowserMeasured.txt";
  const UncertainParams got = read_measured_txt(slurp(p), "BrowserMeasured.txt");
  ASSERT_TRUE(got.covariance);
  for (std::size_t i = 0; i < Params::kCount; ++i)
    EXPECT_DOUBLE_EQ((*got.covariance)(long(i), long(i)), got.std[i] * got.std[i]);
  // lam and c share the head angle: correlated
  EXPECT_NE((*got.covariance)(1, 2), 0.0);
}

TEST(BicycleParametersFiles, BrowsersPitchInertiaIsRealisedAsInThePreset) {
  const UncertainParams b =
      read_benchmark_txt(slurp(kData / "Browser" / "Parameters" / "BrowserBenchmark.txt"), "BrowserBenchmark.txt");
  ASSERT_EQ(b.corrections.size(), 1u);
  EXPECT_EQ(b.corrections[0].name, "IByy");
  EXPECT_EQ(b.value.IByy, 1.3163960125);
  // core/presets/browser.json ships IByy = IBxx + IBzz, the nearest realisable value
  EXPECT_NEAR(b.realised.IByy, 1.286415801612, 1e-12);
  EXPECT_TRUE(bikestab::check(b.realised).empty());
  for (std::size_t i = 0; i < Params::kCount; ++i)
    if (i != 12) {
      EXPECT_EQ(b.realised[i], b.value[i]);
    }
}

TEST(BicycleParametersFiles, SilverMeasuredHasNoPendulumData) {
  const auto errs = errors_of([] {
    read_measured_txt(slurp(kData / "Silver" / "RawData" / "SilverMeasured.txt"), "SilverMeasured.txt");
  });
  ASSERT_FALSE(errs.empty());
  EXPECT_EQ(errs[0].field, "SilverMeasured.txt: g");
  EXPECT_EQ(errs[0].value, "missing");
}

TEST(BicycleParametersFiles, WrittenBenchmarkTxtReadsBackBitForBit) {
  const fs::path p = kData / "Browser" / "RawData" / "BrowserMeasured.txt";
  const UncertainParams a = read_measured_txt(slurp(p), "BrowserMeasured.txt");
  const UncertainParams b = read_benchmark_txt(write_benchmark_txt(a.value, &a.std), "Out.txt");
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    EXPECT_EQ(a.value[i], b.value[i]);
    EXPECT_EQ(a.std[i], b.std[i]);
  }
}

TEST(BicycleParametersFiles, FolderPrefersBenchmarkTxtLikeThePeer) {
  const std::string folder = BIKESTAB_DATA_DIR "/bicycleparameters";
  EXPECT_NE(read_bicycleparameters_folder(folder, "Browser", "--bike").file.find("BrowserBenchmark.txt"),
            std::string::npos);
  EXPECT_NE(read_bicycleparameters_folder(folder, "Gyro", "--bike").file.find("GyroMeasured.txt"), std::string::npos);
  EXPECT_NE(read_bicycleparameters_folder(folder, "Browser", "--bike", true).file.find("BrowserMeasured.txt"),
            std::string::npos);
  const auto errs = errors_of([&] { read_bicycleparameters_folder(folder, "Nope", "--bike"); });
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].field, "--bike");
}

TEST(BicycleParametersFiles, BadBenchmarkTxtNamesFileLineAndRule) {
  const std::string good = slurp(kData / "Browser" / "Parameters" / "BrowserBenchmark.txt");
  {  // unknown name on line 27
    const auto errs = errors_of([&] { read_benchmark_txt(good + "foo = 1\n", "X.txt"); });
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].field, "X.txt:27: foo");
    EXPECT_NE(errs[0].message.find("unknown name"), std::string::npos);
  }
  {  // a missing parameter
    std::string t = good;
    t.erase(t.find("mB ="), t.find('\n', t.find("mB =")) - t.find("mB =") + 1);
    const auto errs = errors_of([&] { read_benchmark_txt(t, "X.txt"); });
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].field, "X.txt: mB");
    EXPECT_EQ(errs[0].value, "missing");
  }
  {  // a malformed line
    const auto errs = errors_of([&] { read_benchmark_txt(good + "w 1.0\n", "X.txt"); });
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].field, "X.txt:27");
  }
  {  // a physical rule: mass centre below the ground
    std::string t = good;
    t.replace(t.find("zB = -"), 6, "zB = ");
    const auto errs = errors_of([&] { read_benchmark_txt(t, "X.txt"); });
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].field, "X.txt:25: zB");
  }
}

TEST(BicycleParametersFiles, BadMeasuredTxtNamesFileLineAndRule) {
  const std::string good = slurp(kData / "Browser" / "RawData" / "BrowserMeasured.txt");
  {  // a period of zero
    std::string t = good;
    t.replace(t.find("TcB1 = 1.71730688911"), 20, "TcB1 = 0");
    const auto errs = errors_of([&] { read_measured_txt(t, "M.txt"); });
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].field, "M.txt:38: TcB1");
    EXPECT_EQ(errs[0].message, "a period must be positive");
  }
  {  // an unknown name
    const auto errs = errors_of([&] { read_measured_txt(good + "zz = 1\n", "M.txt"); });
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_NE(errs[0].field.find("M.txt:"), std::string::npos);
    EXPECT_NE(errs[0].field.find(": zz"), std::string::npos);
  }
  {  // a missing orientation period
    std::string t = good;
    t.erase(t.find("TtH2"), t.find('\n', t.find("TtH2")) - t.find("TtH2") + 1);
    const auto errs = errors_of([&] { read_measured_txt(t, "M.txt"); });
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].field, "M.txt: TtH2");
  }
}

// ---- The front frame's inertia about the steer axis (core/steer_axis_inertia.h) ----

TEST(SteerAxisInertia, RoundTripsEveryPresetExactly) {
  int n = 0;
  for (const auto& preset : bikestab::presets()) {
    const Params* p = preset.bicycle.benchmark();
    if (!p) continue;
    const bikestab::SteerAxisInertia s = bikestab::steer_axis_inertia(*p);
    Params q = *p;
    q.IHxx = q.IHxz = q.IHzz = -1;
    bikestab::apply_steer_axis_inertia(q, s);
    EXPECT_NEAR(q.IHxx, p->IHxx, 1e-14) << preset.name;
    EXPECT_NEAR(q.IHxz, p->IHxz, 1e-14) << preset.name;
    EXPECT_NEAR(q.IHzz, p->IHzz, 1e-14) << preset.name;
    ++n;
  }
  EXPECT_GT(n, 10);
}

TEST(SteerAxisInertia, AgreesWithAnIndependentProjection) {
  // The moment about a line = u^T I_G u + m (distance)^2: the benchmark's own tensor projected on
  // the steer axis direction, and the distance from a point of the axis, computed separately.
  const Params p = std::get<Params>(bikestab::parse_bicycle(nlohmann::json{{"preset", "benchmark"}}).params);
  const double ux = std::sin(p.lam), uz = std::cos(p.lam);
  const double IGuu = ux * ux * p.IHxx + 2 * ux * uz * p.IHxz + uz * uz * p.IHzz;
  const double rx = p.xH - (p.w + p.c), rz = p.zH;        // from the trail point on the ground
  const double along = rx * ux + rz * uz;                 // component along the axis
  const double d2 = rx * rx + rz * rz - along * along;    // Pythagoras
  EXPECT_NEAR(bikestab::steer_axis_inertia(p).I_steer_axis, IGuu + p.mH * d2, 1e-14);
  // the moment about x_s: x_s^T I x_s
  const double xs = std::cos(p.lam), zs = -std::sin(p.lam);
  EXPECT_NEAR(bikestab::steer_axis_inertia(p).I_perp, xs * xs * p.IHxx + 2 * xs * zs * p.IHxz + zs * zs * p.IHzz, 1e-14);
}

TEST(SteerAxisInertia, IsABicycleInputAndItsErrorsNameTheField) {
  const Params p = std::get<Params>(bikestab::parse_bicycle(nlohmann::json{{"preset", "benchmark"}}).params);
  const bikestab::SteerAxisInertia s = bikestab::steer_axis_inertia(p);
  nlohmann::json params = bikestab::params_to_json(p);
  params.erase("IHxx");
  params.erase("IHxz");
  params.erase("IHzz");
  const nlohmann::json j = {{"parameters", params},
                            {"front_frame_steer_axis",
                             {{"I_steer_axis", s.I_steer_axis}, {"I_perp", s.I_perp}, {"I_product", s.I_product}}}};
  const Params q = std::get<Params>(bikestab::parse_bicycle(j).params);
  EXPECT_NEAR(q.IHxx, p.IHxx, 1e-14);
  EXPECT_NEAR(q.IHxz, p.IHxz, 1e-14);
  EXPECT_NEAR(q.IHzz, p.IHzz, 1e-14);
  nlohmann::json bad = j;
  bad["front_frame_steer_axis"]["I_steer_axis"] = 0.0;
  const auto errs = errors_of([&] { bikestab::parse_bicycle(bad, "bicycle"); });
  ASSERT_FALSE(errs.empty());
  bool named = false;
  for (const auto& e : errs) named = named || e.field == "bicycle.front_frame_steer_axis.I_steer_axis";
  EXPECT_TRUE(named);
}
