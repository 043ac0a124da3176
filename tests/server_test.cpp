// The HTTP service, for real: a Server on a free loopback port inside the test process, its
// SQLite cache in a temporary directory, httplib::Client (and raw sockets for what a client
// library will not send). Every route, every error class, cache hits, the CLI's numbers to the
// last digit, and a database that survives kill -9 of the real `bikestab serve`.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "core/design_key.h"
#include "core/input.h"
#include "core/json_writer.h"
#include "core/limits.h"
#include "core/modes.h"
#include "core/pipeline.h"
#include "core/presets.h"
#include "core/results_json.h"
#include "core/stability.h"
#include "core/sweep.h"
#include "server/api.h"
#include "server/server.h"
#include "store/database.h"
#include "store/result_cache.h"
#include "tests/temp_dir.h"
#include "tests/test_support.h"

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace bikestab::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kJson = "application/json";
constexpr const char* kProblem = "application/problem+json";

using test::TempDir;

// test::eventually with this file's patience.
template <class F>
bool eventually(F&& ready, std::chrono::seconds limit = std::chrono::seconds(20)) {
  return test::eventually(std::forward<F>(ready), limit);
}

// The first non-empty run of digits (or of the characters `chars`) right after an occurrence
// of `prefix` in `text`; empty when there is none.
std::string digits_after(const std::string& text, const std::string& prefix, const char* chars = "0123456789") {
  for (auto at = text.find(prefix); at != std::string::npos; at = text.find(prefix, at + 1)) {
    const auto from = at + prefix.size();
    const auto to = std::min(text.find_first_not_of(chars, from), text.size());
    if (to > from) return text.substr(from, to - from);
  }
  return "";
}

// Raw HTTP/1.1 over a socket: for chunked bodies, bad request lines and the like.
std::string raw_request(int port, const std::string& bytes) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return "";
  }
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  std::string out;
  char buf[4096];
  timeval tv{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
    // One response is enough: stop at the end of its body.
    const auto head_end = out.find("\r\n\r\n");
    if (head_end == std::string::npos) continue;
    const std::string length = digits_after(out.substr(0, head_end), "Content-Length: ");
    if (!length.empty() && out.size() >= head_end + 4 + std::stoul(length)) break;
  }
  ::close(fd);
  return out;
}

int raw_status(const std::string& response) {
  return response.size() > 12 ? std::atoi(response.substr(9, 3).c_str()) : 0;
}

std::string raw_body(const std::string& response) {
  const auto p = response.find("\r\n\r\n");
  return p == std::string::npos ? "" : response.substr(p + 4);
}

// The literal text of a number field in a JSON document, as printed.
std::string number_text(const std::string& doc, const std::string& field) {
  std::string prefix = "\"";
  prefix.append(field).append("\":");
  const std::string compact = digits_after(doc, prefix, "-+0123456789.eE");       // {"a":1.5}
  const std::string spaced = digits_after(doc, prefix + " ", "-+0123456789.eE");  // {"a": 1.5}, the CLI's dump(2)
  const std::string& text = compact.empty() ? spaced : compact;
  return text.empty() ? "(absent)" : text;
}

// The convention every result but the matrices states (core/results_json.h); the matrices state
// their equation too, beginning "benchmark: M q'' + ".
constexpr const char* kConvention =
    "benchmark: q = [lean phi, steer delta] as in Meijaard et al. 2007 (x forward, z down)";

const Params& benchmark_params() {
  return test::preset("benchmark");
}

// The design of a bicycle given as the API takes it, read through the input boundary.
Design design_of(const json& bicycle, Model model = Model::closed_form) {
  return Design{parse_bicycle(bicycle, "bicycle"), model};
}

// The linearisation computed afresh: no store, no memo.
Canonical fresh_linearisation(const Design& d) {
  Workspace none;
  return linearise(d, none);
}

// An engine result as the API tags it: its model, its parametrisation and the convention.
json tagged(json j, Model model) {
  j["model"] = std::string(model_name(model));
  j["parametrisation"] = "benchmark";
  if (!j.contains("convention")) j["convention"] = kConvention;
  return j;
}

// The band (with its sensitivities) or the matrices of a benchmark bicycle, computed afresh from
// the engine's stages, as the API serves them.
std::string fresh_for(const std::string& kind, const json& bicycle, Model model) {
  const Design d = design_of(bicycle, model);
  const Canonical m = fresh_linearisation(d);
  json j;
  if (kind == "band") {
    const Band band = stability_band(m);
    const Sensitivities s = band_sensitivities(*d.bicycle.benchmark(), band);
    j = to_json(band, &s);
  } else {
    j = to_json(m);
  }
  return tagged(std::move(j), model).dump();
}

std::string fresh(const std::string& kind, const std::string& preset, Model model = Model::closed_form) {
  return fresh_for(kind, json{{"preset", preset}}, model);
}

// The value the pipeline stores for a linearisation (core/pipeline.cpp): the 17 numbers of M,
// C1, K0, K2 (row-major) and g, each in its shortest round-trip form, separated by spaces.
std::string linearisation_text(const Canonical& m) {
  std::string out;
  for (const Mat2<double>* A : {&m.M, &m.C1, &m.K0, &m.K2})
    for (int i = 0; i < 4; ++i) {
      append_shortest(out, (*A)(i / 2, i % 2));
      out += ' ';
    }
  append_shortest(out, m.g);
  return out;
}

// The 17 numbers of a stored linearisation, read back; fewer when the text is not 17 numbers.
std::vector<double> numbers_of(const std::string& text) {
  std::vector<double> out;
  const char* at = text.data();
  const char* end = at + text.size();
  while (at < end) {
    double x = 0;
    const auto r = std::from_chars(at, end, x);
    if (r.ec != std::errc()) return {};
    out.push_back(x);
    at = r.ptr;
    if (at < end && *at == ' ') ++at;
  }
  return out;
}

// The 17 numbers of a linearisation in the order they are stored.
std::vector<double> numbers_of(const Canonical& m) {
  std::vector<double> out;
  for (const Mat2<double>* A : {&m.M, &m.C1, &m.K0, &m.K2})
    for (int i = 0; i < 4; ++i) out.push_back((*A)(i / 2, i % 2));
  out.push_back(m.g);
  return out;
}

json benchmark_design(double c) {
  return {{"preset", "benchmark"}, {"overrides", {{"c", c}}}};
}

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Options o;
    o.port = 0;
    o.db_path = dir.file("cache.db");
    o.threads = 8;
    o.web_dir = dir.file("no-web-assets");
    o.log = [this](const std::string& line) {
      std::lock_guard lock(log_mutex);
      log_lines.push_back(line);
    };
    server = std::make_unique<Server>(o);
    server->start();
    client = std::make_unique<httplib::Client>("127.0.0.1", server->port());
    client->set_read_timeout(30, 0);
  }
  void TearDown() override {
    client.reset();
    server.reset();
  }

  httplib::Result post(const std::string& path, const std::string& body) {
    return client->Post(path.c_str(), body, kJson);
  }
  httplib::Result post(const std::string& path, const json& body) { return post(path, body.dump()); }

  // A 200 JSON answer (of a cached route whose X-Bikestab-Cache says `cache`, when given);
  // false when the request failed.
  static bool json_answer(const httplib::Result& r, const std::string& cache = "") {
    if (!r) return false;
    EXPECT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), kJson);
    if (!cache.empty()) {
      EXPECT_EQ(r->get_header_value("X-Bikestab-Cache"), cache);
    }
    return r->status == 200;
  }

  // A problem document with the given status and type; returns it parsed.
  json expect_problem(const httplib::Result& r, int status, const std::string& type) {
    EXPECT_TRUE(r) << "no response";
    if (!r) return {};
    EXPECT_EQ(r->status, status) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), kProblem);
    const json p = json::parse(r->body);
    EXPECT_EQ(p.at("type"), "/problems/" + type);
    EXPECT_EQ(p.at("status"), status);
    EXPECT_TRUE(p.at("title").is_string());
    EXPECT_FALSE(p.at("detail").get<std::string>().empty());
    return p;
  }
  // A 422 naming exactly these fields.
  json expect_invalid(const httplib::Result& r, const std::set<std::string>& fields) {
    const json p = expect_problem(r, 422, "invalid-input");
    std::set<std::string> named;
    for (const auto& e : p.value("errors", json::array())) {
      named.insert(e.at("field").get<std::string>());
      EXPECT_TRUE(e.at("value").is_string());
      EXPECT_FALSE(e.at("message").get<std::string>().empty());
    }
    EXPECT_EQ(named, fields) << p.dump();
    return p;
  }

  TempDir dir;
  std::mutex log_mutex;
  std::vector<std::string> log_lines;
  std::unique_ptr<Server> server;
  std::unique_ptr<httplib::Client> client;
};

