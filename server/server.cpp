#include "server/server.h"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <thread>

#include "core/design_key.h"
#include "core/input.h"
#include "server/access.h"
#include "server/api.h"
#include "server/problem.h"
#include "server/static_files.h"
#include "store/result_cache.h"

// Last: edge.h includes httplib.h, whose <resolv.h> `_res` macro breaks Eigen headers after it.
#include "server/edge.h"

namespace bikestab::server {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kProblemJson = "application/problem+json";
// An oversized body sent in chunks is read (and dropped) up to this size, so that the
// connection stays in step; beyond it the connection is given up.
constexpr std::size_t kMaxDrainBytes = 16 * kMaxBodyBytes;
constexpr const char* kRouteHint = "; GET /api/v1/openapi.json lists the routes";
// On every answer. The policy is the page's: its own scripts, styles and images (and the
// data: icon), nothing inline, no frames, no plugins; an API answer has nothing to run.
constexpr const char* kContentSecurityPolicy =
    "default-src 'self'; img-src 'self' data:; object-src 'none'; base-uri 'none'; frame-ancestors 'none'; "
    "form-action 'self'";

// The header fields of every answer: httplib's and the edge's own (server/edge.h).
std::vector<std::pair<std::string, std::string>> answer_headers() {
  return {{"X-Bikestab-Engine", std::string(engine_version())},
          {"X-Content-Type-Options", "nosniff"},
          {"Content-Security-Policy", kContentSecurityPolicy},
          {"Referrer-Policy", "no-referrer"}};
}

constexpr const char* kPlaceholderPage =
    "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>bikestab</title></head>\n"
    "<body><h1>bikestab</h1><p>The web assets were not built, so there is no page to show here. The JSON API "
    "is running: see <a href=\"/api/v1/openapi.json\">/api/v1/openapi.json</a> and "
    "<a href=\"/api/v1/health\">/api/v1/health</a>.</p></body></html>\n";

// Start of the request being served by this thread (a connection stays on one thread).
thread_local Clock::time_point t_request_start{};

void to_stderr(const std::string& line) {
  std::string out = line + "\n";
  std::fwrite(out.data(), 1, out.size(), stderr);  // one write per line: lines never interleave
}

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  std::snprintf(buf + n, sizeof buf - n, ".%03dZ", static_cast<int>(ms));
  return buf;
}

// Whether `path` fits the template ("/api/v1/bicycles/{name}"); fills the {parameters}.
bool matches(std::string_view tmpl, std::string_view path, std::vector<std::string>& params) {
  params.clear();
  std::size_t t = 0, p = 0;
  while (t < tmpl.size() && p < path.size()) {
    if (tmpl[t] == '{') {
      const std::size_t t_end = tmpl.find('}', t), p_end = std::min(path.find('/', p), path.size());
      if (p_end == p) return false;  // a parameter is never empty
      params.emplace_back(path.substr(p, p_end - p));
      t = t_end + 1;
      p = p_end;
    } else if (tmpl[t++] != path[p++]) {
      return false;
    }
  }
  return t == tmpl.size() && p == path.size();
}

void set_body(httplib::Response& res, int status, std::string body, const char* type) {
  res.status = status;
  res.body = std::move(body);
  res.set_header("Content-Type", type);
}

void set_problem(httplib::Response& res, const Problem& p, const std::string& path) {
  set_body(res, p.status, problem_body(p, path), kProblemJson);
}

bool is_json_media_type(const std::string& content_type) {
  const std::string type = content_type.substr(0, content_type.find(';'));
  std::string lower;
  for (char c : type)
    if (c != ' ' && c != '\t') lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower == "application/json" ||
         (lower.rfind("application/", 0) == 0 && lower.size() > 5 && lower.compare(lower.size() - 5, 5, "+json") == 0);
}

}  // namespace

