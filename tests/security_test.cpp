// Access control and retention (docs/SECURITY.md, docs/API.md "Access" and "Retention"):
// the rules of server/access.h as pure functions, then against real servers on this machine's
// addresses (a non-loopback one when it has one) and real SQLite files: the bearer token off
// loopback, the Host allow-list, CORS, DELETE, the studies' and the database's limits, the
// WAL's truncation and the cache's byte bound.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <arpa/inet.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/design_key.h"
#include "server/access.h"
#include "server/server.h"
#include "store/database.h"
#include "store/result_cache.h"
#include "store/studies_store.h"
#include "tests/temp_dir.h"
#include "tests/test_support.h"

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace bikestab {
namespace {

using nlohmann::json;
using server::AccessOptions;
using server::AccessRequest;
using server::check_access;
using test::TempDir;

constexpr const char* kJson = "application/json";
constexpr const char* kToken = "0123456789abcdef0123456789abcdef";

AccessRequest request(std::string_view method, std::string_view path, std::optional<std::string_view> host) {
  AccessRequest rq;
  rq.method = method;
  rq.path = path;
  rq.host = host;
  rq.host_headers = host ? 1 : 0;
  return rq;
}

std::string header(const server::AccessDecision& d, const std::string& name) {
  for (const auto& [n, v] : d.headers)
    if (n == name) return v;
  return {};
}

bool has_cors_header(const server::AccessDecision& d) {
  return std::any_of(d.headers.begin(), d.headers.end(),
                     [](const auto& h) { return h.first.rfind("Access-Control-", 0) == 0; });
}

// ---- The rules, as functions ----

TEST(AccessRules, LoopbackAddresses) {
  for (const char* h : {"127.0.0.1", "127.1.2.3", "::1", "[::1]", "localhost"})
    EXPECT_TRUE(server::is_loopback(h)) << h;
  for (const char* h : {"0.0.0.0", "::", "10.0.0.5", "127.0.0.1.example.org", "localhost.example.org", "128.0.0.1", ""})
    EXPECT_FALSE(server::is_loopback(h)) << h;
}

TEST(AccessRules, ConstantTimeEqualIsEquality) {
  EXPECT_TRUE(server::constant_time_equal(kToken, kToken));
  EXPECT_FALSE(server::constant_time_equal(kToken, std::string(kToken) + "0"));  // a prefix
  EXPECT_FALSE(server::constant_time_equal(std::string(kToken) + "0", kToken));
  EXPECT_FALSE(server::constant_time_equal(kToken, ""));
  EXPECT_FALSE(server::constant_time_equal("", kToken));
  EXPECT_TRUE(server::constant_time_equal("", ""));
  std::string other = kToken;
  other.back() = 'e';
  EXPECT_FALSE(server::constant_time_equal(other, kToken));
}

TEST(AccessRules, OptionsAreChecked) {
  auto message = [](const AccessOptions& o, const char* host) {
    try {
      server::check_access_options(o, host);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message({}, "127.0.0.1"), "");
  EXPECT_EQ(message({}, "0.0.0.0"),
            "--host 0.0.0.0: listening beyond loopback needs a bearer token for the write routes; give it with "
            "--token-file FILE or the environment variable BIKESTAB_TOKEN (docs/SECURITY.md)");
  EXPECT_EQ(message({.token = kToken}, "0.0.0.0"), "");
  EXPECT_EQ(message({.token = "short"}, "127.0.0.1"),
            "the bearer token (5 characters) must be at least 16 visible ASCII characters without spaces, e.g. "
            "`openssl rand -hex 32`");
  EXPECT_NE(message({.token = "0123456789 abcdef"}, "127.0.0.1"), "");
  EXPECT_EQ(message({.allowed_hosts = {"bikes.example.org:8080"}}, "127.0.0.1"),
            "--allow-host 'bikes.example.org:8080': must be a host name or address without a port (IPv6 in "
            "brackets, [::1])");
  EXPECT_EQ(message({.allowed_hosts = {"bikes.example.org", "[fe80::1]", "10.0.0.5"}}, "127.0.0.1"), "");
  EXPECT_EQ(message({.cors_origins = {"https://bikes.example.org/"}}, "127.0.0.1"),
            "--cors-origin 'https://bikes.example.org/': must be an origin, scheme://host[:port] in lower case with "
            "no path, e.g. https://bikes.example.org");
  EXPECT_NE(message({.cors_origins = {"bikes.example.org"}}, "127.0.0.1"), "");
  EXPECT_EQ(message({.cors_origins = {"https://bikes.example.org", "http://localhost:5173"}}, "127.0.0.1"), "");
}

TEST(AccessRules, HostAllowList) {
  const AccessOptions o{.allowed_hosts = {"bikes.example.org"}};
  for (const char* host : {"localhost", "localhost:8080", "127.0.0.1", "127.0.0.1:8080", "[::1]", "[::1]:8080",
                           "LOCALHOST:1", "bikes.example.org", "Bikes.Example.Org:443"})
    EXPECT_FALSE(check_access(o, "127.0.0.1", request("GET", "/api/v1/health", host)).refusal) << host;
  // The listening address itself, when it is one address.
  EXPECT_FALSE(check_access(o, "10.1.2.3", request("GET", "/", "10.1.2.3:8080")).refusal);
  EXPECT_FALSE(check_access(o, "fe80::1", request("GET", "/", "[fe80::1]:8080")).refusal);
  for (const char* host : {"evil.example", "evil.example:8080", "127.0.0.1.evil.example", "localhost.evil.example",
                           "bikes.example.org.evil.example", "10.1.2.3", "[::2]", ""}) {
    const auto d = check_access(o, "0.0.0.0", request("GET", "/api/v1/health", host));
    ASSERT_TRUE(d.refusal) << host;
    EXPECT_EQ(d.refusal->status, 421);
    EXPECT_EQ(d.refusal->type, "misdirected-request");
  }
  EXPECT_EQ(check_access({}, "0.0.0.0", request("GET", "/", "evil.example:80")).refusal->detail,
            "this server does not answer for the host 'evil.example:80' (allowed: localhost, 127.0.0.1, [::1])");
  // No Host: not a browser (HTTP/1.0), nothing to rebind; two: ambiguous.
  EXPECT_FALSE(check_access(o, "127.0.0.1", request("GET", "/", std::nullopt)).refusal);
  AccessRequest two = request("GET", "/", "localhost");
  two.host_headers = 2;
  EXPECT_EQ(check_access(o, "127.0.0.1", two).refusal->status, 400);
}

TEST(AccessRules, CorsIsOffByDefaultAndOnForAllowedOrigins) {
  AccessRequest pre = request("OPTIONS", "/api/v1/studies", "localhost:8080");
  pre.origin = "https://bikes.example.org";
  pre.preflight_method = "POST";
  // Off: no Access-Control-* header, the preflight goes to the router (204 Allow, no CORS).
  auto d = check_access({}, "127.0.0.1", pre);
  EXPECT_FALSE(d.refusal);
  EXPECT_FALSE(d.preflight);
  EXPECT_TRUE(d.headers.empty());
  // On for that origin.
  const AccessOptions on{.cors_origins = {"https://bikes.example.org"}};
  d = check_access(on, "127.0.0.1", pre);
  EXPECT_TRUE(d.preflight);
  EXPECT_EQ(header(d, "Access-Control-Allow-Origin"), "https://bikes.example.org");
  EXPECT_EQ(header(d, "Access-Control-Allow-Methods"), "GET, HEAD, POST, DELETE, OPTIONS");
  EXPECT_EQ(header(d, "Access-Control-Allow-Headers"), "Authorization, Content-Type");
  EXPECT_EQ(header(d, "Vary"), "Origin");
  // Another origin: no CORS grant, but Vary (the answer depends on Origin).
  pre.origin = "https://evil.example";
  d = check_access(on, "127.0.0.1", pre);
  EXPECT_FALSE(d.preflight);
  EXPECT_FALSE(has_cors_header(d));
  EXPECT_EQ(header(d, "Vary"), "Origin");
  // A simple read from the allowed origin.
  AccessRequest get = request("GET", "/api/v1/health", "localhost");
  get.origin = "https://bikes.example.org";
  d = check_access(on, "127.0.0.1", get);
  EXPECT_EQ(header(d, "Access-Control-Allow-Origin"), "https://bikes.example.org");
  EXPECT_FALSE(d.preflight);
}

TEST(AccessRules, WritesNeedTheTokenWhenThereIsOne) {
  const AccessOptions o{.token = kToken};
  // Reads and the four computations stay open.
  for (const auto& [method, path] : std::vector<std::pair<const char*, const char*>>{{"GET", "/api/v1/studies"},
                                                                                     {"HEAD", "/api/v1/studies/1"},
                                                                                     {"OPTIONS", "/api/v1/studies"},
                                                                                     {"POST", "/api/v1/band"},
                                                                                     {"POST", "/api/v1/sweep"},
                                                                                     {"POST", "/api/v1/eigenvalues"},
                                                                                     {"POST", "/api/v1/matrices"}})
    EXPECT_FALSE(check_access(o, "0.0.0.0", request(method, path, "127.0.0.1")).refusal) << method << " " << path;
  // Every other method and path is a write (a route added later is protected by default).
  for (const auto& [method, path] : std::vector<std::pair<const char*, const char*>>{{"POST", "/api/v1/studies"},
                                                                                     {"DELETE", "/api/v1/studies/3"},
                                                                                     {"PUT", "/api/v1/studies/3"},
                                                                                     {"PATCH", "/api/v1/band"},
                                                                                     {"POST", "/api/v1/band/x"}}) {
    const auto d = check_access(o, "0.0.0.0", request(method, path, "127.0.0.1"));
    ASSERT_TRUE(d.refusal) << method << " " << path;
    EXPECT_EQ(d.refusal->status, 401);
    EXPECT_EQ(d.refusal->type, "unauthorized");
    EXPECT_EQ(header(d, "WWW-Authenticate"), "Bearer realm=\"bikestab\"");
  }
  AccessRequest rq = request("POST", "/api/v1/studies", "127.0.0.1");
  EXPECT_EQ(check_access(o, "0.0.0.0", rq).refusal->detail,
            "POST /api/v1/studies changes the server's state and needs `Authorization: Bearer <token>` (none was "
            "sent)");
  rq.authorization = "Basic dXNlcjpwYXNz";
  EXPECT_EQ(check_access(o, "0.0.0.0", rq).refusal->detail,
            "POST /api/v1/studies changes the server's state and needs `Authorization: Bearer <token>` (the "
            "Authorization header is not a bearer token)");
  const std::string wrong = "Bearer " + std::string(kToken).substr(1) + "x";
  rq.authorization = wrong;
  auto d = check_access(o, "0.0.0.0", rq);
  EXPECT_EQ(d.refusal->status, 401);
  EXPECT_EQ(d.refusal->detail, "the bearer token is not this server's");
  EXPECT_EQ(header(d, "WWW-Authenticate"), "Bearer realm=\"bikestab\", error=\"invalid_token\"");
  const std::string right = "Bearer " + std::string(kToken), lower_scheme = "bearer " + std::string(kToken);
  for (const std::string& a : {right, lower_scheme}) {
    rq.authorization = a;
    EXPECT_FALSE(check_access(o, "0.0.0.0", rq).refusal) << a;
  }
  // Without a token (loopback only) writes are open.
  EXPECT_FALSE(check_access({}, "127.0.0.1", request("POST", "/api/v1/studies", "127.0.0.1")).refusal);
}

TEST(AccessRules, BrowserWritesFromForeignPagesAreRefused) {
  AccessRequest rq = request("POST", "/api/v1/studies", "127.0.0.1:8080");
  rq.origin = "http://127.0.0.1:8080";  // the server's own page
  EXPECT_FALSE(check_access({}, "127.0.0.1", rq).refusal);
  for (const char* origin : {"http://evil.example", "http://127.0.0.1:3000", "null"}) {
    rq.origin = origin;
    const auto d = check_access({}, "127.0.0.1", rq);
    ASSERT_TRUE(d.refusal) << origin;
    EXPECT_EQ(d.refusal->status, 403);
    EXPECT_EQ(d.refusal->type, "forbidden-origin");
  }
  rq.origin = "https://bikes.example.org";
  EXPECT_FALSE(check_access({.cors_origins = {"https://bikes.example.org"}}, "127.0.0.1", rq).refusal);
  // Behind a proxy that forwards the name only (Host without a port), the page's name is matched.
  AccessRequest proxied = request("DELETE", "/api/v1/studies/1", "bikes.example.org");
  proxied.origin = "https://bikes.example.org:8443";
  EXPECT_FALSE(check_access({.allowed_hosts = {"bikes.example.org"}}, "0.0.0.0", proxied).refusal);
  proxied.origin = "https://evil.example:8443";
  EXPECT_EQ(check_access({.allowed_hosts = {"bikes.example.org"}}, "0.0.0.0", proxied).refusal->status, 403);
  // A read from a foreign page is answered (without a CORS grant the browser withholds it).
  AccessRequest read = request("POST", "/api/v1/band", "127.0.0.1:8080");
  read.origin = "http://evil.example";
  EXPECT_FALSE(check_access({}, "127.0.0.1", read).refusal);
}

// ---- Real servers ----

// An IPv4 address of this machine other than loopback, or nullopt.
std::optional<std::string> non_loopback_address() {
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return std::nullopt;
  std::optional<std::string> out;
  for (ifaddrs* a = list; a && !out; a = a->ifa_next) {
    if (!a->ifa_addr || a->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
    if (inet_ntop(AF_INET, &in->sin_addr, text, sizeof text) && !server::is_loopback(text)) out = text;
  }
  freeifaddrs(list);
  return out;
}

json tiny_sweep(const std::string& name, int steps = 3, double to = 0.1) {
  return {{"kind", "sweep"},
          {"name", name},
          {"base", {{"preset", "benchmark"}}},
          {"sweep", {{"axes", {{{"parameter", "c"}, {"from", 0.0}, {"to", to}, {"steps", steps}}}}}}};
}

server::Options with_studies(server::StudyWorkerOptions w) {
  server::Options o;
  o.studies = w;
  return o;
}

class RealServer : public ::testing::Test {
 protected:
  // Starts a server on `host` (connecting through 127.0.0.1 when it is a wildcard).
  void start(server::Options o) {
    o.port = 0;
    if (o.db_path == server::Options{}.db_path) o.db_path = dir.file("api.db");
    o.log = [this](const std::string& line) {
      std::lock_guard lock(log_mutex);
      log += line + "\n";
    };
    connect_to = o.host == "0.0.0.0" ? "127.0.0.1" : o.host;
    srv = std::make_unique<server::Server>(o);
    srv->start();
    client = std::make_unique<httplib::Client>(connect_to, srv->port());
  }
  void TearDown() override {
    client.reset();
    srv.reset();
  }
  json status(std::int64_t id) {
    auto r = client->Get(("/api/v1/studies/" + std::to_string(id)).c_str());
    return r && r->status == 200 ? json::parse(r->body) : json();
  }
  json wait_until_ended(std::int64_t id) {
    json s;
    EXPECT_TRUE(test::eventually(
        [&] {
          s = status(id);
          const std::string st = s.value("status", "");
          return st == "succeeded" || st == "failed" || st == "cancelled";
        },
        std::chrono::seconds(120)));
    return s;
  }
  std::string logged() {
    std::lock_guard lock(log_mutex);
    return log;
  }
  TempDir dir;
  std::string connect_to;
  std::unique_ptr<server::Server> srv;
  std::unique_ptr<httplib::Client> client;
  std::mutex log_mutex;
  std::string log;
};

TEST_F(RealServer, RefusesToListenBeyondLoopbackWithoutAToken) {
  server::Options o;
  o.host = "0.0.0.0";
  o.port = 0;
  o.db_path = dir.file("x.db");
  o.log = [](const std::string&) {};
  EXPECT_THROW(server::Server{o}, std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(o.db_path));  // refused before anything was opened
}

TEST_F(RealServer, OffLoopbackWritesNeedTheTokenAndReadsStayOpen) {
  // Where it listens decides: this machine's own address when it has one, else every address.
  server::Options o;
  o.host = non_loopback_address().value_or("0.0.0.0");
  o.access.token = kToken;
  o.studies = {.workers = 1, .max_queued = 4};
  start(o);
  SCOPED_TRACE("listening on " + o.host + ", connecting to " + connect_to);
  const std::string spec = tiny_sweep("token").dump();

  auto r = client->Post("/api/v1/studies", spec, kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
  EXPECT_EQ(r->get_header_value("WWW-Authenticate"), "Bearer realm=\"bikestab\"");
  EXPECT_EQ(json::parse(r->body)["type"], "/problems/unauthorized");
  r = client->Post("/api/v1/studies", {{"Authorization", "Bearer wrong-token-0123456789"}}, spec, kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  EXPECT_EQ(r->get_header_value("WWW-Authenticate"), "Bearer realm=\"bikestab\", error=\"invalid_token\"");
  EXPECT_EQ(client->Get("/api/v1/studies")->body, "[]");  // nothing was stored

  const httplib::Headers auth{{"Authorization", std::string("Bearer ") + kToken}};
  r = client->Post("/api/v1/studies", auth, spec, kJson);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const std::int64_t id = json::parse(r->body)["id"];
  EXPECT_EQ(wait_until_ended(id)["status"], "succeeded");

  // Reads: open.
  for (const std::string& path :
       std::vector<std::string>{"/api/v1/health", "/api/v1/studies", "/api/v1/studies/" + std::to_string(id),
                                "/api/v1/studies/" + std::to_string(id) + "/result", "/api/v1/openapi.json"}) {
    r = client->Get(path.c_str());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << path;
  }
  r = client->Post("/api/v1/band", R"({"bicycle": {"preset": "benchmark"}})", kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);

  // DELETE: 401 without, 200 with.
  const std::string path = "/api/v1/studies/" + std::to_string(id);
  r = client->Delete(path.c_str());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  EXPECT_EQ(status(id)["status"], "succeeded");
  r = client->Delete(path.c_str(), auth);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body), json({{"id", id}, {"deleted", true}}));
}

TEST_F(RealServer, WithATokenOnLoopbackWritesNeedItToo) {
  server::Options o;
  o.access.token = kToken;
  o.studies = {.workers = 0, .max_queued = 4};
  start(o);
  auto r = client->Post("/api/v1/studies", tiny_sweep("x").dump(), kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  r = client->Post("/api/v1/studies", {{"Authorization", std::string("Bearer ") + kToken}}, tiny_sweep("x").dump(),
                   kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 202);
}

TEST_F(RealServer, ForeignHostIsRefused) {
  server::Options o;
  o.access.allowed_hosts = {"bikes.example.org"};
  start(o);
  const std::string port = std::to_string(srv->port());
  for (const std::string& host :
       std::vector<std::string>{"evil.example", "evil.example:" + port, "127.0.0.1.evil.example:" + port}) {
    auto r = client->Get("/api/v1/health", {{"Host", host}});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 421) << host;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
    EXPECT_EQ(json::parse(r->body)["type"], "/problems/misdirected-request");
    // A rebound page's write is refused before anything else is read.
    r = client->Post("/api/v1/studies", {{"Host", host}}, tiny_sweep("rebound").dump(), kJson);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 421);
  }
  for (const std::string& host :
       std::vector<std::string>{"127.0.0.1:" + port, "localhost:" + port, "bikes.example.org"}) {
    auto r = client->Get("/api/v1/health", {{"Host", host}});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << host;
  }
  EXPECT_EQ(client->Get("/api/v1/studies")->body, "[]");
}

TEST_F(RealServer, CorsOffByDefault) {
  start({});
  const httplib::Headers preflight{{"Origin", "https://bikes.example.org"},
                                   {"Access-Control-Request-Method", "POST"},
                                   {"Access-Control-Request-Headers", "content-type"}};
  auto r = client->Options("/api/v1/studies", preflight);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 204);
  EXPECT_EQ(r->get_header_value("Allow"), "GET, HEAD, POST, OPTIONS");
  for (const auto& [name, value] : r->headers) EXPECT_NE(name.rfind("Access-Control-", 0), 0u) << name;
  r = client->Get("/api/v1/health", {{"Origin", "https://bikes.example.org"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  for (const auto& [name, value] : r->headers) EXPECT_NE(name.rfind("Access-Control-", 0), 0u) << name;
  // A foreign page's write (a form or a fetch that skipped the preflight) is refused.
  r = client->Post("/api/v1/studies", {{"Origin", "https://bikes.example.org"}}, tiny_sweep("x").dump(), kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_EQ(json::parse(r->body)["type"], "/problems/forbidden-origin");
}

TEST_F(RealServer, CorsOnForAnAllowedOrigin) {
  server::Options o;
  o.access.cors_origins = {"https://bikes.example.org"};
  start(o);
  auto r = client->Options("/api/v1/studies", {{"Origin", "https://bikes.example.org"},
                                               {"Access-Control-Request-Method", "POST"},
                                               {"Access-Control-Request-Headers", "authorization, content-type"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 204);
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), "https://bikes.example.org");
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Methods"), "GET, HEAD, POST, DELETE, OPTIONS");
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Headers"), "Authorization, Content-Type");
  EXPECT_EQ(r->get_header_value("Access-Control-Max-Age"), "600");
  EXPECT_EQ(r->get_header_value("Vary"), "Origin");
  EXPECT_TRUE(r->body.empty());
  r = client->Post("/api/v1/band", {{"Origin", "https://bikes.example.org"}}, R"({"bicycle": {"preset": "benchmark"}})",
                   kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), "https://bikes.example.org");
  EXPECT_EQ(r->get_header_value("Vary"), "Origin");
  // The allowed origin may write; another one gets no grant.
  r = client->Post("/api/v1/studies", {{"Origin", "https://bikes.example.org"}}, tiny_sweep("x").dump(), kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 202);
  r = client->Options("/api/v1/studies",
                      {{"Origin", "https://evil.example"}, {"Access-Control-Request-Method", "POST"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 204);
  EXPECT_FALSE(r->has_header("Access-Control-Allow-Origin"));
}

// ---- `bikestab serve`: the token's sources and the warning ----

struct Child {
  pid_t pid = -1;
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ServeCommand, TokenFromAFileNeverTheCommandLine) {
  TempDir dir;
  const std::string db = dir.file("s.db"), log = dir.file("serve.log"), token = dir.file("token");
  // Refused beyond loopback without a token, before opening anything.
  auto r = test::run_cli("serve --host 0.0.0.0 --port 0 --db " + db, true);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("listening beyond loopback needs a bearer token"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(db));
  std::ofstream(token) << "\n";
  r = test::run_cli("serve --host 0.0.0.0 --port 0 --db " + db + " --token-file " + token, true);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--token-file " + token + ": the first line is empty"), std::string::npos) << r.out;
  r = test::run_cli("serve --host 127.0.0.1 --port 0 --db " + db + " --token " + kToken, true);
  EXPECT_EQ(r.status, 2);  // no such flag
  std::ofstream(token) << kToken << "\n";
  r = test::run_cli("serve --port 0 --db " + db + " --cache-bytes 100 --max-db-bytes 100", true);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--cache-bytes 100 must be below --max-db-bytes 100"), std::string::npos) << r.out;

  // With the token file: it listens, warns, and writes need the token.
  Child c;
  c.pid = fork();
  if (c.pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0 || ::dup2(fd, 2) < 0) _exit(127);
    execl(BIKESTAB_BINARY, BIKESTAB_BINARY, "serve", "--host", "0.0.0.0", "--port", "0", "--db", db.c_str(),
          "--token-file", token.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int port = 0;
  ASSERT_TRUE(test::eventually(
      [&] {
        const std::string text = read_file(log);
        const std::string marker = "\"url\":\"http://0.0.0.0:";
        const auto at = text.find(marker);
        if (at != std::string::npos) port = std::atoi(text.c_str() + at + marker.size());
        return port > 0;
      },
      std::chrono::seconds(30)));
  const std::string text = read_file(log);
  EXPECT_NE(text.find("\"event\":\"warning\",\"message\":\"listening on 0.0.0.0 beyond loopback: every read route is "
                      "public; the write routes (POST and DELETE on /api/v1/studies) need the bearer token"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find(kToken), std::string::npos);  // never logged
  httplib::Client client("127.0.0.1", port);
  auto res = client.Post("/api/v1/studies", tiny_sweep("x").dump(), kJson);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 401);
  res = client.Post("/api/v1/studies", {{"Authorization", std::string("Bearer ") + kToken}}, tiny_sweep("x").dump(),
                    kJson);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 202);
  ::kill(c.pid, SIGTERM);
  int st = 0;
  ::waitpid(c.pid, &st, 0);
  c.pid = -1;
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
}

// ---- Retention ----

std::int64_t rows(store::Database& db, const std::string& sql) {
  auto st = db.prepare(sql);
  return st.step() ? st.integer(0) : -1;
}

std::int64_t file_size(const std::string& path) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  return ec ? 0 : static_cast<std::int64_t>(n);
}

TEST_F(RealServer, ADeletedStudyIsGoneWithItsResult) {
  start(with_studies({.workers = 1, .max_queued = 4}));
  auto submit = [&](const json& spec) {
    auto r = client->Post("/api/v1/studies", spec.dump(), kJson);
    EXPECT_TRUE(r && r->status == 202);
    return r ? json::parse(r->body)["id"].get<std::int64_t>() : 0;
  };
  // Two studies of one spec share one stored document; a third has its own.
  const std::int64_t a = submit(tiny_sweep("a")), b = submit(tiny_sweep("a")), c = submit(tiny_sweep("c", 4));
  for (const std::int64_t id : {a, b, c}) EXPECT_EQ(wait_until_ended(id)["status"], "succeeded");
  const std::string result_a = client->Get(("/api/v1/studies/" + std::to_string(a) + "/result").c_str())->body;
  store::Database db(dir.file("api.db"));
  EXPECT_EQ(rows(db, "SELECT count(*) FROM study_results"), 2);
  EXPECT_EQ(rows(db, "SELECT count(DISTINCT result_id) FROM studies WHERE id IN (" + std::to_string(a) + ", " +
                         std::to_string(b) + ")"),
            1);

  auto r = client->Delete(("/api/v1/studies/" + std::to_string(a)).c_str());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body), json({{"id", a}, {"deleted", true}}));
  for (const std::string& path : std::vector<std::string>{"/api/v1/studies/" + std::to_string(a),
                                                          "/api/v1/studies/" + std::to_string(a) + "/result"}) {
    r = client->Get(path.c_str());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 404) << path;
  }
  EXPECT_EQ(rows(db, "SELECT count(*) FROM studies WHERE id = " + std::to_string(a)), 0);
  EXPECT_EQ(rows(db, "SELECT count(*) FROM study_results"), 2);  // b still holds the document
  // b's result is a's, bit for bit, apart from its own statistics (both ran with no cache hits).
  EXPECT_EQ(client->Get(("/api/v1/studies/" + std::to_string(b) + "/result").c_str())->body, result_a);
  EXPECT_EQ(client->Delete(("/api/v1/studies/" + std::to_string(b)).c_str())->status, 200);
  EXPECT_EQ(rows(db, "SELECT count(*) FROM study_results"), 1);  // gone with its last study
  EXPECT_EQ(client->Delete(("/api/v1/studies/" + std::to_string(b)).c_str())->status, 404);
  EXPECT_EQ(rows(db, "SELECT count(*) FROM studies"), 1);

  // The CLI deletes likewise, and says why it will not delete a queued study.
  EXPECT_EQ(test::run_cli("study delete " + std::to_string(c) + " --db " + dir.file("api.db")).out,
            "study " + std::to_string(c) + " deleted\n");
  EXPECT_EQ(rows(db, "SELECT count(*) FROM study_results"), 0);
  EXPECT_EQ(client->Get(("/api/v1/studies/" + std::to_string(c)).c_str())->status, 404);
}

TEST_F(RealServer, StudyLimitEvictsTheOldestEndedAndRefusesWhenNoneHasEnded) {
  start(with_studies({.workers = 1, .max_queued = 8, .retention = {.max_studies = 3}}));
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 5; ++i) {
    auto r = client->Post("/api/v1/studies", tiny_sweep(std::to_string(i), 3 + i).dump(), kJson);
    ASSERT_TRUE(r && r->status == 202);
    ids.push_back(json::parse(r->body)["id"]);
    EXPECT_EQ(wait_until_ended(ids.back())["status"], "succeeded");
  }
  json list = json::parse(client->Get("/api/v1/studies")->body);
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0]["id"], ids[4]);
  EXPECT_EQ(list[2]["id"], ids[2]);
  EXPECT_EQ(client->Get(("/api/v1/studies/" + std::to_string(ids[0])).c_str())->status, 404);
  EXPECT_NE(
      logged().find("{\"event\":\"study-evicted\",\"id\":" + std::to_string(ids[0]) + ",\"limit\":\"max_studies\"}"),
      std::string::npos);
}