// ---- Routes ----

TEST_F(ServerTest, Health) {
  auto r = client->Get("/api/v1/health");
  ASSERT_TRUE(json_answer(r));
  EXPECT_EQ(r->get_header_value("X-Bikestab-Engine"), engine_version());
  const json j = json::parse(r->body);
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_EQ(j.at("engine"), engine_version());
  EXPECT_EQ(j.at("schema_version"), store::latest_schema_version());
}

TEST_F(ServerTest, BicyclesListsEveryPreset) {
  auto r = client->Get("/api/v1/bicycles");
  ASSERT_TRUE(json_answer(r));
  const json list = json::parse(r->body);
  ASSERT_EQ(list.size(), presets().size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    EXPECT_EQ(list[i].at("name"), presets()[i].name);
    EXPECT_EQ(list[i].at("description"), presets()[i].description);
    EXPECT_EQ(list[i].at("parametrisation"), std::string(parametrisation_name(presets()[i].bicycle.parametrisation())));
  }
}

TEST_F(ServerTest, OneBicycleAndItsParameters) {
  auto r = client->Get("/api/v1/bicycles/benchmark");
  ASSERT_TRUE(json_answer(r));
  const json j = json::parse(r->body);
  EXPECT_EQ(j.at("name"), "benchmark");
  EXPECT_EQ(j.at("parametrisation"), "benchmark");
  EXPECT_EQ(j.at("parameters"), params_to_json(find_preset("benchmark")->bicycle.params));

  const json p = expect_problem(client->Get("/api/v1/bicycles/no-such-bike"), 404, "not-found");
  EXPECT_NE(p.at("detail").get<std::string>().find("no-such-bike"), std::string::npos);
  EXPECT_EQ(p.at("instance"), "/api/v1/bicycles/no-such-bike");
}

TEST_F(ServerTest, EigenvaluesEqualTheEngine) {
  auto r = post("/api/v1/eigenvalues",
                json{{"bicycle", {{"preset", "benchmark"}}}, {"speed", 5.0}, {"model", "closed-form"}});
  ASSERT_TRUE(json_answer(r));
  EXPECT_FALSE(r->has_header("X-Bikestab-Cache"));  // computed every time, never cached
  const json expected = tagged(to_json(eigen_at(canonical_matrices(benchmark_params()), 5.0)), Model::closed_form);
  EXPECT_EQ(r->body, expected.dump());
  const json j = json::parse(r->body);
  EXPECT_EQ(j.at("speed"), 5.0);
  EXPECT_EQ(j.at("stable"), true);  // 5 m/s lies inside the benchmark's band
  ASSERT_EQ(j.at("eigenvalues").size(), 4u);
  for (const auto& e : j.at("eigenvalues")) {
    for (const char* k : {"re", "im", "mode", "eigenvector"}) EXPECT_TRUE(e.contains(k)) << k;
  }
}

// The server keeps the mode structure of the last few designs per thread: answers for more
// designs than it keeps, asked in turn and again, equal the engine's fresh analysis.
TEST_F(ServerTest, EigenvaluesOfManyDesignsInTurnEqualTheEngine) {
  std::vector<std::string> names;
  for (const auto& p : presets())
    if (p.bicycle.parametrisation() == Parametrisation::benchmark) names.push_back(p.name);
  ASSERT_GT(names.size(), 8u);
  for (int round = 0; round < 2; ++round)
    for (const auto& name : names)
      for (const double v : {0.5, 4.0, 9.0}) {
        auto r = post("/api/v1/eigenvalues", json{{"bicycle", {{"preset", name}}}, {"speed", v}});
        ASSERT_TRUE(json_answer(r)) << name;
        const json expected = tagged(to_json(eigen_at(canonical_matrices(test::preset(name)), v)), Model::closed_form);
        EXPECT_EQ(json::parse(r->body), expected) << name << " at " << v;
      }
}

TEST_F(ServerTest, SweepOverARangeAndAnArray) {
  const json range = {{"bicycle", {{"preset", "benchmark"}}}, {"speeds", {{"from", 0}, {"to", 10}, {"step", 0.5}}}};
  auto r = post("/api/v1/sweep", range);
  ASSERT_TRUE(json_answer(r, "miss"));
  const std::vector<double> speeds = speed_range(0, 10, 0.5);
  const json expected = tagged(to_json(sweep(canonical_matrices(benchmark_params()), speeds)), Model::closed_form);
  EXPECT_EQ(r->body, expected.dump());
  const json j = json::parse(r->body);
  EXPECT_EQ(j.at("speeds").size(), 21u);
  std::set<std::string> modes;
  for (const auto& c : j.at("modes")) modes.insert(c.at("mode"));
  EXPECT_TRUE(modes.count("weave") && modes.count("capsize") && modes.count("castor"));

  auto again = post("/api/v1/sweep", range);
  ASSERT_TRUE(json_answer(again, "hit"));
  EXPECT_EQ(again->body, r->body);

  // The same speeds as an explicit array: the same numbers (and the same cache entry).
  auto arr = post("/api/v1/sweep", json{{"bicycle", {{"preset", "benchmark"}}}, {"speeds", speeds}});
  ASSERT_TRUE(json_answer(arr, "hit"));
  EXPECT_EQ(arr->body, r->body);
}

