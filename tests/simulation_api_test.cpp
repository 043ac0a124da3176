// The simulation results over the CLI and a real `bikestab serve` on loopback: the same bytes,
// bad input as problem documents naming the field, the server serving on.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "serve_process.h"
#include "temp_dir.h"
#include "test_support.h"
// after Eigen (test_support.h)
#include <httplib.h>

namespace bikestab {
namespace {

using nlohmann::json;

std::string fmt17(const json& x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x.get<double>());
  return b;
}

class SimulationApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir = new test::TempDir();
    serve = new test::ServeProcess(dir->file("s.db"), dir->file("serve.log"));
    ASSERT_GT(serve->port(), 0);
  }
  static void TearDownTestSuite() {
    delete serve;
    delete dir;
  }
  static httplib::Result post(const std::string& path, const std::string& body) {
    httplib::Client c("127.0.0.1", serve->port());
    c.set_read_timeout(30, 0);
    return c.Post(path, body, "application/json");
  }
  static json problem(const std::string& path, const std::string& body, int status) {
    auto r = post(path, body);
    EXPECT_TRUE(r);
    if (!r) return {};
    EXPECT_EQ(r->status, status) << r->body;
    return json::parse(r->body);
  }
  // The fields a problem document names.
  static std::vector<std::string> fields(const json& p) {
    std::vector<std::string> out;
    for (const auto& e : p.value("errors", json::array())) out.push_back(e.value("field", ""));
    return out;
  }
  static test::TempDir* dir;
  static test::ServeProcess* serve;
};
test::TempDir* SimulationApi::dir = nullptr;
test::ServeProcess* SimulationApi::serve = nullptr;

TEST_F(SimulationApi, SameBytesAsTheCli) {
  const std::string body =
      R"({"bicycle":{"preset":"benchmark"},"speed":4.6,"initial":{"roll_rate":0.5},"duration":3,"interval":0.05})";
  auto r = post("/api/v1/simulate", body);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const auto cli = test::run_cli("simulate --bike benchmark --speed 4.6 --roll-rate 0.5 --duration 3 --interval 0.05 --json");
  ASSERT_EQ(cli.status, 0);
  EXPECT_EQ(cli.out, r->body + "\n");
  const json j = json::parse(r->body);
  EXPECT_EQ(j["samples"]["t"].size(), 61U);
  EXPECT_EQ(j["linear"]["roll"].size(), 61U);
  EXPECT_TRUE(j["fall"].is_null());
  EXPECT_EQ(j["setting"], "free-rolling");
}

TEST_F(SimulationApi, BadInputNamesTheField) {
  auto has = [](const std::vector<std::string>& f, const std::string& name) {
    return std::find(f.begin(), f.end(), name) != f.end();
  };
  const std::string bike = R"("bicycle":{"preset":"benchmark"})";
  EXPECT_TRUE(has(fields(problem("/api/v1/simulate", "{" + bike + R"(,"speed":4,"duration":100})", 422)), "duration"));
  EXPECT_TRUE(has(fields(problem("/api/v1/simulate", "{" + bike + R"(,"speed":4,"initial":{"roll":1e400}})", 422)),
                  "initial.roll"));
  EXPECT_TRUE(has(fields(problem("/api/v1/simulate", "{" + bike + R"(,"speed":4,"interval":0.001,"duration":30})", 422)),
                  "interval"));
  EXPECT_TRUE(has(fields(problem("/api/v1/simulate", "{" + bike + R"(,"speed":4,"tolerance":0})", 422)), "tolerance"));
  EXPECT_TRUE(has(fields(problem("/api/v1/simulate",
                                 "{" + bike + R"(,"speed":4,"push":{"steer_torque":{"shape":"pulse","magnitude":1}}})",
                                 422)),
                  "push.steer_torque.length"));
  // No front contact at this roll and steer.
  EXPECT_TRUE(has(fields(problem("/api/v1/simulate",
                                 "{" + bike + R"(,"speed":4,"roll_limit":1.5,"initial":{"roll":1.45,"steer":-1.0}})",
                                 422)),
                  "initial"));
  EXPECT_TRUE(has(fields(problem("/api/v1/accelerations", "{" + bike + R"(,"speed":-1})", 422)), "speed"));
  EXPECT_TRUE(has(fields(problem("/api/v1/fit-eigenvalues", R"({"csv":"time,roll_rate\n0,1\n0.1,x\n"})", 422)),
                  "csv: line 3, roll_rate"));
  (void)problem("/api/v1/simulate", "{\"speed\":", 400);
  // ... and it serves on.
  httplib::Client c("127.0.0.1", serve->port());
  auto h = c.Get("/api/v1/health");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
}

