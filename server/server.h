// The bikestab HTTP service: the JSON API of server/api.h under /api/v1, the web page at /,
// problem documents for every error, one JSON log line per request, and the SQLite result
// cache. httplib stays behind this module.
//
//   Server s({.port = 0, .db_path = dir + "/cache.db"});   // binds a free loopback port
//   s.start();  ... s.port() ...  s.stop();
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "server/access.h"
#include "server/study_workers.h"
#include "store/result_cache.h"

namespace bikestab::server {

struct Options {
  std::string host = "127.0.0.1";  // loopback unless asked otherwise
  int port = 8080;                 // 0: any free port (see Server::port())
  std::string db_path = "./var/bikestab.db";
  std::int64_t cache_rows = store::ResultCache::kDefaultMaxRows;    // results the database keeps
  std::int64_t cache_bytes = store::ResultCache::kDefaultMaxBytes;  // their keys and values, in bytes
  int threads = 0;  // worker threads: requests computed at once (server/edge.h); 0: kDefaultThreads
  std::string web_dir = BIKESTAB_DEFAULT_WEB_DIR;  // built web assets; a placeholder page if absent
  // Receives each log line (a JSON object, no newline); default: stderr.
  std::function<void(const std::string&)> log;
  StudyWorkerOptions studies;  // the study workers and the retention limits (server/study_workers.h)
  AccessOptions access;        // token, Host allow-list, CORS (server/access.h, docs/SECURITY.md)
};

inline constexpr int kDefaultThreads = 16;

class Server {
 public:
  // Opens the database (migrating it) and binds the socket. Throws std::invalid_argument when
  // the access options break a rule (server/access.h: beyond loopback without a token, ...),
  // std::runtime_error (store::StoreError for the database) when the file or the socket fails.
  explicit Server(Options options);
  ~Server();  // stop(), then commits the cache's pending writes
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const;
  const Options& options() const;

  // Serves until stop(); returns false when the listening socket failed.
  bool run();
  // run() on a background thread; returns once the server accepts connections.
  void start();
  // Stops accepting, closes the connections that wait (idle, slow), lets the requests in
  // progress finish (at most server/edge.h's kStopGrace to write), joins start()'s thread.
  // Idempotent, callable from any thread.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bikestab::server