// The cache keeps a multibody design's linearisation (core/pipeline.h): its band says "miss"
// when the linearisation was computed and stored, "hit" when it came from the cache. The
// closed-form band is computed every time and says nothing about the cache.
TEST_F(ServerTest, BandIsCachedAndEqualsAFreshComputation) {
  const json req = {{"bicycle", {{"preset", "benchmark"}}}, {"model", "multibody"}};
  auto miss = post("/api/v1/band", req);
  ASSERT_TRUE(json_answer(miss, "miss"));
  EXPECT_EQ(miss->body, fresh("band", "benchmark", Model::multibody));
  const json j = json::parse(miss->body);
  for (const char* k : {"weave_speed", "capsize_speed", "stable_intervals", "sensitivities", "crossings"})
    EXPECT_TRUE(j.contains(k)) << k;
  ASSERT_EQ(j.at("stable_intervals").size(), 1u);
  EXPECT_EQ(j.at("sensitivities").at("weave_speed").size(), Params::kCount);
  EXPECT_EQ(j.at("model"), "multibody");
  EXPECT_EQ(j.at("convention"), kConvention);

  auto hit = post("/api/v1/band", req);
  ASSERT_TRUE(json_answer(hit, "hit"));
  EXPECT_EQ(hit->body, miss->body);

  // The same bicycle spelt out as 26 numbers is the same cache entry.
  auto spelt = post("/api/v1/band",
                    json{{"bicycle", {{"parameters", params_to_json(benchmark_params())}}}, {"model", "multibody"}});
  ASSERT_TRUE(json_answer(spelt, "hit"));
  EXPECT_EQ(spelt->body, miss->body);

  // The closed-form band of the same bicycle is not cached: no X-Bikestab-Cache, however often.
  for (int i = 0; i < 2; ++i) {
    auto closed = post("/api/v1/band", json{{"bicycle", {{"preset", "benchmark"}}}});
    ASSERT_TRUE(json_answer(closed));
    EXPECT_FALSE(closed->has_header("X-Bikestab-Cache")) << closed->get_header_value("X-Bikestab-Cache");
    EXPECT_EQ(closed->body, fresh("band", "benchmark"));
  }

  // A committed entry (after a restart of the cache) is still equal to a fresh computation.
  client.reset();
  server.reset();
  Options o;
  o.port = 0;
  o.db_path = dir.file("cache.db");
  o.log = [](const std::string&) {};
  server = std::make_unique<Server>(o);
  server->start();
  client = std::make_unique<httplib::Client>("127.0.0.1", server->port());
  auto after = post("/api/v1/band", req);
  ASSERT_TRUE(json_answer(after, "hit"));
  EXPECT_EQ(after->body, fresh("band", "benchmark", Model::multibody));
}

TEST_F(ServerTest, BenchmarkBandEqualsTheCliToTheLastDigit) {
  const std::string cli = test::run_cli("band --bike benchmark --json").out;
  ASSERT_NE(cli.find("weave_speed"), std::string::npos) << cli;
  auto r = post("/api/v1/band", json{{"bicycle", {{"preset", "benchmark"}}}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  for (const char* field : {"weave_speed", "capsize_speed"}) {
    EXPECT_EQ(number_text(r->body, field), number_text(cli, field)) << field;
    EXPECT_NE(number_text(r->body, field), "(absent)");
  }
  // ... and every other field the two print (the CLI adds a few of its own).
  const json api = json::parse(r->body), printed = json::parse(cli);
  for (const auto& [key, value] : api.items()) EXPECT_EQ(value, printed.at(key)) << key;
}

// The matrices of a multibody design are its cached linearisation; the closed form's are
// computed every time.
TEST_F(ServerTest, MatricesAreCachedAndEqualTheEngine) {
  const json req = {{"bicycle", {{"preset", "benchmark"}}}, {"model", "multibody"}};
  auto r = post("/api/v1/matrices", req);
  ASSERT_TRUE(json_answer(r, "miss"));
  EXPECT_EQ(r->body, fresh("matrices", "benchmark", Model::multibody));
  auto hit = post("/api/v1/matrices", req);
  ASSERT_TRUE(json_answer(hit, "hit"));
  EXPECT_EQ(hit->body, r->body);
  const json j = json::parse(r->body);
  for (const char* k : {"M", "C1", "K0", "K2"}) EXPECT_EQ(j.at(k).size(), 2u) << k;
  EXPECT_EQ(j.at("model"), "multibody");
  EXPECT_EQ(j.at("convention").get<std::string>().rfind("benchmark: M q'' + ", 0), 0u) << j.at("convention");

  const json closed = {{"bicycle", {{"preset", "benchmark"}}}};
  auto c = post("/api/v1/matrices", closed);
  ASSERT_TRUE(json_answer(c));
  EXPECT_FALSE(c->has_header("X-Bikestab-Cache")) << c->get_header_value("X-Bikestab-Cache");
  EXPECT_EQ(c->body, fresh("matrices", "benchmark"));
  EXPECT_EQ(json::parse(c->body).at("convention"), j.at("convention"));

  // The band of this multibody bicycle reuses its cached linearisation ...
  auto band = post("/api/v1/band", req);
  ASSERT_TRUE(json_answer(band, "hit"));
  EXPECT_EQ(band->body, fresh("band", "benchmark", Model::multibody));
  // ... but cache entries are per result kind: its sweep is not there yet.
  const json sweep_req = {{"bicycle", {{"preset", "benchmark"}}}, {"model", "multibody"}, {"speeds", {1.0, 5.0}}};
  EXPECT_TRUE(json_answer(post("/api/v1/sweep", sweep_req), "miss"));
  EXPECT_TRUE(json_answer(post("/api/v1/sweep", sweep_req), "hit"));
}

// The model is part of every key: the multibody design is never served the closed form's entry.
TEST_F(ServerTest, ModelIsPartOfTheKey) {
  const json closed = {{"bicycle", {{"preset", "benchmark"}}}, {"model", "closed-form"}};
  const json multi = {{"bicycle", {{"preset", "benchmark"}}}, {"model", "multibody"}};
  auto a = post("/api/v1/matrices", closed);
  ASSERT_TRUE(json_answer(a));
  EXPECT_FALSE(a->has_header("X-Bikestab-Cache"));  // the closed form is not cached
  EXPECT_EQ(json::parse(a->body).at("model"), "closed-form");
  auto b = post("/api/v1/matrices", multi);
  ASSERT_TRUE(json_answer(b, "miss"));
  EXPECT_EQ(json::parse(b->body).at("model"), "multibody");

  // Sweeps are cached for both models, each under its own key.
  json closed_sweep = closed, multi_sweep = multi;
  closed_sweep["speeds"] = multi_sweep["speeds"] = {{"from", 0}, {"to", 10}, {"step", 1}};
  EXPECT_TRUE(json_answer(post("/api/v1/sweep", closed_sweep), "miss"));
  auto ms = post("/api/v1/sweep", multi_sweep);
  ASSERT_TRUE(json_answer(ms, "miss"));
  EXPECT_EQ(json::parse(ms->body).at("model"), "multibody");
  auto cs = post("/api/v1/sweep", closed_sweep);
  ASSERT_TRUE(json_answer(cs, "hit"));
  EXPECT_EQ(json::parse(cs->body).at("model"), "closed-form");
}

TEST_F(ServerTest, OpenApiDocumentsEveryRoute) {
  auto r = client->Get("/api/v1/openapi.json");
  ASSERT_TRUE(json_answer(r));
  const json doc = json::parse(r->body);
  EXPECT_EQ(doc.at("openapi").get<std::string>().substr(0, 2), "3.");
  for (const Route& route : api_routes()) {
    std::string method(route.method);
    for (char& c : method) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    ASSERT_TRUE(doc.at("paths").contains(std::string(route.path)))
        << route.path << " is missing from the OpenAPI document";
    const json& op = doc["paths"][std::string(route.path)];
    ASSERT_TRUE(op.contains(method)) << route.method << " " << route.path << " is missing from the OpenAPI document";
    EXPECT_TRUE(op[method].contains("responses"));
  }
  // ... and documents nothing that is not a route.
  std::size_t operations = 0;
  for (const auto& [path, ops] : doc.at("paths").items()) operations += ops.size();
  EXPECT_EQ(operations, api_routes().size());

  // Every $ref points at something that exists.
  std::vector<const json*> stack = {&doc};
  while (!stack.empty()) {
    const json* j = stack.back();
    stack.pop_back();
    if (j->is_object() && j->contains("$ref")) {
      const std::string ref = (*j)["$ref"];
      ASSERT_EQ(ref.rfind("#/", 0), 0u) << ref;
      EXPECT_NO_THROW((void)doc.at(json::json_pointer(ref.substr(1)))) << ref << " does not resolve";
    }
    if (j->is_structured())
      for (const auto& child : *j) stack.push_back(&child);
  }
}

TEST_F(ServerTest, DocumentedExamplesGiveTheDocumentedResponses) {
  const json doc = json::parse(std::string(openapi_document()));
  auto resolve = [&](const json& schema) -> const json& {
    return schema.contains("$ref") ? doc.at(json::json_pointer(schema["$ref"].get<std::string>().substr(1))) : schema;
  };
  for (const Route& route : api_routes()) {
    // The studies' examples answer 202 and need a stored study: tests/studies_test.cpp runs them.
    if (route.path.rfind("/api/v1/studies", 0) == 0) continue;
    std::string path(route.path);
    const json& op = doc["paths"][path][route.method == "GET" ? "get" : "post"];
    for (const auto& param : op.value("parameters", json::array())) {
      std::string placeholder = "{";
      placeholder.append(param["name"].get<std::string>()).append("}");
      path.replace(path.find(placeholder), placeholder.size(), param.at("example").get<std::string>());
    }
    auto r = route.method == "GET" ? client->Get(path.c_str())
                                   : post(path, op.at("requestBody").at("content").at(kJson).at("example"));
    ASSERT_TRUE(r) << path;
    ASSERT_EQ(r->status, 200) << route.method << " " << path << ": " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), kJson);
    const json& schema = resolve(op["responses"]["200"]["content"][kJson]["schema"]);
    const json body = json::parse(r->body);
    for (const auto& field : schema.value("required", json::array()))
      EXPECT_TRUE(body.contains(field.get<std::string>())) << path << " lacks the documented field " << field;
    if (schema.contains("properties")) {
      for (const auto& [key, value] : body.items())
        EXPECT_TRUE(schema["properties"].contains(key)) << path << " answers the undocumented field " << key;
    }
  }
}

