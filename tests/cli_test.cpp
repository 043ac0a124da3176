// The real bikestab executable: outputs and error paths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/design_key.h"
#include "core/input.h"
#include "core/pipeline.h"
#include "test_support.h"

namespace bikestab {
namespace {

using test::CliRun;

// Runs the CLI; stdout (and stderr when asked) captured.
CliRun run(const std::string& args, bool with_stderr = false) {
  return test::run_cli(args, with_stderr);
}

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
  EXPECT_NE(r.out.find(path + ": parameters.mB = -85: must be > 0"), std::string::npos) << r.out;
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("eig --bike benchmark").status, 2);               // --speed missing
  EXPECT_EQ(run("eig --bike benchmark --speed fast").status, 2);  // not a number
  EXPECT_EQ(run("frobnicate").status, 2);
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("band --bike benchmark --json --csv").status, 2);  // one or the other
  EXPECT_EQ(run("band --bike benchmark surplus").status, 2);
  EXPECT_EQ(run("serve --port 70000").status, 2);
  const CliRun r = run("eig --bike benchmark --speed -1", true);
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.out.find("--speed = -1: speed must be a finite number of m/s in [0, 100]"), std::string::npos) << r.out;
  // Neither a preset nor a file: an unknown preset, invalid input like any other (the input
  // boundary's rule, as in the API).
  const CliRun unknown = run("eig --bike nonesuch --speed 1", true);
  EXPECT_EQ(unknown.status, 3);
  EXPECT_NE(unknown.out.find("--bike = \"nonesuch\": unknown preset"), std::string::npos) << unknown.out;
  const CliRun missing = run("band --bike no/such/file.json", true);
  EXPECT_EQ(missing.status, 3);
  EXPECT_NE(missing.out.find("--bike = \"no/such/file.json\": no such file"), std::string::npos) << missing.out;
}

