// The one input boundary (core/input.h): the same bad input through the CLI, the API and a study
// spec gets the same rule message, value and field path after each front end's prefix
// (`bad.json: ` in the CLI, `bicycle.` in an API body, `base.` in a spec).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/input.h"
#include "core/limits.h"
#include "server/server.h"
#include "studies/spec.h"
#include "temp_dir.h"
#include "test_support.h"

// After Eigen (through core/): httplib includes <resolv.h>, whose `_res` macro breaks Eigen.
#include <httplib.h>

namespace bikestab {
namespace {

using nlohmann::json;

class Boundary : public ::testing::Test {
 protected:
  void SetUp() override {
    server::Options o;
    o.port = 0;
    o.db_path = dir.file("b.db");
    o.log = [](const std::string&) {};
    server_ = std::make_unique<server::Server>(o);
    server_->start();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
  }
  void TearDown() override {
    client_.reset();
    server_.reset();
  }

  // The only error of a 422 problem document.
  FieldError api_error(const std::string& path, const json& body) {
    auto r = client_->Post(path.c_str(), body.dump(), "application/json");
    EXPECT_TRUE(r);
    if (!r) return {};
    EXPECT_EQ(r->status, 422) << r->body;
    const json p = json::parse(r->body);
    EXPECT_EQ(p.at("errors").size(), 1u) << r->body;
    const json& e = p.at("errors").at(0);
    return {e.at("field"), e.at("value"), e.at("message")};
  }

  // The only error of a study spec.
  static FieldError spec_error(const json& spec) {
    try {
      studies::parse_study_spec(spec);
    } catch (const ValidationError& e) {
      EXPECT_EQ(e.errors().size(), 1u) << e.what();
      return e.errors().at(0);
    }
    ADD_FAILURE() << "no error for " << spec.dump();
    return {};
  }

  // The CLI's invalid-input output (exit 3) holds exactly this error line.
  static void expect_cli(const std::string& args, const FieldError& e) {
    const test::CliRun r = test::run_cli(args, true);
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_NE(r.out.find("\n  " + e.field + " = " + e.value + ": " + e.message + "\n"), std::string::npos)
        << "want " << e.field << " = " << e.value << ": " << e.message << "\ngot:\n"
        << r.out;
  }

  std::string write(const std::string& name, const json& j) {
    const std::string path = dir.file(name);
    std::ofstream(path) << j.dump();
    return path;
  }

  static FieldError with_field(FieldError e, std::string field) {
    e.field = std::move(field);
    return e;
  }