TEST_F(ServerTest, WebPagePlaceholderWhenAssetsAreNotBuilt) {
  auto r = client->Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(r->body.find("web assets were not built"), std::string::npos);
}

TEST(ServerBind, ASecondServerOnAPortInUseFailsWithAClearMessage) {
  TempDir dir;
  Options o;
  o.port = 0;
  o.db_path = dir.file("first.db");
  o.log = [](const std::string&) {};
  Server first(o);
  first.start();
  Options again = o;
  again.port = first.port();
  again.db_path = dir.file("second.db");
  try {
    Server second(again);
    FAIL() << "a second server bound port " << again.port;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot bind 127.0.0.1:" + std::to_string(again.port)), std::string::npos)
        << e.what();
  }
}

TEST(ServerWeb, ServesTheBuiltWebAssets) {
  TempDir dir;
  fs::create_directories(dir.file("web"));
  std::ofstream(dir.file("web/index.html")) << "<html>the page</html>";
  std::ofstream(dir.file("web/app.js")) << "console.log(1);";
  Options o;
  o.port = 0;
  o.db_path = dir.file("cache.db");
  o.web_dir = dir.file("web");
  o.log = [](const std::string&) {};
  Server server(o);
  server.start();
  httplib::Client c("127.0.0.1", server.port());
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->body, "<html>the page</html>");
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  auto js = c.Get("/app.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_EQ(js->body, "console.log(1);");
  auto outside = c.Get("/../cache.db");
  ASSERT_TRUE(outside);
  EXPECT_EQ(outside->status, 404);
  EXPECT_EQ(c.Get("/api/v1/health")->status, 200);  // the API is not shadowed
}

TEST_F(ServerTest, OneLogLinePerRequest) {
  ASSERT_TRUE(client->Get("/api/v1/health"));
  // A multibody band, whose linearisation the cache keeps, and closed-form eigenvalues, which it
  // does not (core/pipeline.h).
  ASSERT_TRUE(post("/api/v1/band", json{{"bicycle", {{"preset", "benchmark"}}}, {"model", "multibody"}}));
  ASSERT_TRUE(post("/api/v1/eigenvalues", json{{"bicycle", {{"preset", "benchmark"}}}, {"speed", 5.0}}));
  ASSERT_TRUE(client->Get("/nowhere"));
  // Request lines (events such as a studies queue have no "method"), found by path: each is
  // written once its response is sent, not necessarily in order.
  auto requests = [&] {
    std::vector<json> lines;
    std::lock_guard lock(log_mutex);
    for (const auto& line : log_lines)
      if (json j = json::parse(line); j.contains("method")) lines.push_back(std::move(j));
    return lines;
  };
  ASSERT_TRUE(eventually([&] { return requests().size() >= 4; }));
  const auto lines = requests();
  ASSERT_EQ(lines.size(), 4u);  // one per request, no more
  std::map<std::string, json> by_path;
  for (const auto& j : lines) by_path[j.at("path")] = j;
  ASSERT_EQ(by_path.size(), 4u);
  const json& health = by_path["/api/v1/health"];
  EXPECT_EQ(health.at("method"), "GET");
  EXPECT_EQ(health.at("status"), 200);
  EXPECT_TRUE(health.at("duration_ms").is_number());
  EXPECT_TRUE(health.at("time").is_string());
  const json& band = by_path["/api/v1/band"];
  EXPECT_EQ(band.at("method"), "POST");
  EXPECT_EQ(band.at("status"), 200);
  EXPECT_EQ(band.at("cache"), "miss");
  EXPECT_TRUE(band.at("duration_ms").is_number());
  const json& eigen = by_path["/api/v1/eigenvalues"];
  EXPECT_EQ(eigen.at("status"), 200);
  EXPECT_FALSE(eigen.contains("cache")) << eigen.dump();  // not a cached result
  EXPECT_EQ(by_path["/nowhere"].at("status"), 404);
}

// ---- Errors ----

TEST_F(ServerTest, MalformedJsonIs400) {
  auto p = expect_problem(post("/api/v1/band", std::string(R"({"bicycle": {"preset": "benchmark"})")), 400,
                          "malformed-json");
  EXPECT_NE(p.at("detail").get<std::string>().find("not valid JSON"), std::string::npos);
  expect_problem(post("/api/v1/eigenvalues", std::string("")), 400, "malformed-json");
  expect_problem(post("/api/v1/eigenvalues", std::string("{'bicycle': 1}")), 400, "malformed-json");
  expect_problem(post("/api/v1/eigenvalues", std::string("{\"speed\": 5} trailing")), 400, "malformed-json");
  // Nesting is bounded (no deep recursion on hostile input).
  const std::string deep = std::string(10000, '[') + std::string(10000, ']');
  auto d = expect_problem(post("/api/v1/band", deep), 400, "malformed-json");
  EXPECT_NE(d.at("detail").get<std::string>().find("nested deeper than 32"), std::string::npos);
}

// A key given twice is not a choice between two values: 400, naming the key.
TEST_F(ServerTest, DuplicateKeysAre400NamingTheKey) {
  auto p = expect_problem(
      post("/api/v1/band", std::string(R"({"bicycle": {"preset": "benchmark"}, "bicycle": {"preset": "benchmark"}})")),
      400, "malformed-json");
  EXPECT_EQ(p.at("detail"), "the key 'bicycle' is given twice; each key of an object may appear once") << p.dump();
  // Also a key within a bicycle, named by its path; also when both values are the same.
  auto nested = expect_problem(
      post("/api/v1/band", std::string(R"({"bicycle": {"preset": "benchmark", "overrides": {"c": 0.08, "c": 0.08}}})")),
      400, "malformed-json");
  EXPECT_NE(nested.at("detail").get<std::string>().find("'bicycle.overrides.c' is given twice"), std::string::npos)
      << nested.dump();
  EXPECT_EQ(client->Get("/api/v1/health")->status, 200);
}