TEST(Cli, MistakesOfSeveralFlagsAreReportedTogether) {
  const CliRun r = run("eig --bike nonesuch --speed -1 --model fast", true);
  EXPECT_EQ(r.status, 3);
  for (const char* line :
       {"--bike = \"nonesuch\"", "--model = \"fast\": must be \"closed-form\" or \"multibody\"", "--speed = -1"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
}

TEST(Cli, UnknownFlagIsNamedWithTheNearestKnownOne) {
  const CliRun r = run("band --bik benchmark", true);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("unknown option --bik (did you mean --bike?)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bikestab band --help"), std::string::npos) << r.out;
  const CliRun json = run("sweep --bike benchmark --from 0 --to 1 --step 0.5 --jsno", true);
  EXPECT_EQ(json.status, 2);
  EXPECT_NE(json.out.find("unknown option --jsno (did you mean --json?)"), std::string::npos) << json.out;
  const CliRun far = run("band --bike benchmark --frobnicate", true);
  EXPECT_EQ(far.status, 2);
  EXPECT_NE(far.out.find("unknown option --frobnicate"), std::string::npos) << far.out;
  EXPECT_EQ(far.out.find("did you mean"), std::string::npos) << far.out;
  const CliRun cmd = run("bnad --bike benchmark", true);
  EXPECT_EQ(cmd.status, 2);
  EXPECT_NE(cmd.out.find("unknown command 'bnad' (did you mean band?)"), std::string::npos) << cmd.out;
}

TEST(Cli, HelpForTheProgramAndEveryCommand) {
  const CliRun top = run("--help");
  EXPECT_EQ(top.status, 0);
  for (const char* cmd : {"presets", "eig", "band", "sweep", "matrices", "convert", "serve", "study"})
    EXPECT_NE(top.out.find(std::string("  ") + cmd + " "), std::string::npos) << cmd << "\n" << top.out;
  const std::vector<std::pair<std::string, std::vector<std::string>>> flags = {
      {"presets", {"--json", "--csv"}},
      {"eig", {"--bike", "--model", "--speed", "--json", "--csv"}},
      {"band", {"--bike", "--model", "--json", "--csv"}},
      {"sweep", {"--bike", "--model", "--from", "--to", "--step", "--json", "--csv"}},
      {"matrices", {"--bike", "--model", "--json", "--csv"}},
      {"convert", {"--bike", "--to", "--json", "--csv"}},
      {"serve",
       {"--host", "--port", "--db", "--threads", "--web", "--cache-rows", "--cache-bytes", "--max-studies",
        "--max-db-bytes", "--token-file", "--allow-host", "--cors-origin"}},
      {"study", {"run", "list", "show", "delete"}},
      {"study run", {"SPEC", "--db", "--json"}},
      {"study list", {"--db", "--json", "--csv"}},
      {"study show", {"ID", "--db", "--json"}},
      {"study delete", {"ID", "--db"}},
  };
  for (const auto& [cmd, names] : flags) {
    const CliRun r = run(cmd + " --help");
    EXPECT_EQ(r.status, 0) << cmd;
    EXPECT_NE(r.out.find("Usage: bikestab " + cmd), std::string::npos) << r.out;
    for (const auto& n : names) EXPECT_NE(r.out.find(n), std::string::npos) << cmd << ": " << n << "\n" << r.out;
  }
}

TEST(Cli, VersionNamesTheProgramAndTheEngine) {
  const CliRun r = run("--version");
  EXPECT_EQ(r.status, 0);
  const std::string engine(engine_version());
  const std::string project = engine.substr(0, engine.find('+'));  // the engine's version starts with it
  EXPECT_EQ(r.out, "bikestab " + project + "\nengine " + engine + "\n");
}

TEST(Cli, JsonIsThePipelinesTextByteForByte) {
  FieldErrors errors;
  const Design d = make_design(*read_preset_name("benchmark", "", errors), std::nullopt);
  Workspace ws;
  EXPECT_EQ(run("band --bike benchmark --json").out, band_json(d, ws) + "\n");
  EXPECT_EQ(run("eig --bike benchmark --speed 5 --json").out, eigenvalues_json(d, 5, ws) + "\n");
  EXPECT_EQ(run("matrices --bike benchmark --json").out, matrices_json(d, ws) + "\n");
  const std::vector<double> speeds = {0, 0.5, 1};
  EXPECT_EQ(run("sweep --bike benchmark --from 0 --to 1 --step 0.5 --json").out, sweep_json(d, speeds, ws) + "\n");
}

TEST(Cli, BandCsvHoldsTheCriticalSpeedsAndTheirSensitivities) {
  const CliRun r = run("band --bike benchmark --csv");
  ASSERT_EQ(r.status, 0);
  std::istringstream in(r.out);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 2 + Params::kCount) << r.out;
  EXPECT_EQ(lines[0], "quantity,weave_speed,capsize_speed");
  const auto j = nlohmann::json::parse(run("band --bike benchmark --json").out);
  EXPECT_EQ(lines[1], "speed," + format_number(j["weave_speed"].get<double>()) + "," +
                          format_number(j["capsize_speed"].get<double>()));
  EXPECT_EQ(lines[3], "d/dc," + format_number(j["sensitivities"]["weave_speed"]["c"].get<double>()) + "," +
                          format_number(j["sensitivities"]["capsize_speed"]["c"].get<double>()));
  // No upper limit: an empty cell.
  const CliRun yellow = run("band --bike yellowrev --csv");
  ASSERT_EQ(yellow.status, 0);
  EXPECT_NE(yellow.out.find("\nspeed,3.7592036310992"), std::string::npos) << yellow.out;
  const std::string speed_row = yellow.out.substr(yellow.out.find("\nspeed,") + 1);
  EXPECT_EQ(speed_row.substr(speed_row.find('\n') - 1, 1), ",") << yellow.out;
}

