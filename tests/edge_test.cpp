// The server's edge (server/edge.h, server/static_files.h), attacked as a hostile client would:
// the real `bikestab serve` with 64 connections trickling header bytes, 64 idle sockets and
// slow bodies, a correct request answered meanwhile and SIGTERM honoured; a 20 MB header
// flood and the resident memory after it; Range, Content-Length and head limits; the web
// root's files (symlinks out, %00, types, security headers, ETag and 304).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "core/design_key.h"
#include "core/input.h"
#include "core/pipeline.h"
#include "core/presets.h"
#include "server/server.h"
#include "store/database.h"
#include "store/studies_store.h"
#include "tests/serve_process.h"
#include "tests/temp_dir.h"

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace bikestab::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using test::TempDir;

constexpr const char* kBandRequest = R"({"bicycle": {"preset": "benchmark"}})";

// A connected loopback socket (-1 when the connection failed), closed by the destructor.
class Socket {
 public:
  explicit Socket(int port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~Socket() {
    if (fd_ >= 0) ::close(fd_);
  }
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;

  bool connected() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  // Sends all of `bytes`; false when the peer stopped taking them.
  bool send(std::string_view bytes) const {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }
  // One response (its head, and its body by Content-Length), or what came before the
  // connection closed or `limit` passed. Bytes of a next response are kept for the next call.
  std::string response(std::chrono::milliseconds limit = std::chrono::milliseconds(10'000)) {
    std::string& out = pending_;
    const auto deadline = Clock::now() + limit;
    char buf[4096];
    for (;;) {
      const auto head = out.find("\r\n\r\n");
      if (head != std::string::npos) {
        const auto cl = out.find("Content-Length: ");
        const std::size_t length =
            cl != std::string::npos && cl < head ? std::stoul(out.substr(cl + 16, out.find("\r\n", cl) - cl - 16)) : 0;
        if (out.size() >= head + 4 + length) {
          std::string one = out.substr(0, head + 4 + length);
          out.erase(0, one.size());
          return one;
        }
      }
      if (Clock::now() >= deadline) break;
      const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now()).count();
      timeval tv{static_cast<time_t>(left / 1'000'000), static_cast<suseconds_t>(left % 1'000'000)};
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) break;
      out.append(buf, static_cast<std::size_t>(n));
    }
    return std::exchange(out, {});
  }
  // Whether the server closed the connection (recv gives 0 or an error) within `limit`.
  bool closed_by_peer(std::chrono::milliseconds limit) const {
    timeval tv{static_cast<time_t>(limit.count() / 1000), static_cast<suseconds_t>(limit.count() % 1000 * 1000)};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char c = 0;
    for (;;) {
      const ssize_t n = ::recv(fd_, &c, 1, 0);
      if (n == 0) return true;
      if (n < 0) return errno != EAGAIN && errno != EWOULDBLOCK;
    }
  }

 private:
  int fd_;
  std::string pending_;
};

int status_of(const std::string& response) {
  return response.size() > 12 ? std::atoi(response.substr(9, 3).c_str()) : 0;
}
std::string body_of(const std::string& response) {
  const auto p = response.find("\r\n\r\n");
  return p == std::string::npos ? "" : response.substr(p + 4);
}
// The value of header `name` (as the server spells it) in a raw response; "" when absent.
std::string header_of(const std::string& response, const std::string& name) {
  const std::string head = response.substr(0, response.find("\r\n\r\n"));
  const auto at = head.find("\r\n" + name + ": ");
  if (at == std::string::npos) return "";
  const auto from = at + 4 + name.size();
  return head.substr(from, head.find("\r\n", from) - from);
}

std::string post_text(const std::string& path, const std::string& body, const std::string& extra = "") {
  return "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: " +
         std::to_string(body.size()) + "\r\n" + extra + "\r\n" + body;
}

// The benchmark's band as the pipeline serialises it, computed here.
std::string fresh_band() {
  Workspace ws;
  return band_json(make_design(parse_bicycle(json{{"preset", "benchmark"}}), Model::closed_form), ws);
}

long resident_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  return -1;
}

// ---- The real process under slow and idle clients ----