TEST_F(ServerTest, WrongTypesNameTheField) {
  expect_invalid(post("/api/v1/eigenvalues", json{{"bicycle", {{"preset", "benchmark"}}}, {"speed", "5"}}), {"speed"});
  expect_invalid(post("/api/v1/eigenvalues", json{{"bicycle", "benchmark"}, {"speed", 5}}), {"bicycle"});
  expect_invalid(post("/api/v1/band", json{{"bicycle", {{"preset", 7}}}}), {"bicycle.preset"});
  expect_invalid(post("/api/v1/band", json{{"bicycle", {{"preset", "benchmark"}}}, {"model", 1}}), {"model"});
  expect_invalid(post("/api/v1/band", json{{"bicycle", {{"preset", "benchmark"}}}, {"model", "exact"}}), {"model"});
  expect_invalid(post("/api/v1/band", json{{"bicycle", {{"preset", "benchmark"}, {"overrides", {{"c", true}}}}}}),
                 {"bicycle.overrides.c"});
  expect_invalid(post("/api/v1/band", json::array({1, 2})), {"body"});
  auto p = expect_invalid(post("/api/v1/sweep", json{{"bicycle", {{"preset", "benchmark"}}}, {"speeds", "fast"}}),
                          {"speeds"});
  EXPECT_EQ(p["errors"][0]["value"], "\"fast\"");
}

TEST_F(ServerTest, UnknownAndMissingFieldsAreNamed) {
  auto p = expect_invalid(
      post("/api/v1/eigenvalues", json{{"bicycle", {{"preset", "benchmark"}}}, {"speed", 5}, {"sped", 5}}), {"sped"});
  EXPECT_EQ(p["errors"][0]["message"], "unknown field (allowed: bicycle, speed, model)");
  expect_invalid(post("/api/v1/eigenvalues", json{{"bicycle", {{"preset", "benchmark"}}}}), {"speed"});
  expect_invalid(post("/api/v1/band", json::object()), {"bicycle"});
  expect_invalid(post("/api/v1/band", json{{"bicycle", {{"preset", "benchmark"}, {"overrides", {{"wheelbase", 1}}}}}}),
                 {"bicycle.overrides.wheelbase"});
  expect_invalid(post("/api/v1/band", json{{"bicycle", {{"preset", "no-such-bike"}}}}), {"bicycle.preset"});
  expect_invalid(
      post("/api/v1/sweep", json{{"bicycle", {{"preset", "benchmark"}}}, {"speeds", {{"from", 0}, {"to", 1}}}}),
      {"speeds.step"});
  // Several broken fields are reported together.
  expect_invalid(
      post("/api/v1/eigenvalues",
           json{{"bicycle", {{"preset", "benchmark"}, {"overrides", {{"mB", -1}}}}}, {"speed", "x"}, {"extra", 1}}),
      {"extra", "bicycle.overrides.mB", "speed"});
}

TEST_F(ServerTest, NonFiniteNumbersAreRefusedOnTheirField) {
  auto overflow = expect_invalid(
      post("/api/v1/eigenvalues", std::string(R"({"bicycle": {"preset": "benchmark"}, "speed": 1e400})")), {"speed"});
  EXPECT_EQ(overflow["errors"][0]["value"], "1e400");
  auto nan = expect_invalid(
      post("/api/v1/eigenvalues", std::string(R"({"bicycle": {"preset": "benchmark"}, "speed": NaN})")), {"speed"});
  EXPECT_EQ(nan["errors"][0]["value"], "NaN");
  auto inf = expect_invalid(
      post("/api/v1/band", std::string(R"({"bicycle": {"preset": "benchmark", "overrides": {"c": -Infinity}}})")),
      {"bicycle.overrides.c"});
  EXPECT_EQ(inf["errors"][0]["value"], "-Infinity");
  expect_invalid(
      post("/api/v1/sweep", std::string(R"({"bicycle": {"preset": "benchmark"}, "speeds": [1, 2, -1e999]})")),
      {"speeds[2]"});
}

// A number that a double cannot hold but as 0 or a subnormal is not the number written.
TEST_F(ServerTest, UnderflowingNumbersAreRefusedOnTheirField) {
  const std::string rule =
      "must be 0 or of magnitude at least 2.2250738585072014e-308 (this one underflows a double and would be read as "
      "0 or with lost digits)";
  auto zero = expect_invalid(
      post("/api/v1/band", std::string(R"({"bicycle": {"preset": "benchmark", "overrides": {"c": 1e-400}}})")),
      {"bicycle.overrides.c"});
  EXPECT_EQ(zero["errors"][0]["value"], "1e-400");
  EXPECT_EQ(zero["errors"][0]["message"], rule);
  auto subnormal = expect_invalid(
      post("/api/v1/sweep", std::string(R"({"bicycle": {"preset": "benchmark"}, "speeds": [1, -4.9e-324]})")),
      {"speeds[1]"});
  EXPECT_EQ(subnormal["errors"][0]["value"], "-4.9e-324");
  // Zero written as zero, and the smallest normal double, are numbers like any other.
  EXPECT_TRUE(json_answer(
      post("/api/v1/eigenvalues", std::string(R"({"bicycle": {"preset": "benchmark"}, "speed": 0e-400})"))));
  EXPECT_TRUE(
      json_answer(post("/api/v1/eigenvalues",
                       std::string(R"({"bicycle": {"preset": "benchmark"}, "speed": 2.2250738585072014e-308})"))));
}

// Sevilla front frames kilometres away: no pitch puts the front wheel on the ground, a 422 on
// the field (it was a 500 from the model's contact solver).
TEST_F(ServerTest, SevillaBicyclesWithNoFrontContactAre422NamingTheField) {
  for (const auto& [field, value] : {std::pair{"z4", 1e4}, std::pair{"x4", -1e6}}) {
    const json body = {{"bicycle", {{"preset", "sevilla-thesis"}, {"overrides", {{field, value}}}}},
                       {"model", "multibody"}};
    auto p = expect_invalid(post("/api/v1/band", body), {std::string("bicycle.overrides.") + field});
    EXPECT_EQ(p["errors"][0]["value"], format_number(value));
    EXPECT_EQ(p["errors"][0]["message"].get<std::string>().rfind("no pitch puts the front wheel on the ground", 0), 0u)
        << p.dump();
  }
}

TEST_F(ServerTest, UnrealisableBicyclesAreRefusedWithTheRule) {
  auto p =
      expect_invalid(post("/api/v1/band", json{{"bicycle", {{"preset", "benchmark"}, {"overrides", {{"mB", 0}}}}}}),
                     {"bicycle.overrides.mB"});
  EXPECT_EQ(p["errors"][0]["value"], "0");
  EXPECT_EQ(p["errors"][0]["message"], "must be > 0");
  json params = params_to_json(benchmark_params());
  params["zB"] = 0.5;  // mass centre below the ground
  params.erase("IFyy");
  expect_invalid(post("/api/v1/matrices", json{{"bicycle", {{"parameters", params}}}}), {"bicycle.parameters.IFyy"});
  params["IFyy"] = 0.28;
  expect_invalid(post("/api/v1/matrices", json{{"bicycle", {{"parameters", params}}}}), {"bicycle.parameters.zB"});
  // A rule broken by the combination of an override and the preset's own numbers.
  auto triangle = expect_invalid(
      post("/api/v1/band", json{{"bicycle", {{"preset", "benchmark"}, {"overrides", {{"IBxx", 100.0}}}}}}),
      {"bicycle.overrides.IBxx"});
  EXPECT_NE(triangle["errors"][0]["message"].get<std::string>().find("triangle"), std::string::npos) << triangle.dump();
}