TEST_F(RealServer, NewStudyRefused507WhenNothingCanBeEvicted) {
  start(with_studies({.workers = 0, .max_queued = 8, .retention = {.max_studies = 2}}));
  for (int i = 0; i < 2; ++i) EXPECT_EQ(client->Post("/api/v1/studies", tiny_sweep("q").dump(), kJson)->status, 202);
  auto r = client->Post("/api/v1/studies", tiny_sweep("q").dump(), kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 507);
  const json p = json::parse(r->body);
  EXPECT_EQ(p["type"], "/problems/storage-full");
  EXPECT_EQ(p["detail"],
            "the database holds 2 studies, the limit is 2, and none has ended to make room (cancel one, or raise the "
            "limit)");
  // Cancelled (ended): evictable, so the next one is accepted.
  EXPECT_EQ(client->Delete("/api/v1/studies/1")->status, 200);
  EXPECT_EQ(client->Post("/api/v1/studies", tiny_sweep("q").dump(), kJson)->status, 202);
  EXPECT_EQ(client->Get("/api/v1/studies/1")->status, 404);
}

// 100 studies of distinct 4,000-point sweeps (about 1 MB of result each, the closed form: about
// 0.3 s each here), then one of 40,000 points (about 10 MB), into a database limited to 16 MB
// of pages: the file stays within the limit, the oldest studies are evicted, the newest keep
// their results, and the WAL ends truncated.
TEST_F(RealServer, HundredStudiesStayWithinTheDatabaseLimit) {
  constexpr std::int64_t kLimit = 16 << 20;
  const std::string path = dir.file("api.db");
  server::Options o = with_studies({.workers = 1, .max_queued = 128, .retention = {.max_bytes = kLimit}});
  o.db_path = path;
  start(o);
  auto sweep = [](int i, int steps) {
    json s = tiny_sweep("limit " + std::to_string(i), steps, 0.1 + 0.001 * i);
    return s;
  };
  std::vector<std::int64_t> ids;
  std::int64_t largest_file = 0;
  for (int i = 0; i < 100; ++i) {
    auto r = client->Post("/api/v1/studies", sweep(i, 4000).dump(), kJson);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 202) << r->body;
    ids.push_back(json::parse(r->body)["id"]);
    if (i % 10 == 9) {  // now and then: wait, and look at the file
      EXPECT_EQ(wait_until_ended(ids.back())["status"], "succeeded");
      largest_file = std::max(largest_file, file_size(path));
    }
  }
  EXPECT_EQ(wait_until_ended(ids.back())["status"], "succeeded");
  // The big one: its document alone is more than the WAL's size limit.
  auto r = client->Post("/api/v1/studies", sweep(100, 40000).dump(), kJson);
  ASSERT_TRUE(r && r->status == 202);
  const std::int64_t big = json::parse(r->body)["id"];
  EXPECT_EQ(wait_until_ended(big)["status"], "succeeded");
  r = client->Get(("/api/v1/studies/" + std::to_string(big) + "/result").c_str());
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_GT(r->body.size(), static_cast<std::size_t>(store::Database::kJournalSizeLimit));
  EXPECT_EQ(json::parse(r->body)["points"].size(), 40000u);
  largest_file = std::max(largest_file, file_size(path));

  store::Database db(path);
  std::printf("largest file %lld of %lld bytes, %lld in use, WAL %lld bytes, %zu studies kept\n",
              static_cast<long long>(largest_file), static_cast<long long>(kLimit),
              static_cast<long long>(db.used_bytes()), static_cast<long long>(file_size(path + "-wal")),
              json::parse(client->Get("/api/v1/studies")->body).size());
  EXPECT_LE(largest_file, kLimit);
  EXPECT_LE(db.used_bytes(), kLimit);
  EXPECT_LE(file_size(path + "-wal"), store::Database::kJournalSizeLimit);
  // Evicted oldest first: the survivors are the newest, each with its result.
  const json list = json::parse(client->Get("/api/v1/studies")->body);
  ASSERT_GE(list.size(), 1u);
  ASSERT_LT(list.size(), 20u);
  for (std::size_t k = 0; k < list.size(); ++k) {
    EXPECT_EQ(list[k]["status"], "succeeded");
    EXPECT_TRUE(list[k]["links"]["result"].is_string());
  }
  EXPECT_EQ(list[0]["id"], big);
  EXPECT_EQ(client->Get(("/api/v1/studies/" + std::to_string(ids[0])).c_str())->status, 404);
  EXPECT_NE(logged().find("\"limit\":\"max_bytes\""), std::string::npos);
}