  test::TempDir dir;
  std::unique_ptr<server::Server> server_;
  std::unique_ptr<httplib::Client> client_;
};

json sweep_spec(const json& base) {
  return {{"kind", "sweep"}, {"base", base}, {"sweep", {{"axes", {{{"parameter", "c"}, {"values", {0.08}}}}}}}};
}

TEST_F(Boundary, AnUnrealisableDesignIsOneRuleOneFieldEverywhere) {
  const json bad = {{"preset", "benchmark"}, {"overrides", {{"zB", 0.2}}}};
  const FieldError api = api_error("/api/v1/band", {{"bicycle", bad}});
  EXPECT_EQ(api.field, "bicycle.overrides.zB");
  EXPECT_EQ(api.value, "0.2");
  EXPECT_EQ(api.message, "mass centre must be above the ground: z < 0 (z points down)");

  const FieldError spec = spec_error(sweep_spec(bad));
  EXPECT_EQ(spec.field, "base.overrides.zB");
  EXPECT_EQ(with_field(spec, api.field).message, api.message);
  EXPECT_EQ(spec.value, api.value);
  // A spec over the API: the same.
  const FieldError posted = api_error("/api/v1/studies", sweep_spec(bad));
  EXPECT_EQ(posted.field, spec.field);
  EXPECT_EQ(posted.message, spec.message);

  const std::string file = write("bad.json", bad);
  expect_cli("band --bike " + file, with_field(api, file + ": overrides.zB"));
  expect_cli("eig --bike " + file + " --speed 5", with_field(api, file + ": overrides.zB"));
  const std::string spec_file = write("spec.json", sweep_spec(bad));
  expect_cli("study run " + spec_file + " --db " + dir.file("cli.db"),
             with_field(spec, spec_file + ": base.overrides.zB"));

  // Spelt out as the 26 numbers: named under "parameters" in every front end.
  json params = params_to_json(test::preset("benchmark"));
  params["zB"] = 0.2;
  const FieldError spelt = api_error("/api/v1/band", {{"bicycle", {{"parameters", params}}}});
  EXPECT_EQ(spelt.field, "bicycle.parameters.zB");
  EXPECT_EQ(spelt.message, api.message);
  EXPECT_EQ(spec_error(sweep_spec({{"parameters", params}})).field, "base.parameters.zB");
  const std::string spelt_file = write("spelt.json", {{"parameters", params}});
  expect_cli("band --bike " + spelt_file, with_field(spelt, spelt_file + ": parameters.zB"));
}

TEST_F(Boundary, AnOutOfRangeSpeedIsOneRuleEverywhere) {
  const FieldError api = api_error("/api/v1/eigenvalues", {{"bicycle", {{"preset", "benchmark"}}}, {"speed", 150}});
  EXPECT_EQ(api.field, "speed");
  EXPECT_EQ(api.value, "150");
  EXPECT_EQ(api.message, "speed must be a finite number of m/s in [0, 100]");
  expect_cli("eig --bike benchmark --speed 150", with_field(api, "--speed"));
  expect_cli("sweep --bike benchmark --from 0 --to 150 --step 1", with_field(api, "--to"));
  EXPECT_EQ(api_error("/api/v1/sweep",
                      {{"bicycle", {{"preset", "benchmark"}}}, {"speeds", {{"from", 0}, {"to", 150}, {"step", 1}}}})
                .message,
            api.message);
  json spec = sweep_spec({{"preset", "benchmark"}});
  spec["speed_range"] = {0, 150};
  const FieldError s = spec_error(spec);
  EXPECT_EQ(s.field, "speed_range[1]");
  EXPECT_EQ(s.value, api.value);
  EXPECT_EQ(s.message, api.message);
}

TEST_F(Boundary, AnOversizedSweepIsOneLimitEverywhere) {
  const FieldError api = api_error("/api/v1/sweep", {{"bicycle", {{"preset", "benchmark"}}},
                                                     {"speeds", {{"from", 0}, {"to", 100}, {"step", 0.001}}}});
  EXPECT_EQ(api.field, "speeds.step");
  EXPECT_EQ(api.value, "0.001");
  EXPECT_EQ(api.message, "gives 100001 speeds; at most " + std::to_string(limits::kMaxSweepSpeeds) +
                             " speeds per sweep (take a larger step or a narrower range)");
  expect_cli("sweep --bike benchmark --from 0 --to 100 --step 0.001", with_field(api, "--step"));
  // The limit itself is the same: 20,000 speeds pass both.
  const double step = 100.0 / (limits::kMaxSweepSpeeds - 1);
  EXPECT_EQ(test::run_cli("sweep --bike benchmark --from 0 --to 100 --step " + format_number(step) + " --csv").status,
            0);
  auto ok = client_->Post(
      "/api/v1/sweep",
      json{{"bicycle", {{"preset", "benchmark"}}}, {"speeds", {{"from", 0}, {"to", 100}, {"step", step}}}}.dump(),
      "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(json::parse(ok->body).at("speeds").size(), limits::kMaxSweepSpeeds);

  // A study sweeps parameters, not speeds: its grid limit is one rule through the API and the CLI.
  json spec = sweep_spec({{"preset", "benchmark"}});
  spec["sweep"]["axes"][0] = {{"parameter", "c"}, {"from", 0}, {"to", 0.1}, {"steps", limits::kMaxGridPoints + 1}};
  const FieldError s = spec_error(spec);
  EXPECT_EQ(s.field, "sweep.axes[0].steps");
  EXPECT_EQ(s.message, "must be in [2, " + std::to_string(limits::kMaxGridPoints) + "]");
  const FieldError posted = api_error("/api/v1/studies", spec);
  EXPECT_EQ(posted.field, s.field);
  EXPECT_EQ(posted.message, s.message);
  const std::string file = write("big.json", spec);
  expect_cli("study run " + file + " --db " + dir.file("cli.db"), with_field(s, file + ": " + s.field));
}

}  // namespace
}  // namespace bikestab