TEST_F(ServerTest, OutOfRangeSpeedsAreRefused) {
  auto p = expect_invalid(post("/api/v1/eigenvalues", json{{"bicycle", {{"preset", "benchmark"}}}, {"speed", -0.5}}),
                          {"speed"});
  EXPECT_EQ(p["errors"][0]["value"], "-0.5");
  EXPECT_EQ(p["errors"][0]["message"], "speed must be a finite number of m/s in [0, 100]");
  expect_invalid(
      post("/api/v1/eigenvalues", json{{"bicycle", {{"preset", "benchmark"}}}, {"speed", limits::kMaxSpeed * 1.5}}),
      {"speed"});
  expect_invalid(post("/api/v1/sweep", json{{"bicycle", {{"preset", "benchmark"}}},
                                            {"speeds", {{"from", 0}, {"to", 101}, {"step", 1}}}}),
                 {"speeds.to"});
  expect_invalid(post("/api/v1/sweep",
                      json{{"bicycle", {{"preset", "benchmark"}}}, {"speeds", {{"from", 5}, {"to", 1}, {"step", 1}}}}),
                 {"speeds.to"});
  expect_invalid(post("/api/v1/sweep",
                      json{{"bicycle", {{"preset", "benchmark"}}}, {"speeds", {{"from", 0}, {"to", 1}, {"step", 0}}}}),
                 {"speeds.step"});
}

// At most limits::kMaxSweepSpeeds (20,000) speeds a sweep, as a grid or as an array (an array
// of 20,001 speeds is ~80 KB of JSON, well within the body limit).
TEST_F(ServerTest, OversizedSweepsAreRefusedBeforeAnyWork) {
  ASSERT_EQ(limits::kMaxSweepSpeeds, 20'000u);
  // A tiny step is counted, not allocated.
  auto p = expect_invalid(post("/api/v1/sweep", json{{"bicycle", {{"preset", "benchmark"}}},
                                                     {"speeds", {{"from", 0}, {"to", 100}, {"step", 1e-12}}}}),
                          {"speeds.step"});
  EXPECT_EQ(p["errors"][0]["value"], "1e-12");
  EXPECT_EQ(p["errors"][0]["message"],
            "gives 100000000000001 speeds; at most 20000 speeds per sweep (take a larger step or a narrower range)");
  // One speed too many, as a grid ...
  auto grid = expect_invalid(post("/api/v1/sweep", json{{"bicycle", {{"preset", "benchmark"}}},
                                                        {"speeds", {{"from", 0}, {"to", 100}, {"step", 0.005}}}}),
                             {"speeds.step"});
  EXPECT_EQ(grid["errors"][0]["message"],
            "gives 20001 speeds; at most 20000 speeds per sweep (take a larger step or a narrower range)");
  // ... and as an array.
  const std::string too_many =
      json{{"bicycle", {{"preset", "benchmark"}}}, {"speeds", std::vector<double>(limits::kMaxSweepSpeeds + 1, 1.0)}}
          .dump();
  ASSERT_LT(too_many.size(), kMaxBodyBytes);
  auto array = expect_invalid(post("/api/v1/sweep", too_many), {"speeds"});
  EXPECT_EQ(array["errors"][0]["value"], "20001 speeds");
  EXPECT_EQ(array["errors"][0]["message"], "at most 20000 speeds per sweep");
  expect_invalid(post("/api/v1/sweep", json{{"bicycle", {{"preset", "benchmark"}}}, {"speeds", json::array()}}),
                 {"speeds"});
  // The largest sweeps allowed go through, as a grid and as an array.
  auto ok = post("/api/v1/sweep", json{{"bicycle", {{"preset", "benchmark"}}},
                                       {"speeds", {{"from", 0}, {"to", 99.995}, {"step", 0.005}}}});
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(json::parse(ok->body).at("speeds").size(), limits::kMaxSweepSpeeds);
  auto ok_array = post("/api/v1/sweep", json{{"bicycle", {{"preset", "benchmark"}}},
                                             {"speeds", std::vector<double>(limits::kMaxSweepSpeeds, 1.0)}});
  ASSERT_TRUE(ok_array);
  EXPECT_EQ(ok_array->status, 200);
  EXPECT_EQ(json::parse(ok_array->body).at("speeds").size(), limits::kMaxSweepSpeeds);
}

TEST_F(ServerTest, OversizedBodiesAre413) {
  const std::string big = R"({"bicycle": {"preset": "benchmark"}, "pad": ")" + std::string(kMaxBodyBytes, 'x') + "\"}";
  auto p = expect_problem(post("/api/v1/band", big), 413, "payload-too-large");
  EXPECT_NE(p.at("detail").get<std::string>().find(std::to_string(kMaxBodyBytes)), std::string::npos);
  // Sent in chunks (no Content-Length), the limit holds too.
  std::string chunked =
      "POST /api/v1/band HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
      "Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n";
  const std::string piece(60000, ' ');
  for (int i = 0; i < 6; ++i) chunked += "ea60\r\n" + piece + "\r\n";
  chunked += "0\r\n\r\n";
  const std::string raw = raw_request(server->port(), chunked);
  EXPECT_EQ(raw_status(raw), 413) << raw.substr(0, 300);
  EXPECT_EQ(json::parse(raw_body(raw)).at("type"), "/problems/payload-too-large");
  EXPECT_EQ(client->Get("/api/v1/health")->status, 200);
}

TEST_F(ServerTest, ChunkedBodiesWithinTheLimitWork) {
  const std::string body = json{{"bicycle", {{"preset", "benchmark"}}}}.dump();
  char size[16];
  std::snprintf(size, sizeof size, "%zx", body.size());
  const std::string raw = raw_request(server->port(),
                                      "POST /api/v1/matrices HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                      "Content-Type: application/json\r\nTransfer-Encoding: chunked\r\n"
                                      "Connection: close\r\n\r\n" +
                                          std::string(size) + "\r\n" + body + "\r\n0\r\n\r\n");
  EXPECT_EQ(raw_status(raw), 200) << raw.substr(0, 300);
  EXPECT_EQ(raw_body(raw), fresh("matrices", "benchmark"));
}

TEST_F(ServerTest, NonJsonContentTypeIs415) {
  auto r = client->Post("/api/v1/band", R"({"bicycle": {"preset": "benchmark"}})", "text/plain");
  auto p = expect_problem(r, 415, "unsupported-media-type");
  EXPECT_NE(p.at("detail").get<std::string>().find("text/plain"), std::string::npos);
  auto charset =
      client->Post("/api/v1/band", R"({"bicycle": {"preset": "benchmark"}})", "application/json; charset=utf-8");
  ASSERT_TRUE(charset);
  EXPECT_EQ(charset->status, 200);
}

TEST_F(ServerTest, UnknownRoutesAre404) {
  for (const char* path :
       {"/api/v1/nothing", "/api/v2/health", "/api/v1/health/", "/api/v1/bicycles/benchmark/extra"}) {
    auto p = expect_problem(client->Get(path), 404, "not-found");
    EXPECT_EQ(p.at("instance"), path);
  }
  expect_problem(post("/api/v1/nothing", json{{"bicycle", {{"preset", "benchmark"}}}}), 404, "not-found");
}

TEST_F(ServerTest, WrongMethodsAre405WithAllow) {
  auto get_band = client->Get("/api/v1/band");
  auto p = expect_problem(get_band, 405, "method-not-allowed");
  EXPECT_EQ(get_band->get_header_value("Allow"), "POST, OPTIONS");
  auto post_health = post("/api/v1/health", json::object());
  expect_problem(post_health, 405, "method-not-allowed");
  EXPECT_EQ(post_health->get_header_value("Allow"), "GET, HEAD, OPTIONS");
  expect_problem(client->Put("/api/v1/bicycles/benchmark", "{}", kJson), 405, "method-not-allowed");
  expect_problem(client->Delete("/api/v1/sweep"), 405, "method-not-allowed");
  expect_problem(client->Patch("/api/v1/eigenvalues", "{}", kJson), 405, "method-not-allowed");
  auto options = client->Options("/api/v1/band");
  ASSERT_TRUE(options);
  EXPECT_EQ(options->status, 204);
  EXPECT_EQ(options->get_header_value("Allow"), "POST, OPTIONS");
  auto head = client->Head("/api/v1/health");
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
}