TEST(EdgeProcess, SlowAndIdleClientsStarveNoOneAndSigtermEndsItWithinTwoSeconds) {
  TempDir dir;
  test::ServeProcess serve(dir.file("edge.db"), dir.file("serve.log"));
  ASSERT_GT(serve.port(), 0) << "bikestab serve did not start";
  constexpr int kSlow = 64, kIdle = 64, kSlowBodies = 16;
  std::vector<std::unique_ptr<Socket>> slow, idle, bodies;
  for (int i = 0; i < kSlow; ++i) slow.push_back(std::make_unique<Socket>(serve.port()));
  for (int i = 0; i < kIdle; ++i) idle.push_back(std::make_unique<Socket>(serve.port()));
  for (int i = 0; i < kSlowBodies; ++i) bodies.push_back(std::make_unique<Socket>(serve.port()));
  for (const auto& s : slow) ASSERT_TRUE(s->connected());
  for (const auto& s : idle) ASSERT_TRUE(s->connected());
  // Heads complete, bodies of 100 bytes sent a byte at a time.
  for (const auto& s : bodies)
    ASSERT_TRUE(
        s->send("POST /api/v1/band HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                "Content-Length: 100\r\n\r\n{"));
  // One header byte a second on each slow connection, while the test runs.
  std::atomic<bool> trickling{true};
  std::thread trickle([&] {
    const std::string head = "GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: aaaaaaaaaaaaaaaaaaaa";
    for (std::size_t k = 0; trickling && k < head.size(); ++k) {
      for (const auto& s : slow) s->send(head.substr(k, 1));
      for (const auto& s : bodies) s->send(" ");
      for (int t = 0; trickling && t < 10; ++t) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // every connection accepted and trickling

  // A correct request, meanwhile: answered within 1 s, with the pipeline's band.
  const auto t0 = Clock::now();
  Socket client(serve.port());
  ASSERT_TRUE(client.send(post_text("/api/v1/band", kBandRequest)));
  const std::string answer = client.response(std::chrono::milliseconds(5000));
  const auto took = Clock::now() - t0;
  EXPECT_EQ(status_of(answer), 200) << answer;
  EXPECT_EQ(body_of(answer), fresh_band());
  EXPECT_LT(took, std::chrono::seconds(1)) << std::chrono::duration<double>(took).count() << " s";

  // Work the stop must not lose: a multibody band (a cache row to commit) and a running study.
  httplib::Client api("127.0.0.1", serve.port());
  auto mb =
      api.Post("/api/v1/band", R"({"bicycle": {"preset": "benchmark"}, "model": "multibody"})", "application/json");
  ASSERT_TRUE(mb);
  ASSERT_EQ(mb->status, 200) << mb->body;
  const json sweep = {{"kind", "sweep"},
                      {"base", {{"preset", "benchmark"}}},
                      {"model", "multibody"},
                      {"sweep",
                       {{"axes",
                         {{{"parameter", "c"}, {"from", 0.05}, {"to", 0.1}, {"steps", 200}},
                          {{"parameter", "lam"}, {"from", 0.3}, {"to", 0.4}, {"steps", 200}}}}}}};
  auto submitted = api.Post("/api/v1/studies", sweep.dump(), "application/json");
  ASSERT_TRUE(submitted);
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const std::int64_t study = json::parse(submitted->body)["id"];

  // SIGTERM with all of them connected: the process ends within 2 s, exit 0.
  const auto t1 = Clock::now();
  ::kill(serve.pid(), SIGTERM);
  int status = 0;
  bool ended = false;
  while (Clock::now() - t1 < std::chrono::seconds(5)) {
    if (::waitpid(serve.pid(), &status, WNOHANG) == serve.pid()) {
      ended = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto stop_took = Clock::now() - t1;
  trickling = false;
  trickle.join();
  ASSERT_TRUE(ended) << "bikestab serve still runs 5 s after SIGTERM";
  serve.mark_reaped();
  EXPECT_LT(stop_took, std::chrono::seconds(2)) << std::chrono::duration<double>(stop_took).count() << " s";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  // Nothing lost: the band's linearisation is committed, the study waits for the next start
  // (requeued by the stop) or has finished.
  store::Database db(dir.file("edge.db"));
  auto rows = db.prepare("SELECT count(*) FROM results WHERE canonical LIKE '%kind linearisation%'");
  ASSERT_TRUE(rows.step());
  EXPECT_GE(rows.integer(0), 1);
  const auto row = store::StudiesStore(dir.file("edge.db")).get(study);
  ASSERT_TRUE(row);
  EXPECT_TRUE(row->status == "queued" || row->status == "succeeded") << row->status;
}

// Resident memory from /proc/PID/status after 20 MB of small headers on one connection: the head
// is refused (431) at 32 KiB, the rest read and dropped, and the server keeps serving.
TEST(EdgeProcess, TwentyMegabytesOfHeadersLeaveResidentMemoryBelow200MB) {
  TempDir dir;
  test::ServeProcess serve(dir.file("flood.db"), dir.file("serve.log"));
  ASSERT_GT(serve.port(), 0) << "bikestab serve did not start";
  const std::string line = "X-Flood: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\r\n";  // 60 bytes
  std::string chunk;
  while (chunk.size() < 1024 * 1024) chunk += line;
  std::size_t sent = 0;
  std::string refused;
  {
    Socket flood(serve.port());
    ASSERT_TRUE(flood.connected());
    flood.send("GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n");
    while (sent < 20u * 1024 * 1024 && flood.send(chunk)) sent += chunk.size();
    refused = flood.response(std::chrono::milliseconds(2000));
  }
  // Several connections at once, each refused at the limit.
  std::vector<std::thread> floods;
  for (int k = 0; k < 8; ++k)
    floods.emplace_back([&] {
      Socket s(serve.port());
      s.send("GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n");
      for (int i = 0; i < 4 && s.send(chunk); ++i) {
      }
    });
  for (auto& t : floods) t.join();
  // The answer came before the connection closed (the rest of the flood was read and dropped).
  EXPECT_EQ(status_of(refused), 431) << refused.substr(0, 300);
  const json problem = json::parse(body_of(refused));
  EXPECT_EQ(problem["type"], "/problems/headers-too-large");
  EXPECT_EQ(problem["instance"], "/api/v1/health");
  EXPECT_EQ(problem["detail"], "the request head exceeds 32768 bytes");
  httplib::Client c("127.0.0.1", serve.port());
  auto health = c.Get("/api/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  const long kb = resident_kb(serve.pid());
  ASSERT_GT(kb, 0);
  EXPECT_LT(kb, 200 * 1024) << kb << " kB resident after " << sent << " bytes of headers";
  std::ifstream in(dir.file("serve.log"));
  std::stringstream log;
  log << in.rdbuf();
  EXPECT_NE(log.str().find(R"("event":"refused")"), std::string::npos) << log.str().substr(0, 2000);
}

// ---- In the test process ----

class EdgeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir.file("web/js"));
    fs::create_directories(dir.file("web/vendor"));
    std::ofstream(dir.file("web/index.html")) << "<!doctype html><title>page</title>";
    std::ofstream(dir.file("web/js/main.js")) << "export const x = 1;\n";
    std::ofstream(dir.file("web/vendor/lib.js")) << "var lib = 1;\n";
    std::ofstream(dir.file("web/.hidden")) << "secret";
    std::ofstream(dir.file("outside.txt")) << "outside the root";
    fs::create_symlink(dir.file("outside.txt"), dir.file("web/leak.txt"));
    fs::create_symlink(dir.file("."), dir.file("web/up"));
    fs::create_symlink("/etc/passwd", dir.file("web/passwd"));
    fs::create_symlink(dir.file("web/js/main.js"), dir.file("web/alias.js"));  // inside: served
    Options o;
    o.port = 0;
    o.db_path = dir.file("cache.db");
    o.web_dir = dir.file("web");
    o.log = [](const std::string&) {};
    server = std::make_unique<Server>(o);
    server->start();
  }
  std::string raw(const std::string& bytes) const {
    Socket s(server->port());
    s.send(bytes);
    return s.response();
  }
  std::string get(const std::string& target, const std::string& extra = "") const {
    return raw("GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra + "Connection: close\r\n\r\n");
  }

  TempDir dir;
  std::unique_ptr<Server> server;
};

TEST_F(EdgeTest, RangeIsIgnoredOnTheApi) {
  const std::string whole = get("/api/v1/openapi.json");
  ASSERT_EQ(status_of(whole), 200);
  for (const std::string range : {"bytes=0-20", "bytes=abc", "bytes=0-0,1-1,2-2,3-3,4-4,5-5,6-6,7-7,8-8,9-9"}) {
    std::string many = "bytes=";
    for (int i = 0; i < 800; ++i) many.append(i ? ",0-" : "0-");
    for (const std::string& r : {range, many}) {
      const std::string a = get("/api/v1/openapi.json", "Range: " + r + "\r\n");
      EXPECT_EQ(status_of(a), 200) << r;
      EXPECT_EQ(body_of(a), body_of(whole)) << r;
      EXPECT_EQ(header_of(a, "Content-Range"), "") << r;
    }
    const std::string band =
        raw(post_text("/api/v1/band", kBandRequest, "Range: " + range + "\r\nConnection: close\r\n"));
    EXPECT_EQ(status_of(band), 200) << band;
    EXPECT_EQ(body_of(band), fresh_band());
  }
}

TEST_F(EdgeTest, ContentLengthMustBeOneDecimalNumber) {
  for (const std::string cl : {"-1", "1e3", "0x10", " ", "18446744073709551616"}) {
    const std::string a =
        raw("POST /api/v1/band HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: " + cl +
            "\r\n\r\n{}");
    EXPECT_EQ(status_of(a), 400) << cl << ": " << a;
    const json p = json::parse(body_of(a));
    EXPECT_EQ(p["type"], "/problems/bad-request");
    EXPECT_NE(p["detail"].get<std::string>().find("Content-Length must be one decimal number of bytes"),
              std::string::npos)
        << p.dump();
  }
  const std::string two =
      raw("POST /api/v1/band HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: 2\r\n"
          "Content-Length: 3\r\n\r\n{}");
  EXPECT_EQ(status_of(two), 400) << two;
  const std::string both =
      raw("POST /api/v1/band HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: 2\r\n"
          "Transfer-Encoding: chunked\r\n\r\n{}");
  EXPECT_EQ(status_of(both), 400) << both;
  // Over the body limit: 413 at once, without waiting for the body.
  const auto t0 = Clock::now();
  const std::string big = raw(
      "POST /api/v1/band HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: 999999999\r\n\r\n{");
  EXPECT_EQ(status_of(big), 413) << big;
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(2));
}

// A request without a body's framing has no body (RFC 9112): answered at once, never read to
// the end of the connection; Expect: 100-continue is answered by the edge, which then waits for
// the body without a worker.
TEST_F(EdgeTest, BodiesWithoutLengthAndOneHundredContinue) {
  Socket s(server->port());
  const auto t0 = Clock::now();
  ASSERT_TRUE(s.send("POST /api/v1/band HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n\r\n"));
  const std::string empty = s.response(std::chrono::milliseconds(3000));
  EXPECT_EQ(status_of(empty), 400) << empty;
  EXPECT_EQ(json::parse(body_of(empty))["type"], "/problems/malformed-json");
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(1));

  Socket e(server->port());
  const std::string body = kBandRequest;
  ASSERT_TRUE(
      e.send("POST /api/v1/band HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nExpect: "
             "100-continue\r\nContent-Length: " +
             std::to_string(body.size()) + "\r\n\r\n"));
  char buf[64] = {};
  const ssize_t n = ::recv(e.fd(), buf, sizeof buf - 1, 0);
  EXPECT_EQ(std::string(buf, n > 0 ? static_cast<std::size_t>(n) : 0), "HTTP/1.1 100 Continue\r\n\r\n");
  ASSERT_TRUE(e.send(body));
  const std::string answer = e.response();
  EXPECT_EQ(status_of(answer), 200) << answer;
  EXPECT_EQ(body_of(answer), fresh_band());
}

TEST_F(EdgeTest, HeadLimits) {
  std::string fields;
  for (int i = 0; i < 98; ++i) fields.append("X-F").append(std::to_string(i)).append(": v\r\n");
  EXPECT_EQ(status_of(get("/api/v1/health", fields)), 200);  // 98 + Host + Connection: 100 fields
  fields += "X-Last: v\r\n";
  const std::string many = get("/api/v1/health", fields);
  EXPECT_EQ(status_of(many), 431) << many;
  EXPECT_EQ(json::parse(body_of(many))["detail"], "the request has more than 100 header fields");
  // The edge's own answers carry the headers of every answer.
  EXPECT_EQ(header_of(many, "X-Content-Type-Options"), "nosniff");
  EXPECT_EQ(header_of(many, "X-Bikestab-Engine"), std::string(engine_version()));
  const std::string big = get("/api/v1/health", "X-Big: " + std::string(40'000, 'a') + "\r\n");
  EXPECT_EQ(status_of(big), 431) << big.substr(0, 300);
  EXPECT_EQ(json::parse(body_of(big))["detail"], "the request head exceeds 32768 bytes");
  const std::string line = get("/api/v1/health", "X-Long: " + std::string(9000, 'a') + "\r\n");
  EXPECT_EQ(status_of(line), 431) << line.substr(0, 300);
}

TEST_F(EdgeTest, KeepAliveAndPipelinedRequestsAreAnsweredInOrder) {
  Socket s(server->port());
  const std::string one = "GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ASSERT_TRUE(s.send(one + post_text("/api/v1/band", kBandRequest)));
  const std::string first = s.response();
  EXPECT_EQ(status_of(first), 200);
  EXPECT_NE(body_of(first).find("\"status\":\"ok\""), std::string::npos) << first;
  const std::string second = s.response();
  EXPECT_EQ(status_of(second), 200);
  EXPECT_EQ(body_of(second), fresh_band());
  // The same connection, a request later.
  ASSERT_TRUE(s.send(one));
  EXPECT_EQ(status_of(s.response()), 200);
}

TEST_F(EdgeTest, IdleSlowAndKeptAliveConnectionsAtTheirTimeouts) {
  Socket idle(server->port()), slow(server->port()), kept(server->port());
  const std::string health = "GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ASSERT_TRUE(kept.send(health));
  ASSERT_EQ(status_of(kept.response()), 200);
  ASSERT_TRUE(slow.send("GET /api/v1/health HTTP/1.1\r\nHost:"));
  // kIdleTimeout and kHeaderTimeout are 5 s (server/edge.h): closed after, not before.
  EXPECT_FALSE(idle.closed_by_peer(std::chrono::milliseconds(3000)));
  EXPECT_TRUE(idle.closed_by_peer(std::chrono::milliseconds(4000)));
  EXPECT_TRUE(slow.closed_by_peer(std::chrono::milliseconds(1000)));
  // Between kept-alive requests the connection may wait kKeepAliveTimeout (30 s).
  ASSERT_TRUE(kept.send(health));
  EXPECT_EQ(status_of(kept.response()), 200);
}

TEST_F(EdgeTest, OnlyRegularFilesInsideTheWebRoot) {
  const std::string page = get("/");
  EXPECT_EQ(status_of(page), 200);
  EXPECT_EQ(body_of(page), "<!doctype html><title>page</title>");
  EXPECT_EQ(header_of(page, "Content-Type"), "text/html; charset=utf-8");
  EXPECT_EQ(header_of(get("/js/main.js"), "Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(body_of(get("/alias.js")), "export const x = 1;\n");  // a symlink within the root
  for (const std::string target : {"/leak.txt", "/passwd", "/up/outside.txt", "/.hidden", "/%2e%2e/outside.txt",
                                   "/js/../index.html", "/js", "/nothing.html"}) {
    const std::string a = get(target);
    EXPECT_EQ(status_of(a), 404) << target << ": " << a.substr(0, 200);
    EXPECT_EQ(header_of(a, "Content-Type"), "application/problem+json") << target;
  }
  // A symlink to a folder that resolves inside the root is followed.
  EXPECT_EQ(body_of(get("/up/web/index.html")), "<!doctype html><title>page</title>");
  for (const std::string target : {"/index.html%00.js", "/index.html%00", "/js/main.js%01"}) {
    const std::string a = get(target);
    EXPECT_EQ(status_of(a), 400) << target << ": " << a.substr(0, 200);
    EXPECT_EQ(json::parse(body_of(a))["detail"], "the path holds a control character (a decoded %00 or the like)");
    EXPECT_EQ(body_of(a).find("<title>"), std::string::npos);
  }
}

TEST_F(EdgeTest, SecurityHeadersETagsAnd304) {
  for (const std::string target : {"/", "/api/v1/health", "/nothing"}) {
    const std::string a = get(target);
    EXPECT_EQ(header_of(a, "X-Content-Type-Options"), "nosniff") << target;
    EXPECT_EQ(header_of(a, "Content-Security-Policy"),
              "default-src 'self'; img-src 'self' data:; object-src 'none'; base-uri 'none'; frame-ancestors 'none'; "
              "form-action 'self'")
        << target;
  }
  const std::string lib = get("/vendor/lib.js");
  const std::string etag = header_of(lib, "ETag");
  ASSERT_EQ(etag.size(), 18u) << lib;  // a quoted 64-bit hash
  EXPECT_EQ(header_of(lib, "Cache-Control"), "public, max-age=86400");
  EXPECT_EQ(header_of(get("/js/main.js"), "Cache-Control"), "no-cache");
  const std::string again = get("/vendor/lib.js", "If-None-Match: " + etag + "\r\n");
  EXPECT_EQ(status_of(again), 304) << again;
  EXPECT_EQ(body_of(again), "");
  EXPECT_EQ(header_of(again, "ETag"), etag);
  EXPECT_EQ(status_of(get("/vendor/lib.js", "If-None-Match: \"0000000000000000\", W/" + etag + "\r\n")), 304);
  EXPECT_EQ(status_of(get("/vendor/lib.js", "If-None-Match: \"0000000000000000\"\r\n")), 200);
  // A changed file has another tag.
  std::ofstream(dir.file("web/vendor/lib.js")) << "var lib = 2;\n";
  const std::string changed = get("/vendor/lib.js", "If-None-Match: " + etag + "\r\n");
  EXPECT_EQ(status_of(changed), 200);
  EXPECT_NE(header_of(changed, "ETag"), etag);
  EXPECT_EQ(body_of(changed), "var lib = 2;\n");
}

}  // namespace
}  // namespace bikestab::server