// The longest request the limits allow holds a worker for about a second at most: the budget
// of right-hand sides stops it (and says so) before the duration.
TEST_F(SimulationApi, TheLimitsBoundARequest) {
  const auto t0 = std::chrono::steady_clock::now();
  auto r = post("/api/v1/simulate",
                R"({"bicycle":{"preset":"benchmark"},"speed":100,"initial":{"roll_rate":1},"duration":30,)"
                R"("interval":0.003,"tolerance":1e-12,"linear":false})");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body.substr(0, 300);
  const json j = json::parse(r->body);
  EXPECT_LE(j["evaluations"].get<long>(), 300'000 + 12);
  std::printf("longest request: %.2f s, %ld evaluations, stopped %d\n", seconds, j["evaluations"].get<long>(),
              j["stopped"].get<bool>() ? 1 : 0);
}

// Basu-Mandal et al. (2007) Table 1 over the API (benchmark convention: roll = pi/2 - psi,
// steer delta = -psi_f; tests/simulation_test.cpp holds the mapping).
TEST_F(SimulationApi, AccelerationsAtTheBasuMandalState) {
  const double pi = 3.14159265358979323846;
  json body = {{"bicycle", {{"preset", "benchmark"}}},
               {"speed", (8.9129896614890 - 0.0119185528069) * 0.3},
               {"initial",
                {{"roll", pi / 2 - 0.9501292851472},
                 {"steer", -0.2311385135743},
                 {"roll_rate", -0.6068425835418},
                 {"steer_rate", -0.4859824687093}}}};
  auto r = post("/api/v1/accelerations", body.dump());
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json j = json::parse(r->body);
  EXPECT_NEAR(j["accelerations"]["roll"].get<double>(), 7.8555281128244, 1e-11);
  EXPECT_NEAR(j["accelerations"]["steer"].get<double>(), 4.6198904039403, 1e-11);
  EXPECT_NEAR(j["accelerations"]["spin"].get<double>(), 1.8472554144217 + 0.1205543897884, 1e-11);
  EXPECT_NEAR(j["rates"]["yaw"].get<double>(), -0.7830033527065, 1e-11);  // benchmark psi = -theta
  const auto cli = test::run_cli(
      "accelerations --bike benchmark --speed " + fmt17(body["speed"]) + " --roll " +
      fmt17(body["initial"]["roll"]) + " --steer " + fmt17(body["initial"]["steer"]) + " --roll-rate " +
      fmt17(body["initial"]["roll_rate"]) + " --steer-rate " + fmt17(body["initial"]["steer_rate"]) + " --json");
  ASSERT_EQ(cli.status, 0);
  EXPECT_EQ(cli.out, r->body + "\n");
}

// A simulated run as CSV through the fit route: the weave of the benchmark at 5 m/s.
TEST_F(SimulationApi, FitOfASimulatedRun) {
  auto r = post("/api/v1/simulate",
                R"({"bicycle":{"preset":"benchmark"},"speed":5,"initial":{"roll_rate":1e-4},"duration":5,"interval":0.01})");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  const json s = json::parse(r->body)["samples"];
  std::ostringstream csv;
  csv.precision(17);
  csv << "time,roll_rate,steer,speed\n";
  for (std::size_t i = 0; i < s["t"].size(); ++i)
    csv << s["t"][i].get<double>() << "," << s["roll_rate"][i].get<double>() << "," << s["steer"][i].get<double>() << ","
        << s["speed"][i].get<double>() << "\n";
  auto f = post("/api/v1/fit-eigenvalues",
                json{{"csv", csv.str()}, {"bicycle", {{"preset", "benchmark"}}}}.dump());
  ASSERT_TRUE(f);
  ASSERT_EQ(f->status, 200) << f->body;
  const json j = json::parse(f->body);
  const double re = j["weave"]["re"], im = j["weave"]["im"];
  double model_re = 0, model_im = 0;
  for (const auto& e : j["model"]["eigenvalues"])
    if (e["mode"] == "weave" && e["im"].get<double>() > 0) {
      model_re = e["re"];
      model_im = e["im"];
    }
  EXPECT_NEAR(j["speed"]["mean"].get<double>(), 5.0, 1e-6);
  EXPECT_LE(std::hypot(re - model_re, im - model_im), 1e-3 * std::hypot(model_re, model_im));
}

}  // namespace
}  // namespace bikestab