TEST(Cli, TablesAsCsv) {
  const CliRun eig = run("eig --bike benchmark --speed 5 --csv");
  ASSERT_EQ(eig.status, 0);
  EXPECT_EQ(eig.out.rfind("mode,re,im,abs_lean,abs_steer\nweave,-0.775341882195844,", 0), 0u) << eig.out;
  const CliRun m = run("matrices --bike benchmark --csv");
  ASSERT_EQ(m.status, 0);
  EXPECT_NE(m.out.find("\nM,80.81722,"), std::string::npos) << m.out;
  EXPECT_NE(m.out.find("\ng,9.81,,,\n"), std::string::npos) << m.out;
  const CliRun p = run("presets --csv");
  ASSERT_EQ(p.status, 0);
  EXPECT_EQ(p.out.rfind("name,parametrisation,description\n", 0), 0u) << p.out;
  EXPECT_NE(p.out.find("\nbenchmark,benchmark,\"Meijaard"), std::string::npos) << p.out;  // quoted: it has commas
}

TEST(Cli, SweepOfMoreThanTheLimitIsRefused) {
  // 0, 0.001, ..., 20: 20,001 speeds, one more than limits::kMaxSweepSpeeds.
  const CliRun r = run("sweep --bike benchmark --from 0 --to 20 --step 0.001 --json", true);
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.out.find("--step = 0.001: gives 20001 speeds; at most 20000 speeds per sweep"), std::string::npos)
      << r.out.substr(0, 500);
  // 20,000 are fine.
  const CliRun ok = run("sweep --bike benchmark --from 0 --to 19.999 --step 0.001 --csv");
  EXPECT_EQ(ok.status, 0);
  EXPECT_EQ(std::count(ok.out.begin(), ok.out.end(), '\n'), 20001);
}

TEST(Cli, BicycleFilesThroughTheBoundary) {
  const std::string dir = testing::TempDir();
  const std::string over = dir + "/cli_overrides.json";
  std::ofstream(over) << R"({"preset": "benchmark", "overrides": {"zB": 0.2}})";
  const CliRun bad = run("band --bike " + over, true);
  EXPECT_EQ(bad.status, 3);
  EXPECT_NE(bad.out.find(over + ": overrides.zB = 0.2: mass centre must be above the ground"), std::string::npos)
      << bad.out;

  const std::string broken = dir + "/cli_broken.json";
  std::ofstream(broken) << R"({"preset": "benchmark",)";
  const CliRun syntax = run("band --bike " + broken, true);
  EXPECT_EQ(syntax.status, 3);
  EXPECT_NE(syntax.out.find(broken + ": not valid JSON"), std::string::npos) << syntax.out;

  const std::string big = dir + "/cli_big.json";
  std::ofstream(big) << std::string(limits::kMaxInputBytes + 1, ' ');
  const CliRun large = run("band --bike " + big, true);
  EXPECT_EQ(large.status, 3);
  EXPECT_NE(large.out.find("at most " + std::to_string(limits::kMaxInputBytes) + " bytes"), std::string::npos)
      << large.out;

  // A file without a name is named after its path.
  const std::string plain = dir + "/cli_plain.json";
  std::ofstream(plain) << test::reference()["parameters"].dump();
  const CliRun ok = run("band --bike " + plain);
  EXPECT_EQ(ok.status, 0);
  EXPECT_EQ(ok.out.rfind(plain + " (closed-form): self-stable from 4.2924 to 6.0243 m/s\n", 0), 0u) << ok.out;
  // A preset with overrides keeps the preset's name.
  const std::string changed = dir + "/cli_changed.json";
  std::ofstream(changed) << R"({"preset": "benchmark", "overrides": {"c": 0.1}})";
  EXPECT_EQ(run("band --bike " + changed).out.rfind("benchmark (closed-form): self-stable from", 0), 0u);
}

}  // namespace
}  // namespace bikestab

// ---- BicycleParameters files (core/files/bp_bicycle.h, docs/BICYCLEPARAMETERS.md) ----