// ---- The result cache's byte bound ----

TEST(CacheBytes, TheCacheStaysWithinItsByteBound) {
  TempDir dir;
  constexpr std::int64_t kBound = 256 * 1024;
  const std::string value(1000, 'v');
  std::vector<StoreKey> keys;
  {
    store::ResultCache cache(dir.file("c.db"), store::ResultCache::kDefaultMaxRows, kBound);
    for (int i = 0; i < 2000; ++i) {
      const std::string bytes = "key " + std::to_string(i);
      keys.push_back({bytes, key_hash(bytes)});
      cache.put(keys.back(), value + std::to_string(i));
      if (i % 100 == 99) {
        cache.flush();
        EXPECT_LE(cache.committed_bytes(), kBound) << i;
      }
    }
    cache.flush();
    EXPECT_LE(cache.committed_bytes(), kBound);
    // Trimmed to a tenth under the bound, never further than one batch beyond that.
    EXPECT_GE(cache.committed_bytes(), static_cast<std::int64_t>(0.9 * kBound) - 128 * 1100);
  }
  // The sizes are the bytes stored (computed here from the rows themselves), and the newest
  // rows are the ones kept.
  store::Database db(dir.file("c.db"));
  EXPECT_EQ(rows(db,
                 "SELECT count(*) FROM results WHERE size <> length(bytes) + length(CAST(canonical AS BLOB)) + "
                 "length(CAST(result AS BLOB))"),
            0);
  EXPECT_LE(rows(db,
                 "SELECT sum(length(bytes) + length(CAST(canonical AS BLOB)) + length(CAST(result AS BLOB))) "
                 "FROM results"),
            kBound);
  store::ResultCache again(dir.file("c.db"), store::ResultCache::kDefaultMaxRows, kBound);
  EXPECT_EQ(again.find(keys.back()), value + "1999");
  EXPECT_EQ(again.find(keys.front()), std::nullopt);
  // A smaller bound on reopening trims at once.
  store::ResultCache smaller(dir.file("c.db"), store::ResultCache::kDefaultMaxRows, 10'000);
  EXPECT_LE(smaller.committed_bytes(), 10'000);
  EXPECT_GT(smaller.committed_bytes(), 0);
  EXPECT_THROW(store::ResultCache(dir.file("c3.db"), store::ResultCache::kDefaultMaxRows, 0), store::StoreError);
}

}  // namespace
}  // namespace bikestab
