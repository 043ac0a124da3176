// The Yeadon rider (core/rider/): the human's mass, mass centre and inertia against the yeadon
// package, every rider+bicycle combination of the BicycleParameters data set against
// BicycleParameters' Bicycle.add_rider (reCalc=True: the rider computed by yeadon, not read from a
// shipped file), and bad files. The reference is tests/data/rider_reference.json, written by
// tests/rider/gen_rider_reference.py from the peers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/input.h"
#include "core/presets.h"
#include "core/rider/dataset.h"
#include "core/canonical.h"
#include "core/stability.h"

using namespace bikestab;
using namespace bikestab::rider;
using nlohmann::json;

namespace {

const json& reference() {
  static const json j = [] {
    std::ifstream in(BIKESTAB_TEST_DATA_DIR "/rider_reference.json");
    return json::parse(in);
  }();
  return j;
}

Configuration config_of(const json& j) {
  Configuration c;
  for (const auto& [k, v] : j.items()) c[k] = v.get<double>();
  return c;
}

// |a - b| <= tol * scale, scale the largest magnitude of the reference vector or tensor (a mass
// centre component that is 0 by symmetry is compared on the scale of the others).
constexpr double kRel = 1e-9;

std::vector<FieldError> errors_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ValidationError& e) {
    return e.errors();
  }
  return {};
}

std::string lower_name(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

std::string cfg_text(const Configuration& c) {
  std::string s;
  for (std::size_t i = 0; i < kConfigurationNames.size(); ++i)
    s += std::string(kConfigurationNames[i]) + ": " + format_number(c.angles[i]) + "\n";
  return s;
}

}  // namespace

TEST(Yeadon, EveryRiderEqualsTheYeadonPackage) {
  int n = 0;
  for (const auto& h : reference()["humans"]) {
    const std::string rider = h["rider"];
    SCOPED_TRACE(rider + " " + h["cfg"].dump());
    const auto r = dataset_rider(rider);
    ASSERT_TRUE(r);
    Configuration cfg;
    if (h["cfg"] == "test")
      cfg = config_of(reference()["test_cfg"]);
    else if (h["cfg"].is_string()) {
      const std::string path = "riders/" + rider + "/RawData/" + h["cfg"].get<std::string>();
      cfg = read_configuration(*dataset_text(path), path);
    }
    const Human human(r->measurements);
    const auto body = human.body(cfg);
    EXPECT_NEAR(body.mass, h["mass"].get<double>(), kRel * h["mass"].get<double>());
    double com_scale = 0, i_scale = 0;
    for (int i = 0; i < 3; ++i) {
      com_scale = std::max(com_scale, std::abs(h["com"][i].get<double>()));
      for (int k = 0; k < 3; ++k) i_scale = std::max(i_scale, std::abs(h["inertia"][i][k].get<double>()));
    }
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(body.com[i], h["com"][i].get<double>(), kRel * com_scale) << "com " << i;
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(body.inertia(i, k), h["inertia"][i][k].get<double>(), kRel * i_scale) << "I" << i << k;
    }
    ++n;
  }
  EXPECT_EQ(n, 22);  // 7 riders in the zero configuration and a test one with every angle, and 8 CFG files
}

TEST(Yeadon, MassIsTheMeasuredTotalMass) {
  const auto r = dataset_rider("jason");
  ASSERT_TRUE(r);
  EXPECT_NEAR(Human(r->measurements).body({}).mass, 83.5, 1e-12 * 83.5);
}

// The corrected variant differs from the package only where the package slips (cone mass
// centres, the direction of the inertia rotation): same mass; in the zero configuration (no
// rotation) the same inertia about the same axes up to the mass-centre shift.
TEST(Yeadon, CorrectedVariantKeepsMassAndDiffersInTheSlips) {
  const auto r = dataset_rider("jason");
  const Human pkg(r->measurements), cor(r->measurements, DensitySet::dempster, true, YeadonVariant::corrected);
  const auto a = pkg.body({}), b = cor.body({});
  EXPECT_NEAR(a.mass, b.mass, 1e-12 * a.mass);
  EXPECT_GT((a.com - b.com).norm(), 1e-4);  // the cones' centres moved (m)
  // A body rotated as a whole by the somersault: the corrected inertia is R I0 R^T of the
  // unrotated one (the package's is R^T I0 R).
  Configuration c;
  c["somersault"] = 0.4;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_LT((cor.body(c).inertia - R * b.inertia * R.transpose()).norm(), 1e-12 * b.inertia.norm());
  EXPECT_LT((cor.body(c).com - R * b.com).norm(), 1e-15);
}