struct Server::Impl {
  explicit Impl(Options o)
      : options(std::move(o)),
        log(options.log ? options.log : to_stderr),
        cache(options.db_path, options.cache_rows, options.cache_bytes),
        studies(options.db_path, cache, options.studies, log),
        ctx{cache, structures, log, &studies},
        web(options.web_dir),
        http(edge_options()) {
    cache.on_read_error([this](const std::string& error) {
      log(json{{"event", "cache-read-failed"}, {"error", error}}.dump());
    });
    for (const Route& r : api_routes()) {
      auto it = std::find_if(paths.begin(), paths.end(), [&](const Path& p) { return p.path == r.path; });
      if (it == paths.end()) it = paths.insert(paths.end(), Path{r.path, nullptr, nullptr, nullptr, {}});
      (r.method == "GET" ? it->get : r.method == "DELETE" ? it->del : it->post) = &r;
    }
    for (Path& p : paths)
      p.allow =
          std::string(p.get ? "GET, HEAD, " : "") + (p.post ? "POST, " : "") + (p.del ? "DELETE, " : "") + "OPTIONS";
  }

  // The routes of one path template.
  struct Path {
    std::string_view path;
    const Route* get;
    const Route* post;
    const Route* del;   // DELETE (the studies)
    std::string allow;  // the Allow header
  };

  Options options;
  std::vector<Path> paths;
  std::function<void(const std::string&)> log;
  store::ResultCache cache;
  StructureMemo structures;
  StudyWorkers studies;
  ApiContext ctx;
  StaticFiles web;
  EdgeServer http;
  int port = 0;
  std::thread thread;
  std::atomic<bool> run_entered{false}, run_finished{false}, stop_requested{false};
  std::once_flag stop_once;

  EdgeOptions edge_options();
  void configure();
  // GET and HEAD outside /api/: a file of the web root, the placeholder page, or 404.
  void serve_page(const httplib::Request& req, httplib::Response& res);
  // The route for the request's path and method, or 404 / 405 / OPTIONS.
  void dispatch(const httplib::Request& req, httplib::Response& res, std::string_view body);
  void answer(const Route& route, std::vector<std::string> params, const httplib::Request& req, httplib::Response& res,
              std::string_view body);
  // Reads the body into `out` (at most kMaxBodyBytes); false when it answered 413 or 400 itself.
  bool read_body(const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader,
                 std::string& out);
  void log_request(const httplib::Request& req, const httplib::Response& res);
};

void Server::Impl::answer(const Route& route, std::vector<std::string> params, const httplib::Request& req,
                          httplib::Response& res, std::string_view body) {
  if (route.method == "POST" && !is_json_media_type(req.get_header_value("Content-Type"))) {
    const std::string given = req.get_header_value("Content-Type");
    set_problem(res,
                status_problem(415, "the request body must be JSON: send Content-Type: application/json (got " +
                                        (given.empty() ? std::string("none") : "'" + given + "'") + ")"),
                req.path);
    return;
  }
  const ApiRequest rq{body, std::move(params)};
  try {
    ApiReply reply = route.handler(rq, ctx);
    if (!reply.cache.empty()) res.set_header("X-Bikestab-Cache", reply.cache);
    for (const auto& [name, value] : reply.headers) res.set_header(name, value);
    set_body(res, reply.status, std::move(reply.body), reply.content_type.c_str());
  } catch (const ProblemError& e) {
    set_problem(res, e.problem, req.path);
  } catch (const ValidationError& e) {
    set_problem(res, invalid_input(e), req.path);
  } catch (const MalformedInput& e) {
    set_problem(res, Problem{400, "malformed-json", "Malformed JSON", e.what(), {}}, req.path);
  }
}

bool Server::Impl::read_body(const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader,
                             std::string& out) {
  std::size_t seen = 0;
  const bool complete = reader([&](const char* data, std::size_t n) {
    seen += n;
    if (seen <= kMaxBodyBytes) out.append(data, n);
    return seen <= kMaxDrainBytes;
  });
  // httplib itself refuses a Content-Length above the limit (413) without calling us.
  if (res.status == 413 || seen > kMaxBodyBytes) {
    set_problem(
        res, status_problem(413, "the request body exceeds the limit of " + std::to_string(kMaxBodyBytes) + " bytes"),
        req.path);
    return false;
  }
  if (!complete) {
    set_problem(res, status_problem(400, "the request body could not be read (incomplete or malformed encoding)"),
                req.path);
    return false;
  }
  return true;
}