TEST_F(ServerTest, GarbageOnTheWireGetsAProblemAndTheServerKeepsServing) {
  for (const std::string& bytes :
       {std::string("TRACE /api/v1/health HTTP/1.1\r\nHost: x\r\n\r\n"), std::string("NONSENSE\r\n\r\n"),
        std::string("GET /" + std::string(20000, 'a') + " HTTP/1.1\r\nHost: x\r\n\r\n"),
        std::string("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03\r\n\r\n", 15)}) {
    const std::string raw = raw_request(server->port(), bytes);
    if (!raw.empty()) {
      EXPECT_GE(raw_status(raw), 400) << raw.substr(0, 200);
      EXPECT_LT(raw_status(raw), 500) << raw.substr(0, 200);
      EXPECT_NE(raw.find("application/problem+json"), std::string::npos) << raw.substr(0, 300);
    }
  }
  EXPECT_EQ(client->Get("/api/v1/health")->status, 200);
}

// On the multibody model, whose linearisations the cache keeps: each thread asks for five
// designs of its own three times each, so 20 answers are misses and 40 hits.
TEST_F(ServerTest, ConcurrentClientsGetTheirOwnAnswers) {
  constexpr int kThreads = 4, kEach = 15;
  std::atomic<int> wrong{0}, hits{0}, misses{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      httplib::Client c("127.0.0.1", server->port());
      c.set_keep_alive(true);
      for (int i = 0; i < kEach; ++i) {
        const double trail = 0.02 + 0.01 * t + 0.0005 * (i % 5);  // repeats: hits and misses mixed
        auto r =
            c.Post("/api/v1/band", json{{"bicycle", benchmark_design(trail)}, {"model", "multibody"}}.dump(), kJson);
        const std::string expected = fresh_for("band", benchmark_design(trail), Model::multibody);
        if (!r || r->status != 200 || r->body != expected) {
          ++wrong;
          continue;
        }
        const std::string cache = r->get_header_value("X-Bikestab-Cache");
        if (cache == "hit")
          ++hits;
        else if (cache == "miss")
          ++misses;
        else
          ++wrong;
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(misses, 20);
  EXPECT_EQ(hits, 40);
}

// A study evaluation and an API request computing the same thing (the linearisation of a
// multibody design) share its entry (core/pipeline.h): a sweep study over the one design the API
// has computed makes one evaluation (a sweep evaluates its grid points, not its base design,
// studies/runner.cpp), answered from the cache.
TEST_F(ServerTest, AStudyEvaluationIsAnsweredFromAnEntryTheApiWrote) {
  auto m = post("/api/v1/matrices", json{{"bicycle", benchmark_design(0.09)}, {"model", "multibody"}});
  ASSERT_TRUE(json_answer(m, "miss"));
  const json study = json::parse(R"({"kind": "sweep", "base": {"preset": "benchmark"}, "model": "multibody",
                                     "sweep": {"axes": [{"parameter": "c", "values": [0.09]}]}})");
  auto created = post("/api/v1/studies", study);
  ASSERT_TRUE(created);
  ASSERT_EQ(created->status, 202) << created->body;
  const std::string at = "/api/v1/studies/" + std::to_string(json::parse(created->body).at("id").get<std::int64_t>());
  json status;
  ASSERT_TRUE(eventually([&] {
    auto r = client->Get(at.c_str());
    if (!r || r->status != 200) return false;
    status = json::parse(r->body);
    const std::string st = status.value("status", "");
    return st == "succeeded" || st == "failed" || st == "cancelled";
  })) << status.dump();
  ASSERT_EQ(status.at("status"), "succeeded") << status.dump();
  EXPECT_EQ(status.at("cache_hits"), 1);
  auto res = client->Get((at + "/result").c_str());
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const json result = json::parse(res->body);
  EXPECT_EQ(result.at("evaluations"), 1);
  ASSERT_EQ(result.at("points").size(), 1u);
  EXPECT_EQ(result.at("points")[0].at("values").at("c"), 0.09);
  EXPECT_EQ(result.at("statistics").at("cache_hits"), 1);
  EXPECT_EQ(result.at("statistics").at("cache_misses"), 0);
  EXPECT_EQ(result.at("statistics").at("not_computed"), 0);
  // The entry is still the one the API wrote: its matrices are served from it again.
  auto again = post("/api/v1/matrices", json{{"bicycle", benchmark_design(0.09)}, {"model", "multibody"}});
  ASSERT_TRUE(json_answer(again, "hit"));
  EXPECT_EQ(again->body, m->body);
}

// ---- The real executable: kill -9 and graceful shutdown ----

struct Child {
  pid_t pid = -1;
  int port = 0;
};

// Starts `bikestab serve` on a free port with its log in `log_path`; waits for its "listening" line.
Child spawn_serve(const std::string& db, const std::string& log_path) {
  Child c;
  c.pid = fork();
  if (c.pid == 0) {
    // Only async-signal-safe calls between fork and exec.
    const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (log < 0 || ::dup2(log, 2) < 0) _exit(127);
    execl(BIKESTAB_BINARY, BIKESTAB_BINARY, "serve", "--host", "127.0.0.1", "--port", "0", "--db", db.c_str(),
          "--threads", "8", static_cast<char*>(nullptr));
    _exit(127);
  }
  eventually([&] {
    std::ifstream in(log_path);
    std::string line;
    while (std::getline(in, line)) {
      const std::string port = digits_after(line, "\"url\":\"http://127.0.0.1:");
      if (!port.empty()) {
        c.port = std::stoi(port);
        return true;
      }
    }
    return false;
  });
  return c;
}

// A band request for the benchmark with trail `c` on the multibody model, whose linearisation
// the cache keeps (one row per design).
std::string multibody_request(double c) {
  return json{{"bicycle", benchmark_design(c)}, {"model", "multibody"}}.dump();
}

std::int64_t rows(const std::string& db) {
  store::Database d(db);
  auto st = d.prepare("SELECT count(*) FROM results");
  return st.step() ? st.integer(0) : -1;
}

TEST(ServeProcess, DatabaseSurvivesKillMinus9) {
  TempDir dir;
  const std::string db = dir.file("k.db");
  Child c = spawn_serve(db, dir.file("serve.log"));
  ASSERT_GT(c.port, 0) << "bikestab serve did not start";
  httplib::Client client("127.0.0.1", c.port);
  constexpr int kFirst = 20;
  for (int i = 0; i < kFirst; ++i) {
    auto r = client.Post("/api/v1/band", multibody_request(0.05 + 0.001 * i), kJson);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200);
  }
  ASSERT_TRUE(eventually([&] { return rows(db) == kFirst; })) << "results were not committed";

  // Kill it while writes are going on.
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    httplib::Client w("127.0.0.1", c.port);
    for (int i = 0; !stop; ++i) w.Post("/api/v1/band", multibody_request(0.2 + 1e-6 * i), kJson);
  });
  eventually([&] { return rows(db) > kFirst + 20; });
  ASSERT_EQ(kill(c.pid, SIGKILL), 0);
  int status = 0;
  waitpid(c.pid, &status, 0);
  stop = true;
  writer.join();
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  {
    store::Database d(db);
    EXPECT_EQ(d.integrity_check(), "ok");
    EXPECT_EQ(d.schema_version(), store::latest_schema_version());
    auto st = d.prepare("SELECT key, bytes, canonical, result FROM results");
    std::int64_t n = 0;
    while (st.step()) {
      ++n;
      // Each row is the multibody linearisation of the design its text names (what the cache
      // keeps of a band, core/pipeline.h), under that design's key.
      const std::string text = st.text(2);
      EXPECT_NE(text.find("\nkind linearisation\nmodel multibody\nparametrisation benchmark\n"), std::string::npos)
          << text;
      const std::size_t c_at = text.find("\nc ");
      ASSERT_NE(c_at, std::string::npos) << text;
      const double trail = std::strtod(text.c_str() + c_at + 3, nullptr);
      const Design design = design_of(benchmark_design(trail), Model::multibody);
      const StoreKey key = design_key("linearisation", design);
      EXPECT_EQ(st.integer(0), static_cast<std::int64_t>(key.hash));
      EXPECT_EQ(st.blob(1), key.bytes);
      EXPECT_EQ(text, key_text(key.bytes));
      // The value: the 17 numbers of a fresh multibody linearisation, bit for bit.
      const Canonical m = fresh_linearisation(design);
      const std::string value = st.text(3);
      EXPECT_EQ(value, linearisation_text(m));
      const std::vector<double> stored = numbers_of(value), computed = numbers_of(m);
      ASSERT_EQ(stored.size(), 17u) << value;
      for (std::size_t k = 0; k < stored.size(); ++k)
        EXPECT_EQ(std::bit_cast<std::uint64_t>(stored[k]), std::bit_cast<std::uint64_t>(computed[k]))
            << k << " " << value;
    }
    EXPECT_GE(n, kFirst + 20);
  }
  // A new server on the same file serves the committed results.
  Options o;
  o.port = 0;
  o.db_path = db;
  o.log = [](const std::string&) {};
  Server s(o);
  s.start();
  httplib::Client again("127.0.0.1", s.port());
  auto r = again.Post("/api/v1/band", multibody_request(0.05), kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("X-Bikestab-Cache"), "hit");
  EXPECT_EQ(r->body, fresh_for("band", benchmark_design(0.05), Model::multibody));
}