TEST(RiderOnBicycle, EveryCombinationEqualsBicycleParametersAddRider) {
  int n = 0;
  for (const auto& c : reference()["combos"]) {
    const std::string bike = c["bicycle"], rider = c["rider"];
    SCOPED_TRACE(rider + " on " + bike);
    const auto b = dataset_bicycle(bike);
    const auto r = dataset_rider(rider);
    ASSERT_TRUE(b && r);
    ASSERT_TRUE(b->benchmark);
    const Params own = *b->benchmark;
    // A Benchmark.txt is read as printed; a bicycle with only a Measured.txt (Gyro, Rigidcl,
    // Stratos) is computed by core/files/bp_bicycle.h, to 1e-9 of BicycleParameters' own
    // computation (tests/bicycleparameters_test.cpp).
    const bool printed = dataset_text("bicycles/" + bike + "/Parameters/" + bike + "Benchmark.txt").has_value();
    const double tol = printed ? 1e-12 : 1e-9;
    for (std::size_t i = 0; i < Params::kCount; ++i)
      ASSERT_NEAR(own[i], c["bicycle_parameters"][kParamNames[i]].get<double>(),
                  tol * std::abs(c["bicycle_parameters"][kParamNames[i]].get<double>()))
          << kParamNames[i];
    std::string cfg_path;
    for (const auto& [bk, path] : r->cfg_files)
      if (bk == bike) cfg_path = path;
    const Configuration cfg = read_configuration(*dataset_text(cfg_path), cfg_path);
    const Human human(r->measurements);
    if (bike == "Stratos" && rider == "Jason") {
      // Jason cannot reach the Stratos's handlebars: BicycleParameters' fsolve stops without
      // converging (ier 4, "not making good progress") and returns a posture with the elbow bent
      // the wrong way (A1A2extension > 0, outside Yeadon's [-pi, 0]); bikestab refuses it.
      EXPECT_GT(c["configuration"]["A1A2extension"].get<double>(), 0);
      try {
        place_rider(human, cfg, b->geometry, own, b->handlebar_field);
        ADD_FAILURE() << "placed a rider who cannot reach the handlebars";
      } catch (const ValidationError& e) {
        EXPECT_EQ(e.errors()[0].field, "bicycles/Stratos/RawData/StratosMeasured.txt:36: LhbF");
      }
      EXPECT_EQ(find_preset("stratos+jason"), nullptr);
      ++n;
      continue;
    }
    const PlacedRider placed = place_rider(human, cfg, b->geometry, own, "test");
    // the solved joints
    for (const auto& name : {"PJ1extension", "J1J2flexion", "CA1extension", "CA1adduction", "CA1rotation",
                             "A1A2extension", "CB1abduction"})
      EXPECT_NEAR(placed.configuration[name], c["configuration"][name].get<double>(), 1e-9) << name;
    const Params p = add_rider(own, placed);
    for (std::size_t i = 0; i < Params::kCount; ++i) {
      const double want = c["parameters"][kParamNames[i]];
      EXPECT_NEAR(p[i], want, kRel * std::abs(want)) << kParamNames[i];
    }
    // the preset
    const Preset* pre = find_preset(lower_name(bike) + "+" + lower_name(rider));
    ASSERT_NE(pre, nullptr);
    for (std::size_t i = 0; i < Params::kCount; ++i) EXPECT_EQ((*pre->bicycle.benchmark())[i], p[i]);
    // then its band: the weave and capsize speeds of BicycleParameters' eigenvalues (a scan and
    // brentq on max Re, run_peer.py) for the same parameters
    const Band band = stability_band(canonical_matrices(p));
    ASSERT_TRUE(band.weave_speed && band.capsize_speed);
    EXPECT_NEAR(*band.weave_speed, c["weave_speed"].get<double>(), 1e-9 * c["weave_speed"].get<double>());
    EXPECT_NEAR(*band.capsize_speed, c["capsize_speed"].get<double>(), 1e-9 * c["capsize_speed"].get<double>());
    ++n;
  }
  EXPECT_EQ(n, 8);
}

// ---- bad files: the file, the line and the rule ----

namespace {

std::string jason_meas() {
  return std::string(*dataset_text("riders/Jason/RawData/JasonYeadonMeas.txt"));
}

std::string replace_line(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

int line_of(const std::string& text, const std::string& what) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(text.find(what)), '\n'));
}

}  // namespace