void Server::Impl::log_request(const httplib::Request& req, const httplib::Response& res) {
  // Formatted by hand (this runs once per request); strings from the request are escaped by
  // nlohmann, invalid UTF-8 replaced.
  auto quoted = [](const std::string& text) { return json_text(json(text)); };
  char duration[32] = "null";  // null: refused before routing (bad request line, URI too long)
  if (t_request_start != Clock::time_point{})
    std::snprintf(duration, sizeof duration, "%.3f",
                  std::chrono::duration<double, std::milli>(Clock::now() - t_request_start).count());
  t_request_start = {};
  std::string line;
  line.reserve(256);
  line.append("{\"time\":\"").append(utc_now()).append("\",\"method\":").append(quoted(req.method));
  line.append(",\"path\":").append(quoted(req.path)).append(",\"status\":").append(std::to_string(res.status));
  line.append(",\"duration_ms\":").append(duration).append(",\"bytes\":").append(std::to_string(res.body.size()));
  if (res.has_header("X-Bikestab-Cache"))
    line.append(",\"cache\":").append(quoted(res.get_header_value("X-Bikestab-Cache")));
  if (!req.remote_addr.empty()) line.append(",\"remote\":").append(quoted(req.remote_addr));
  line += '}';
  log(line);
}

void Server::Impl::configure() {
  // httplib's default sets SO_REUSEPORT, which lets a second server share a port in use
  // silently; SO_REUSEADDR alone still allows a restart over TIME_WAIT sockets.
  http.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  // Timeouts, keep-alive and the head's limits are the edge's (server/edge.h).
  http.set_payload_max_length(kMaxBodyBytes);
  httplib::Headers headers;
  for (const auto& [name, value] : answer_headers()) headers.emplace(name, value);
  http.set_default_headers(std::move(headers));

  http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    t_request_start = Clock::now();
    // Host allow-list, CORS and the bearer token (server/access.h).
    if (apply_access(options.access, options.host, req, res)) return httplib::Server::HandlerResponse::Handled;
    return httplib::Server::HandlerResponse::Unhandled;
  });
  http.set_logger([this](const httplib::Request& req, const httplib::Response& res) { log_request(req, res); });

  // Statuses httplib sets itself (404 no route, 413, 414, 400) get a problem document too.
  http.set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    std::string detail;
    switch (res.status) {
      case 404:
        detail = "no route for " + req.method + " " + req.path + kRouteHint;
        break;
      case 413:
        detail = "the request body exceeds the limit of " + std::to_string(kMaxBodyBytes) + " bytes";
        break;
      case 414:
        detail = "the request URI is too long";
        break;
      default:
        detail = "the request could not be parsed (request line, headers or method not supported)";
    }
    set_problem(res, status_problem(res.status, detail), req.path);
    return httplib::Server::HandlerResponse::Handled;
  }));
  // A bug of ours: 500, and the server keeps serving.
  http.set_exception_handler([this](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "unknown exception";
    try {
      std::rethrow_exception(std::move(ep));
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    log(json_text(json{{"event", "internal-error"}, {"path", req.path}, {"error", what}}));
    res.headers.erase("X-Bikestab-Cache");
    set_problem(res, status_problem(500, "internal error: " + what), req.path);
  });

  // Every path answers through one handler per method and the table of api_routes():
  // one lookup per request instead of a regular expression per route.
  http.Get(".*", [this](const httplib::Request& req, httplib::Response& res) { dispatch(req, res, {}); });
  auto with_body = [this](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
    std::string body;
    if (read_body(req, res, reader, body)) dispatch(req, res, body);
  };
  http.Post(".*", with_body);
  http.Put(".*", with_body);
  http.Patch(".*", with_body);
  http.Delete(".*", with_body);
  http.Options(".*", [this](const httplib::Request& req, httplib::Response& res) { dispatch(req, res, {}); });
}

EdgeOptions Server::Impl::edge_options() {
  EdgeOptions e;
  e.headers = answer_headers();
  e.workers = options.threads > 0 ? options.threads : kDefaultThreads;
  e.refuse = [](int status, const std::string& detail, const std::string& target) {
    return EdgeAnswer{status, problem_body(status_problem(status, detail), target.substr(0, target.find('?')))};
  };
  e.log_refusal = [this](int status, const std::string& detail, const std::string& target, const std::string& remote) {
    log(json_text(json{{"time", utc_now()},
                       {"event", "refused"},
                       {"status", status},
                       {"detail", detail},
                       {"target", target.substr(0, 200)},
                       {"remote", remote}}));
  };
  return e;
}

