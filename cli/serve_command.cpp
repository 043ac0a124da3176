// bikestab serve: the HTTP API and the web page (server/server.h) until SIGINT or SIGTERM.
// Log lines (JSON, one per request and per event) go to stderr.
#include <pthread.h>

#include <atomic>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/command.h"
#include "core/design_key.h"
#include "server/server.h"

namespace bikestab::cli {
namespace {

void log_line(const nlohmann::json& j) {
  std::cerr << j.dump() << std::endl;
}

int serve_command(const server::Options& o) {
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
            {"engine", std::string(engine_version())}});
  const bool ok = srv.run();
  done = true;
  waiter.join();
  srv.stop();
  log_line({{"event", "stopped"}});
  return ok ? 0 : 1;
}

void add_serve_command(CLI::App& app) {
  auto o = std::make_shared<server::Options>();
  CLI::App* cmd = add_command(app, "serve", "the HTTP API (/api/v1) and the web page, until SIGINT or SIGTERM",
                              [o] { return serve_command(*o); });
  cmd->add_option("--host", o->host, "the address to listen on")->type_name("HOST")->capture_default_str();
  cmd->add_option("--port", o->port, "the port (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->type_name("PORT")
      ->capture_default_str();
  add_db_flag(*cmd, o->db_path);
  cmd->add_option("--threads", o->threads, "worker threads: requests computed at once (waiting connections hold none)")
      ->check(CLI::Range(1, 1024))
      ->type_name("N")
      ->default_str(std::to_string(server::kDefaultThreads));
  cmd->add_option("--web", o->web_dir, "the built web assets")->type_name("DIR")->capture_default_str();
  cmd->add_option("--cache-rows", o->cache_rows, "results the database keeps (the newest)")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1'000'000'000'000}))
      ->type_name("N")
      ->capture_default_str();
}

}  // namespace

BIKESTAB_COMMANDS(add_serve_command);

}  // namespace bikestab::cli