namespace bikestab {
namespace {

const std::string kBpData = BIKESTAB_TEST_DATA_DIR "/../../data/bicycleparameters";

TEST(Cli, BicycleParametersFolderAndFilesAreBicycles) {
  // the folder form reads BrowserBenchmark.txt, whose +/- give the band's first-order uncertainty
  const CliRun r = run("band --bike " + kBpData + ":Browser --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["uncertainty"]["method"], "first-order");
  EXPECT_GT(j["uncertainty"]["weave_speed"]["std"].get<double>(), 0);
  // the same numbers as the preset (its IByy is the realised one too)
  const auto preset = nlohmann::json::parse(run("band --bike browser --json").out);
  EXPECT_EQ(j["weave_speed"], preset["weave_speed"]);
  // a Measured.txt, monte carlo
  const CliRun m = run("band --bike " + kBpData + "/bicycles/Rigid/RawData/RigidMeasured.txt --uncertainty monte-carlo "
                       "--samples 500 --seed 3 --json");
  ASSERT_EQ(m.status, 0) << m.out;
  const auto mj = nlohmann::json::parse(m.out);
  EXPECT_EQ(mj["uncertainty"]["samples"], 500);
  EXPECT_TRUE(mj["uncertainty"]["weave_speed"].contains("p97_5"));
}

TEST(Cli, BadBicycleParametersFileNamesFileLineAndRule) {
  const std::string path = ::testing::TempDir() + "ZeroMeasured.txt";
  std::ifstream in(kBpData + "/bicycles/Browser/RawData/BrowserMeasured.txt");
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  text.replace(text.find("TcB1 = 1.71730688911"), 20, "TcB1 = 0");
  std::ofstream(path) << text;
  const CliRun r = run("band --bike " + path, true);
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.out.find(path + ":38: TcB1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("a period must be positive"), std::string::npos) << r.out;
  std::remove(path.c_str());
}

TEST(Cli, ConvertToBicycleParametersReadsBack) {
  const CliRun r = run("convert --bike benchmark --to bicycleparameters");
  ASSERT_EQ(r.status, 0);
  const std::string path = ::testing::TempDir() + "RoundBenchmark.txt";
  std::ofstream(path) << r.out;
  const auto a = nlohmann::json::parse(run("band --bike benchmark --json").out);
  const auto b = nlohmann::json::parse(run("band --bike " + path + " --json").out);
  EXPECT_EQ(a["weave_speed"], b["weave_speed"]);
  EXPECT_EQ(a["capsize_speed"], b["capsize_speed"]);
  EXPECT_FALSE(b.contains("uncertainty"));  // the benchmark has no standard deviations
  std::remove(path.c_str());
}

}  // namespace
}  // namespace bikestab

namespace bikestab {
namespace {

// --rider and --load (core/loads/loads_input.h): the same numbers as the bicycle JSON with
// "rider" and "loads", and the preset of the combination; errors on the flag, a bad rider file
// by its file name and line.
TEST(Cli, RiderAndLoadFlags) {
  const auto preset = nlohmann::json::parse(run("band --bike rigid+jason --json").out);
  const auto flags = nlohmann::json::parse(run("band --bike rigid --rider jason --json").out);
  EXPECT_EQ(flags["weave_speed"], preset["weave_speed"]);
  EXPECT_EQ(flags["capsize_speed"], preset["capsize_speed"]);
  const std::string load = R"('{"body": "rear", "shape": "point", "mass": 12, "position": [-0.2, -0.8]}')";
  const std::string path = testing::TempDir() + "/loaded_bike.json";
  std::ofstream(path) << R"({"preset": "rigid", "rider": {"preset": "jason"}, "loads": [)"
                      << R"({"body": "rear", "shape": "point", "mass": 12, "position": [-0.2, -0.8]}]})";
  const auto a = nlohmann::json::parse(run("band --bike rigid --rider jason --load " + load + " --json").out);
  const auto b = nlohmann::json::parse(run("band --bike " + path + " --json").out);
  EXPECT_EQ(a["weave_speed"], b["weave_speed"]);
  EXPECT_NE(a["weave_speed"], preset["weave_speed"]);
  CliRun r = run(R"(band --bike benchmark --load '{"body": "rear", "shape": "point", "mass": -1, "position": [0, -1]}')", true);
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.out.find("--load[0].mass = -1: must be >= 0"), std::string::npos) << r.out;
  const std::string meas = testing::TempDir() + "/BadYeadonMeas.txt";
  std::ofstream(meas) << "measurementconversionfactor: 0.01\nLs1L 17.6\n";
  r = run("band --bike rigid --rider " + meas, true);
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.out.find(meas + ":2 = Ls1L 17.6: malformed line"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace bikestab
