// Steady turns through the front ends: a real `bikestab` (CLI) and a real server on loopback
// with a real SQLite file answer exactly the pipeline's serialised result (core/pipeline.h),
// the map is cached (miss then hit, same bytes), and bad input is a 422 problem document
// naming the field while the server keeps serving.
#include <gtest/gtest.h>

#include <numbers>
#include <set>

#include "core/input.h"
#include "core/pipeline.h"
#include "core/presets.h"
#include "server/api.h"
#include "server/server.h"
#include "store/result_cache.h"
#include "studies/runner.h"
#include "studies/spec.h"
#include "tests/temp_dir.h"
#include "tests/test_support.h"

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace bikestab {
namespace {

using nlohmann::json;

Design benchmark_design() { return make_design(find_preset("benchmark")->bicycle, std::nullopt); }

std::set<std::string> fields_of(const json& problem) {
  std::set<std::string> out;
  for (const auto& e : problem.value("errors", json::array())) out.insert(e.at("field").get<std::string>());
  return out;
}

TEST(TurnsCli, JsonIsThePipelinesText) {
  Workspace ws;
  turns::TurnQuery q;
  q.speed = 5.0;
  q.lean = 10 * std::numbers::pi / 180;
  const std::string want = turn_json(benchmark_design(), q, ws);
  const auto run = test::run_cli("turn --bike benchmark --speed 5 --lean 10 --json");
  EXPECT_EQ(run.status, 0);
  EXPECT_EQ(run.out, want + "\n");
  const json j = json::parse(want);
  EXPECT_EQ(j.at("kind"), "turn");
  EXPECT_EQ(j.at("free_rolling").at("eigenvalues").size(), 4u);
}

TEST(TurnsCli, BadInputNamesTheFlag) {
  const auto run = test::run_cli("turn --bike benchmark --speed 5", true);
  EXPECT_EQ(run.status, 3);
  EXPECT_NE(run.out.find("--lean"), std::string::npos) << run.out;
  const auto big = test::run_cli("turn-map --bike benchmark --lean-max 80", true);
  EXPECT_EQ(big.status, 3);
  EXPECT_NE(big.out.find("--lean-max"), std::string::npos) << big.out;
  EXPECT_NE(big.out.find("rectangle too large"), std::string::npos) << big.out;
}

// The study objective "max_stable_lean" (studies/evaluation.h): the base design's objective is
// the map's largest stable lean (the value tested against the peer in turns_test), a short
// optimisation over the trail never reports a best worse than the base, and the best design's
// objective is its own map's largest stable lean, recomputed through the pipeline.
TEST(TurnsStudy, MaxStableLeanObjective) {
  test::TempDir dir;
  store::ResultCache cache(dir.file("cache.db"));
  const json doc = {{"kind", "optimise"},
                    {"name", "benchmark: largest stable lean"},
                    {"base", {{"preset", "benchmark"}}},
                    {"speed_range", {0.5, 10}},
                    {"optimise",
                     {{"variables", {{"c", {{"min", 0.06}, {"max", 0.1}}}}},
                      {"objective", "max_stable_lean"},
                      {"algorithm", "LN_SBPLX"},
                      {"max_evaluations", 6},
                      {"seed", 1}}}};
  const studies::StudySpec spec = studies::parse_study_spec(doc);
  studies::StudyOptions o;
  o.cache = &cache;
  const studies::StudySummary s = studies::run_study(spec, o);
  ASSERT_TRUE(s.base && s.best);
  ASSERT_TRUE(s.base->score.objective);
  turns::MapRequest r;
  r.speed_min = 0.5;
  r.speed_max = 10;
  r.lean_max = studies::kTurnsLeanDeg * std::numbers::pi / 180;
  Workspace ws;
  const turns::TurnMap base_map = analyse_turn_map(benchmark_design(), r, ws);
  ASSERT_TRUE(base_map.largest_stable_lean);
  EXPECT_DOUBLE_EQ(*s.base->score.objective, base_map.largest_stable_lean->value * 180 / std::numbers::pi);
  EXPECT_NEAR(*s.base->score.objective, 12.472453219068203, 1e-8);
  ASSERT_TRUE(s.best->score.objective);
  EXPECT_GE(*s.best->score.objective, *s.base->score.objective);
  Design best = benchmark_design();
  best.bicycle.params = s.best->params;
  const turns::TurnMap best_map = analyse_turn_map(best, r, ws);
  ASSERT_TRUE(best_map.largest_stable_lean);
  EXPECT_DOUBLE_EQ(*s.best->score.objective, best_map.largest_stable_lean->value * 180 / std::numbers::pi);
  const json result = studies::result_to_json(spec, s);
  EXPECT_EQ(result["objective"]["name"], "max_stable_lean");
  EXPECT_EQ(result["objective"]["unit"], "deg");
}

class TurnsServer : public ::testing::Test {
 protected:
  void SetUp() override {
    server::Options o;
    o.port = 0;
    o.db_path = dir.file("cache.db");
    o.threads = 4;
    o.web_dir = dir.file("no-web-assets");
    o.log = [](const std::string&) {};
    srv = std::make_unique<server::Server>(o);
    srv->start();
    client = std::make_unique<httplib::Client>("127.0.0.1", srv->port());
    client->set_read_timeout(60, 0);
  }
  httplib::Result post(const std::string& path, const json& body) {
    return client->Post(path.c_str(), body.dump(), "application/json");
  }
  test::TempDir dir;
  std::unique_ptr<server::Server> srv;
  std::unique_ptr<httplib::Client> client;
};

TEST_F(TurnsServer, TurnEqualsThePipeline) {
  auto r = post("/api/v1/turn", json{{"bicycle", {{"preset", "benchmark"}}}, {"speed", 5}, {"lean_deg", 10}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  Workspace ws;
  turns::TurnQuery q;
  q.speed = 5.0;
  q.lean = 10 * std::numbers::pi / 180;
  EXPECT_EQ(r->body, turn_json(benchmark_design(), q, ws));
  EXPECT_EQ(r->get_header_value("X-Bikestab-Cache"), "");  // a turn is not cached
  // By radius and hands-free.
  auto byr = post("/api/v1/turn", json{{"bicycle", {{"preset", "benchmark"}}}, {"speed", 5}, {"radius", 20}});
  ASSERT_TRUE(byr);
  ASSERT_EQ(byr->status, 200) << byr->body;
  EXPECT_NEAR(json::parse(byr->body).at("radius").get<double>(), 20.0, 1e-8);
  auto hf = post("/api/v1/turn", json{{"bicycle", {{"preset", "benchmark"}}}, {"lean_deg", 5}, {"hands_free", true}});
  ASSERT_TRUE(hf);
  ASSERT_EQ(hf->status, 200) << hf->body;
  EXPECT_NEAR(json::parse(hf->body).at("steer_torque").get<double>(), 0.0, 1e-10);
}

TEST_F(TurnsServer, MapIsCached) {
  const json req = {{"bicycle", {{"preset", "benchmark"}}}, {"speed_min", 0.5}, {"speed_max", 10}, {"lean_max_deg", 20}};
  auto miss = post("/api/v1/turn-map", req);
  ASSERT_TRUE(miss);
  ASSERT_EQ(miss->status, 200) << miss->body;
  EXPECT_EQ(miss->get_header_value("X-Bikestab-Cache"), "miss");
  auto hit = post("/api/v1/turn-map", req);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->get_header_value("X-Bikestab-Cache"), "hit");
  EXPECT_EQ(hit->body, miss->body);
  const json m = json::parse(miss->body);
  EXPECT_NEAR(m.at("bogdanov_takens").at("lean_deg").get<double>(), 9.257244777417085, 1e-8);
  EXPECT_NEAR(m.at("largest_stable_lean").at("lean_deg").get<double>(), 12.472453219068203, 1e-8);
}

TEST_F(TurnsServer, BadInputIsAProblemNamingTheField) {
  struct Case {
    std::string path;
    json body;
    std::set<std::string> fields;
  };
  const std::vector<Case> cases = {
      {"/api/v1/turn", {{"bicycle", {{"preset", "benchmark"}}}, {"speed", 5}}, {"lean_deg"}},
      {"/api/v1/turn", {{"bicycle", {{"preset", "benchmark"}}}, {"speed", -1}, {"lean_deg", 5}}, {"speed"}},
      {"/api/v1/turn", {{"bicycle", {{"preset", "benchmark"}}}, {"speed", 5}, {"lean_deg", 89}}, {"lean_deg"}},
      {"/api/v1/turn", {{"bicycle", {{"preset", "benchmark"}}}, {"speed", 5}, {"lean_deg", 5}, {"radius", 3}}, {"radius"}},
      {"/api/v1/turn", {{"bicycle", {{"preset", "benchmark"}}}, {"speed", 5}, {"lean_deg", "x"}}, {"lean_deg"}},
      {"/api/v1/turn", {{"bicycle", {{"preset", "benchmark"}}}, {"speed", 5}, {"lean_deg", 5}, {"colour", 1}}, {"colour"}},
      {"/api/v1/turn-map", {{"bicycle", {{"preset", "benchmark"}}}, {"speed_max", 50}}, {"speed_max"}},
      {"/api/v1/turn-map", {{"bicycle", {{"preset", "benchmark"}}}, {"lean_max_deg", 80}}, {"lean_max_deg"}},
      {"/api/v1/turn-map", {{"bicycle", {{"preset", "benchmark"}}}, {"speed_min", 5}, {"speed_max", 4}}, {"speed_max"}},
  };
  for (const Case& c : cases) {
    auto r = post(c.path, c.body);
    ASSERT_TRUE(r) << c.body.dump();
    EXPECT_EQ(r->status, 422) << c.body.dump() << " " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
    EXPECT_EQ(fields_of(json::parse(r->body)), c.fields) << c.body.dump() << " " << r->body;
  }
  // No equilibrium within the input limits: 59 degrees at 0.3 m/s would need a path radius of
  // v^2 / (g tan 59) = 5 mm, far inside the wheelbase. 422 on the lean, its value as given.
  auto none = post("/api/v1/turn", json{{"bicycle", {{"preset", "benchmark"}}}, {"speed", 0.3}, {"lean_deg", 59}});
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 422) << none->body;
  const json p = json::parse(none->body);
  EXPECT_EQ(fields_of(p), std::set<std::string>{"lean_deg"});
  EXPECT_EQ(p.at("errors").at(0).at("value"), "59");
  // The server still serves.
  auto ok = post("/api/v1/turn", json{{"bicycle", {{"preset", "benchmark"}}}, {"speed", 5}, {"lean_deg", 3}});
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
}

TEST_F(TurnsServer, OpenApiDocumentsTheRoutes) {
  auto r = client->Get("/api/v1/openapi.json");
  ASSERT_TRUE(r);
  const json doc = json::parse(r->body);
  EXPECT_TRUE(doc.at("paths").contains("/api/v1/turn"));
  EXPECT_TRUE(doc.at("paths").contains("/api/v1/turn-map"));
}

}  // namespace
}  // namespace bikestab
