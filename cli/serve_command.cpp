// bikestab serve: the HTTP API and the web page (server/server.h) until SIGINT or SIGTERM.
// Log lines (JSON, one per request and per event) go to stderr.
//
// Access (server/access.h, docs/SECURITY.md): the bearer token comes from --token-file FILE or
// the environment variable BIKESTAB_TOKEN, never from the command line (which every user of
// the machine can read in /proc); beyond loopback the server refuses to start without one.
#include <pthread.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <thread>

#include "cli/command.h"
#include "core/design_key.h"
#include "server/server.h"

namespace bikestab::cli {
namespace {

constexpr std::int64_t kMaxBytesFlag = std::int64_t{1} << 50;

void log_line(const nlohmann::json& j) {
  std::cerr << j.dump() << std::endl;
}

struct ServeFlags {
  server::Options server;
  std::string token_file;
};

// The token file's first line, without its line end and surrounding blanks.
std::string read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("--token-file " + path + ": cannot be read");
  std::string token;
  std::getline(in, token);
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!token.empty() && blank(token.back())) token.pop_back();
  std::size_t start = 0;
  while (start < token.size() && blank(token[start])) ++start;
  token.erase(0, start);
  if (token.empty()) throw UsageError("--token-file " + path + ": the first line is empty (it must hold the token)");
  return token;
}

// The token from --token-file or BIKESTAB_TOKEN (not both: which one counts would be a guess).
std::string configured_token(const std::string& token_file) {
  const char* env = std::getenv("BIKESTAB_TOKEN");
  const bool from_env = env && *env;
  if (from_env && !token_file.empty())
    throw UsageError("the token is given twice (--token-file and BIKESTAB_TOKEN); give one");
  if (!token_file.empty()) return read_token_file(token_file);
  return from_env ? std::string(env) : std::string();
}

int serve_command(ServeFlags& flags) {
  flags.server.access.token = configured_token(flags.token_file);
  const server::Options& o = flags.server;
  // The cache's rows count against the database's limit: the studies need room beside them.
  if (o.cache_bytes >= o.studies.retention.max_bytes)
    throw UsageError("--cache-bytes " + std::to_string(o.cache_bytes) + " must be below --max-db-bytes " +
                     std::to_string(o.studies.retention.max_bytes) +
                     " (the cache's rows are part of the database; about half is a good share)");
  const std::filesystem::path db_dir = std::filesystem::path(o.db_path).parent_path();
  if (!db_dir.empty()) std::filesystem::create_directories(db_dir);

  // SIGINT and SIGTERM are taken by one thread (sigtimedwait), never by a handler: every
  // thread started from here on inherits the blocked mask.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  std::optional<server::Server> built;
  try {
    built.emplace(o);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());  // an access rule (server/access.h)
  }
  server::Server& srv = *built;
  if (!server::is_loopback(o.host))
    log_line({{"event", "warning"},
              {"message", "listening on " + o.host +
                              " beyond loopback: every read route is public; the write routes (POST and DELETE on "
                              "/api/v1/studies) need the bearer token; put a TLS proxy in front (docs/SECURITY.md)"}});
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
            {"cache_bytes", o.cache_bytes},
            {"max_studies", o.studies.retention.max_studies},
            {"max_db_bytes", o.studies.retention.max_bytes},
            {"token", o.access.token.empty() ? "none: writes open on loopback" : "required for writes"},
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
  auto flags = std::make_shared<ServeFlags>();
  server::Options* o = &flags->server;
  CLI::App* cmd = add_command(app, "serve", "the HTTP API (/api/v1) and the web page, until SIGINT or SIGTERM",
                              [flags] { return serve_command(*flags); });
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
  cmd->add_option("--cache-bytes", o->cache_bytes, "bytes of cached keys and values the database keeps (the newest)")
      ->check(CLI::Range(std::int64_t{1}, kMaxBytesFlag))
      ->type_name("B")
      ->capture_default_str();
  cmd->add_option("--max-studies", o->studies.retention.max_studies,
                  "studies the database keeps; beyond, the oldest ended ones are deleted")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1'000'000'000}))
      ->type_name("N")
      ->capture_default_str();
  cmd->add_option("--max-db-bytes", o->studies.retention.max_bytes,
                  "bytes the database may use (cache and studies); beyond, the oldest ended studies are deleted")
      ->check(CLI::Range(std::int64_t{1}, kMaxBytesFlag))
      ->type_name("B")
      ->capture_default_str();
  cmd->add_option("--token-file", flags->token_file,
                  "a file whose first line is the bearer token the write routes require (or set BIKESTAB_TOKEN)")
      ->type_name("FILE");
  cmd->add_option("--allow-host", o->access.allowed_hosts,
                  "a Host name this server answers for beside the loopback names (repeatable)")
      ->type_name("NAME");
  cmd->add_option("--cors-origin", o->access.cors_origins,
                  "an origin whose pages may call the API cross-origin (repeatable; default: none)")
      ->type_name("ORIGIN");
}

}  // namespace

BIKESTAB_COMMANDS(add_serve_command);

}  // namespace bikestab::cli