TEST(YeadonFiles, MissingMalformedUnknownAndNonPositiveLines) {
  auto e = errors_of([&] { read_measurements(replace_line(jason_meas(), "Ls1L: 17.6\n", ""), "M.txt"); });
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "M.txt: Ls1L");
  EXPECT_EQ(e[0].value, "missing");

  std::string t = replace_line(jason_meas(), "Ls1L: 17.6", "Ls1L 17.6");
  e = errors_of([&] { read_measurements(t, "M.txt"); });
  ASSERT_EQ(e.size(), 2u);  // the malformed line, and so the measurement is missing
  EXPECT_EQ(e[0].field, "M.txt:" + std::to_string(line_of(t, "Ls1L 17.6")));
  EXPECT_NE(e[0].message.find("name: value"), std::string::npos);

  t = replace_line(jason_meas(), "Ls1L: 17.6", "Ls1L: 17.6\nLs9L: 3");
  e = errors_of([&] { read_measurements(t, "M.txt"); });
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "M.txt:" + std::to_string(line_of(t, "Ls9L")) + ": Ls9L");
  EXPECT_NE(e[0].message.find("unknown name"), std::string::npos);

  t = replace_line(jason_meas(), "Ls1L: 17.6", "Ls1L: -17.6");
  e = errors_of([&] { read_measurements(t, "M.txt"); });
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "M.txt:" + std::to_string(line_of(t, "Ls1L")) + ": Ls1L");
  EXPECT_NE(e[0].message.find("positive"), std::string::npos);

  t = replace_line(jason_meas(), "Ls1L: 17.6", "Ls1L: abc");
  e = errors_of([&] { read_measurements(t, "M.txt"); });
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].field, "M.txt:" + std::to_string(line_of(t, "Ls1L")) + ": Ls1L");
  EXPECT_EQ(e[0].message, "must be a finite number");

  e = errors_of([&] { read_measurements(replace_line(jason_meas(), "measurementconversionfactor :  .01", ""), "M.txt"); });
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "M.txt: measurementconversionfactor");
}

TEST(YeadonFiles, ConfigurationNamesAndRanges) {
  Configuration c;
  std::string t = cfg_text(c);
  EXPECT_NO_THROW(read_configuration(t, "C.txt"));
  // the package's older name is accepted
  EXPECT_NO_THROW(read_configuration(replace_line(t, "somersault:", "somersalt:"), "C.txt"));
  auto e = errors_of([&] { read_configuration(replace_line(t, "tilt: 0\n", ""), "C.txt"); });
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "C.txt: tilt");
  e = errors_of([&] { read_configuration(replace_line(t, "J1J2flexion: 0", "J1J2flexion: -0.5"), "C.txt"); });
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "C.txt:20: J1J2flexion");
  EXPECT_NE(e[0].message.find("range"), std::string::npos);
  e = errors_of([&] { read_configuration(t + "elbowspin: 0.1\n", "C.txt"); });
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "C.txt:22: elbowspin");
}

TEST(RiderOnBicycle, ARiderThatCannotReachTheHandlebarsNamesTheHandlebarLine) {
  std::string measured(*dataset_text("bicycles/Browser/RawData/BrowserMeasured.txt"));
  const std::string far = replace_line(measured, "LhbF = 0.8930", "LhbF = 2.8930");
  const auto j = nlohmann::json{{"preset", "browser"}, {"rider", {{"preset", "jason"}, {"measured", far}}}};
  FieldErrors errors;
  EXPECT_FALSE(read_bicycle(j, "bicycle", errors));
  std::vector<FieldError> e;
  try {
    errors.throw_if_any();
  } catch (const ValidationError& v) {
    e = v.errors();
  }
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "bicycle.rider.measured:" + std::to_string(line_of(far, "LhbF")) + ": LhbF");
  EXPECT_NE(e[0].message.find("cannot reach the handlebars"), std::string::npos) << e[0].message;
}

TEST(RiderOnBicycle, JsonRiderOnAPresetEqualsTheDataSetPreset) {
  // Browser's preset moves IByy to a realisable value (core/presets/browser.json); the rider
  // preset starts from the Benchmark.txt. Every other parameter is the same.
  const auto b = parse_bicycle(nlohmann::json{{"preset", "rigid"}, {"rider", {{"preset", "jason"}}}});
  const Preset* pre = find_preset("rigid+jason");
  ASSERT_NE(pre, nullptr);
  for (std::size_t i = 0; i < Params::kCount; ++i)
    EXPECT_EQ((*b.benchmark())[i], (*pre->bicycle.benchmark())[i]) << kParamNames[i];
  // the same rider from the text of its files
  const auto c = parse_bicycle(nlohmann::json{
      {"preset", "rigid"},
      {"rider",
       {{"yeadon_meas", jason_meas()},
        {"yeadon_cfg", std::string(*dataset_text("riders/Jason/RawData/JasonRigidYeadonCFG.txt"))}}}});
  for (std::size_t i = 0; i < Params::kCount; ++i)
    EXPECT_EQ((*c.benchmark())[i], (*pre->bicycle.benchmark())[i]) << kParamNames[i];
}