TEST(ServeProcess, SigtermShutsDownGracefullyAndCommitsPendingResults) {
  TempDir dir;
  const std::string db = dir.file("t.db");
  Child c = spawn_serve(db, dir.file("serve.log"));
  ASSERT_GT(c.port, 0) << "bikestab serve did not start";
  httplib::Client client("127.0.0.1", c.port);
  auto r = client.Post("/api/v1/band", multibody_request(0.09), kJson);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  ASSERT_EQ(kill(c.pid, SIGTERM), 0);
  int status = 0;
  waitpid(c.pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(rows(db), 1);
  std::ifstream in(dir.file("serve.log"));
  std::stringstream log;
  log << in.rdbuf();
  EXPECT_NE(log.str().find(R"("event":"stopping","signal":"SIGTERM")"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find(R"("event":"stopped")"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find(R"("path":"/api/v1/band")"), std::string::npos) << log.str();
}


// ---- BicycleParameters files and the band's uncertainty (docs/BICYCLEPARAMETERS.md) ----

std::string bp_file(const std::string& rel) {
  std::ifstream in(BIKESTAB_TEST_DATA_DIR "/../../data/bicycleparameters/bicycles/" + rel, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST_F(ServerTest, BandOfABicycleParametersFileCarriesItsUncertainty) {
  const std::string text = bp_file("Browser/RawData/BrowserMeasured.txt");
  auto r = post("/api/v1/band", json{{"bicycle", {{"bicycleparameters", {{"measured_txt", text}}}}}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json j = json::parse(r->body);
  EXPECT_EQ(j["uncertainty"]["method"], "first-order");
  EXPECT_GT(j["uncertainty"]["weave_speed"]["std"].get<double>(), 0);
  // Monte Carlo on request, of a preset's own standard deviations
  auto mc = post("/api/v1/band", json{{"bicycle", {{"preset", "browser"}}},
                                      {"uncertainty", {{"method", "monte-carlo"}, {"samples", 500}, {"seed", 2}}}});
  ASSERT_TRUE(mc);
  ASSERT_EQ(mc->status, 200) << mc->body;
  EXPECT_EQ(json::parse(mc->body)["uncertainty"]["samples"], 500);
  // without either, the answer is the plain band
  auto plain = post("/api/v1/band", json{{"bicycle", {{"preset", "browser"}}}});
  ASSERT_TRUE(plain);
  EXPECT_FALSE(json::parse(plain->body).contains("uncertainty"));
}

TEST_F(ServerTest, BadBicycleParametersFilesAre422NamingFileLineAndRule) {
  std::string text = bp_file("Browser/RawData/BrowserMeasured.txt");
  text.replace(text.find("TcB1 = 1.71730688911"), 20, "TcB1 = 0");
  auto r = post("/api/v1/band", json{{"bicycle", {{"bicycleparameters", {{"measured_txt", text}}}}}});
  const json p = expect_invalid(r, {"bicycle.bicycleparameters.measured_txt:38: TcB1"});
  EXPECT_EQ(p["errors"][0]["message"], "a period must be positive");
  auto unknown = post("/api/v1/band", json{{"bicycle", {{"bicycleparameters",
                                                         {{"benchmark_txt", bp_file("Browser/Parameters/BrowserBenchmark.txt") + "foo = 1\n"},
                                                          {"file", "BrowserBenchmark.txt"}}}}}});
  expect_invalid(unknown, {"BrowserBenchmark.txt:27: foo"});
  auto samples = post("/api/v1/band", json{{"bicycle", {{"preset", "browser"}}},
                                           {"uncertainty", {{"method", "monte-carlo"}, {"samples", 1}}}});
  expect_invalid(samples, {"uncertainty.samples"});
  auto none = post("/api/v1/band", json{{"bicycle", {{"preset", "benchmark"}}}, {"uncertainty", json::object()}});
  expect_invalid(none, {"uncertainty"});
  // the server keeps serving
  auto again = post("/api/v1/band", json{{"bicycle", {{"preset", "benchmark"}}}});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200);
}


TEST_F(ServerTest, ConvertReadsABicycleParametersFileAndWritesOne) {
  const std::string text = bp_file("Rigid/RawData/RigidMeasured.txt");
  auto r = post("/api/v1/convert", json{{"bicycle", {{"bicycleparameters", {{"measured_txt", text}}}}}, {"to", "benchmark"}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json j = json::parse(r->body);
  EXPECT_EQ(j["parameters"].size(), 26u);
  EXPECT_GT(j["std_dev"]["lam"].get<double>(), 0);
  // the JSON is itself a bicycle: same band as the file
  auto a = post("/api/v1/band", json{{"bicycle", {{"parameters", j["parameters"]}}}});
  auto b = post("/api/v1/band", json{{"bicycle", {{"bicycleparameters", {{"measured_txt", text}}}}}});
  ASSERT_TRUE(a && b);
  EXPECT_EQ(json::parse(a->body)["weave_speed"], json::parse(b->body)["weave_speed"]);
  auto t = post("/api/v1/convert", json{{"bicycle", {{"preset", "benchmark"}}}, {"to", "bicycleparameters"}});
  ASSERT_TRUE(t);
  ASSERT_EQ(t->status, 200);
  EXPECT_EQ(t->body.substr(0, 4), "w = ");
  auto bad = post("/api/v1/convert", json{{"bicycle", {{"preset", "benchmark"}}}, {"to", "yaml"}});
  expect_invalid(bad, {"to"});
}

}  // namespace
}  // namespace bikestab::server