void Server::Impl::serve_page(const httplib::Request& req, httplib::Response& res) {
  if (auto file = web.get(req.path, req.get_header_value("If-None-Match"))) {
    if (file->status == 400) {
      set_problem(res, status_problem(400, "the path holds a control character (a decoded %00 or the like)"), req.path);
      return;
    }
    res.status = file->status;
    res.set_header("ETag", file->etag);
    res.set_header("Cache-Control", file->cache_control);
    if (file->status == 304) return;
    set_body(res, 200, std::move(file->body), file->content_type.c_str());
    return;
  }
  if (req.path == "/" && !web.enabled()) {
    set_body(res, 200, kPlaceholderPage, "text/html; charset=utf-8");
    return;
  }
  set_problem(res, status_problem(404, "no file or route for " + req.method + " " + req.path + kRouteHint), req.path);
}

void Server::Impl::dispatch(const httplib::Request& req, httplib::Response& res, std::string_view body) {
  std::vector<std::string> params;
  const Path* path = nullptr;
  for (const Path& p : paths)
    if (matches(p.path, req.path, params)) {
      path = &p;
      break;
    }
  if (!path) {
    if ((req.method == "GET" || req.method == "HEAD") && req.path.rfind("/api/", 0) != 0) {
      serve_page(req, res);
    } else {
      set_problem(res, status_problem(404, "no route for " + req.method + " " + req.path + kRouteHint), req.path);
    }
    return;
  }
  if (req.method == "OPTIONS") {
    res.status = 204;
    res.set_header("Allow", path->allow);
    return;
  }
  const Route* route = req.method == "GET" || req.method == "HEAD" ? path->get
                       : req.method == "POST"                      ? path->post
                       : req.method == "DELETE"                    ? path->del
                                                                   : nullptr;
  if (!route) {
    res.set_header("Allow", path->allow);
    set_problem(res, status_problem(405, req.method + " is not allowed on " + req.path + "; allowed: " + path->allow),
                req.path);
    return;
  }
  answer(*route, std::move(params), req, res, body);
}

namespace {

// The options, once their access rules hold (before the database is opened or a port bound).
Options checked(Options o) {
  check_access_options(o.access, o.host);
  return o;
}

}  // namespace

Server::Server(Options options) : impl_(std::make_unique<Impl>(checked(std::move(options)))) {
  impl_->configure();
  const Options& o = impl_->options;
  if (o.port == 0) {
    impl_->port = impl_->http.bind_to_any_port(o.host);
    if (impl_->port <= 0) throw std::runtime_error("cannot bind a free port on " + o.host);
  } else {
    if (!impl_->http.bind_to_port(o.host, o.port))
      throw std::runtime_error("cannot bind " + o.host + ":" + std::to_string(o.port) +
                               " (in use, or not an address of this machine)");
    impl_->port = o.port;
  }
  if (!impl_->http.raise_backlog())
    impl_->log(json_text(json{{"event", "backlog-not-raised"}, {"error", std::strerror(errno)}}));
}

Server::~Server() {
  stop();
}

int Server::port() const {
  return impl_->port;
}
const Options& Server::options() const {
  return impl_->options;
}

bool Server::run() {
  impl_->run_entered = true;
  bool ok = true;
  if (!impl_->stop_requested) ok = impl_->http.listen_after_bind();
  impl_->run_finished = true;
  return ok;
}

void Server::start() {
  impl_->thread = std::thread([this] { run(); });
  while (!impl_->http.is_running() && !impl_->run_finished) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

void Server::stop() {
  std::call_once(impl_->stop_once, [this] {
    impl_->stop_requested = true;
    // httplib's stop() only acts on a running loop: wait for run() to get there (or to end).
    if (impl_->run_entered)
      while (!impl_->http.is_running() && !impl_->run_finished)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    impl_->http.stop();
    impl_->http.shutdown_edge();
  });
  if (impl_->thread.joinable()) impl_->thread.join();
}

}  // namespace bikestab::server
