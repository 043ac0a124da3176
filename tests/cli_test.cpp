// The real bikestab executable: outputs and error paths.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_support.h"

namespace bikestab {
namespace {

using test::CliRun;

// Runs the CLI; stdout (and stderr when asked) captured.
CliRun run(const std::string& args, bool with_stderr = false) { return test::run_cli(args, with_stderr); }

TEST(Cli, BandJsonGivesThePublishedCriticalSpeeds) {
  const CliRun r = run("band --bike benchmark --json");
  ASSERT_EQ(r.status, 0);
  const auto j = nlohmann::json::parse(r.out);
  const auto ref = test::reference()["critical_speeds"];
  EXPECT_NEAR(j["weave_speed"].get<double>(), static_cast<double>(test::digits(ref["weave_speed"]["digits40"])),
              test::kPublished);
  EXPECT_NEAR(j["capsize_speed"].get<double>(), static_cast<double>(test::digits(ref["capsize_speed"]["digits40"])),
              test::kPublished);
  EXPECT_EQ(j["stable_intervals"].size(), 1u);
  EXPECT_EQ(j["description"], "self-stable from 4.2924 to 6.0243 m/s");
  EXPECT_TRUE(j["sensitivities"]["weave_speed"].contains("c"));
}

TEST(Cli, YellowrevBandIsUnboundedAndSaysSo) {
  const auto j = nlohmann::json::parse(run("band --bike yellowrev --json").out);
  EXPECT_TRUE(j["capsize_speed"].is_null());
  EXPECT_TRUE(j["stable_intervals"].back()[1].is_null());
  EXPECT_NE(j["description"].get<std::string>().find("no upper limit"), std::string::npos);
}

TEST(Cli, EigJsonHasFourLabelledEigenvalues) {
  const CliRun r = run("eig --bike benchmark --speed 5 --json");
  ASSERT_EQ(r.status, 0);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["speed"], 5.0);
  EXPECT_TRUE(j["stable"].get<bool>());
  ASSERT_EQ(j["eigenvalues"].size(), 4u);
  EXPECT_EQ(j["eigenvalues"][0]["mode"], "weave");
  EXPECT_NEAR(j["eigenvalues"][0]["re"].get<double>(), -0.77534188219584192547, test::kPublished);
}

TEST(Cli, SweepCsvAndJson) {
  const CliRun csv = run("sweep --bike benchmark --from 0 --to 10 --step 0.5 --csv");
  ASSERT_EQ(csv.status, 0);
  EXPECT_EQ(csv.out.rfind("speed,", 0), 0u);
  EXPECT_EQ(std::count(csv.out.begin(), csv.out.end(), '\n'), 22);
  const auto j = nlohmann::json::parse(run("sweep --bike benchmark --from 0 --to 10 --step 0.5 --json").out);
  EXPECT_EQ(j["speeds"].size(), 21u);
  EXPECT_EQ(j["modes"].size(), 4u);
}

TEST(Cli, MatricesAndPresets) {
  const auto m = nlohmann::json::parse(run("matrices --bike benchmark --json").out);
  EXPECT_EQ(m["M"][0][0], 80.81722);
  const auto p = nlohmann::json::parse(run("presets --json").out);
  EXPECT_GE(p.size(), 14u);
}

TEST(Cli, BadFileNamesTheFileAndTheField) {
  const std::string path = testing::TempDir() + "/bad_bike.json";
  auto params = test::reference()["parameters"];
  params["mB"] = -85;
  std::ofstream(path) << nlohmann::json{{"parameters", params}}.dump();
  const CliRun r = run("band --bike " + path, true);
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.out.find(path + ": mB = -85: must be > 0"), std::string::npos) << r.out;
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("eig --bike benchmark").status, 2);               // --speed missing
  EXPECT_EQ(run("eig --bike benchmark --speed fast").status, 2);  // not a number
  EXPECT_EQ(run("eig --bike nonesuch --speed 1").status, 2);      // neither preset nor file
  EXPECT_EQ(run("frobnicate").status, 2);
  const CliRun r = run("eig --bike benchmark --speed -1", true);
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.out.find("--speed = -1: speed must be a finite number of m/s in [0, 100]"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace bikestab
