// The API's request readers: the route functions of server/api.h, which take the request's
// path parameters and body text (server.cpp only moves bytes between httplib and them). An
// input is "PATH\nBODY": PATH one of the routes below ("/api/v1/band",
// "/api/v1/bicycles/NAME"), BODY the request body. The result cache is a real one, on a SQLite
// file in a temporary folder. Oracles: only input errors and 4xx problems escape; a 200 answer
// is JSON.
//
// The study routes are not fuzzed here: without study workers they answer 503 before reading
// the body; their body is a study spec, fuzzed by study_spec_fuzzer through the same parser.
#include <unistd.h>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "fuzz/fuzz_support.h"
#include "server/api.h"
#include "server/problem.h"

namespace {

using namespace bikestab;

struct Context {
  std::filesystem::path dir;
  std::unique_ptr<store::ResultCache> cache;
  StructureMemo structures;
  std::unique_ptr<server::ApiContext> api;

  Context() {
    char tmpl[] = "/tmp/bikestab-request-fuzzer-XXXXXX";
    if (!mkdtemp(tmpl)) std::abort();
    dir = tmpl;
    cache = std::make_unique<store::ResultCache>((dir / "cache.db").string());
    api = std::make_unique<server::ApiContext>(
        server::ApiContext{*cache, structures, [](const std::string&) {}, nullptr});
  }
  ~Context() {
    api.reset();
    cache.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

Context& context() {
  static Context c;
  return c;
}

// The route whose template matches `path`, with its parameters; nullptr when none (or a study
// route).
const server::Route* match(std::string_view path, std::vector<std::string>& params) {
  for (const server::Route& r : server::api_routes()) {
    if (r.path.starts_with("/api/v1/studies")) continue;
    params.clear();
    std::string_view t = r.path, p = path;
    bool ok = true;
    while (ok && !t.empty()) {
      const std::size_t brace = t.find('{');
      if (brace == std::string_view::npos) {
        ok = t == p;
        t = {};
        p = {};
        break;
      }
      if (p.substr(0, brace) != t.substr(0, brace)) {
        ok = false;
        break;
      }
      p.remove_prefix(brace);
      t.remove_prefix(t.find('}') + 1);
      const std::size_t end = p.find('/');
      params.emplace_back(p.substr(0, end));
      p = end == std::string_view::npos ? std::string_view{} : p.substr(end);
    }
    if (ok && p.empty()) return &r;
  }
  return nullptr;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t newline = input.find('\n');
  if (newline == std::string_view::npos) return -1;
  const std::string_view path = input.substr(0, newline), body = input.substr(newline + 1);
  if (!fuzz::within_input_limit(body.size())) return -1;  // 413 before any reader
  std::vector<std::string> params;
  const server::Route* route = match(path, params);
  if (!route) return -1;
  const server::ApiRequest rq{route->method == "GET" ? std::string_view{} : body, params};
  fuzz::only_input_errors(route->path, [&] {
    try {
      const server::ApiReply reply = route->handler(rq, *context().api);
      if (reply.status == 200 && !nlohmann::json::accept(reply.body))
        fuzz::finding(route->path, "a 200 answer that is not JSON: " + reply.body.substr(0, 200));
    } catch (const server::ProblemError& e) {
      if (e.problem.status >= 500)
        fuzz::finding(route->path, "problem " + std::to_string(e.problem.status) + ": " + e.what());
    }
  });
  return 0;
}
