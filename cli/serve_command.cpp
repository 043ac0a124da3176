// bikestab serve: the HTTP API and the web page (server/server.h) until SIGINT or SIGTERM.
// Log lines (JSON, one per request and per event) go to stderr.
#include <pthread.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/command.h"
#include "server/server.h"
#include "store/result_cache.h"

namespace bikestab::cli {
namespace {

void log_line(const nlohmann::json& j) {
  std::cerr << j.dump() << std::endl;
}

std::int64_t integer_option(const Args& a, const std::string& name, double lo, double hi) {
  const double x = a.number(name);
  if (x != std::floor(x) || x < lo || x > hi)
    throw UsageError(name + " must be a whole number in [" + format_number(lo) + ", " + format_number(hi) + "]");
  return static_cast<std::int64_t>(x);
}

int cmd_serve(int argc, char** argv) {
  const Args a(argc, argv, {"--host", "--port", "--db", "--threads", "--web", "--cache-rows"}, {});
  if (!a.positional.empty()) throw UsageError("unexpected argument '" + a.positional[0] + "'");
  server::Options o;
  if (a.has("--host")) o.host = a.get("--host");
  if (a.has("--port")) o.port = static_cast<int>(integer_option(a, "--port", 0, 65535));
  if (a.has("--db")) o.db_path = a.get("--db");
  if (a.has("--threads")) o.threads = static_cast<int>(integer_option(a, "--threads", 1, 1024));
  if (a.has("--cache-rows")) o.cache_rows = integer_option(a, "--cache-rows", 1, 1e12);
  if (a.has("--web")) o.web_dir = a.get("--web");
  const std::filesystem::path db_dir = std::filesystem::path(o.db_path).parent_path();
  if (!db_dir.empty()) std::filesystem::create_directories(db_dir);

  // SIGINT and SIGTERM are taken by one thread (sigtimedwait), never by a handler: every
  // thread started from here on inherits the blocked mask.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  server::Server srv(o);
  std::atomic<bool> done{false};
  std::thread waiter([&] {
    const timespec tick{0, 200'000'000};
    while (!done) {
      const int sig = sigtimedwait(&stop_signals, nullptr, &tick);
      if (sig == SIGINT || sig == SIGTERM) {
        log_line({{"event", "stopping"}, {"signal", sig == SIGINT ? "SIGINT" : "SIGTERM"}});
        srv.stop();
        return;
      }
    }
  });
  log_line({{"event", "listening"},
            {"url", "http://" + o.host + ":" + std::to_string(srv.port())},
            {"db", o.db_path},
            {"cache_rows", o.cache_rows},
            {"threads", o.threads > 0 ? o.threads : server::kDefaultThreads},
            {"web", std::filesystem::is_directory(o.web_dir) ? o.web_dir : "(not built: placeholder page)"},
            {"engine", store::engine_version()}});
  const bool ok = srv.run();
  done = true;
  waiter.join();
  srv.stop();
  log_line({{"event", "stopped"}});
  return ok ? 0 : 1;
}

}  // namespace

BIKESTAB_COMMAND(serve,
                 "serve [--host 127.0.0.1] [--port 8080] [--db ./var/bikestab.db] [--threads N] [--web DIR] "
                 "[--cache-rows 1000000]",
                 cmd_serve);

}  // namespace bikestab::cli
