// The server's edge: the connections of the embedded httplib server, read without a worker
// thread until a request is complete. httplib (Debian's compiled 0.11) gives each connection a
// worker for its whole life, so 16 clients trickling header bytes or sending nothing held every
// worker; it has no limit on the number of headers, honours Range everywhere and has its
// listen backlog compiled in as 5. Here:
//
//   accept (httplib's loop) -> poller (one thread, epoll): buffers the request head and a body
//   with Content-Length, within the timeouts and sizes below; refuses what breaks them itself
//   -> a worker (kept threads): httplib's own request parser and router (process_request) on
//   the buffered bytes -> back to the poller to wait, idle, for the next request.
//
// So an idle or slow connection costs a file descriptor and its buffer (at most kMaxHeadBytes
// + kMaxBodyBytes), never a worker. Only server.cpp includes this header (httplib stays in
// server/).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "server/api.h"

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace bikestab::server {

// The edge's limits (docs/API.md, "Limits" and "Connections").
namespace edge {
// From the accept to the first byte of the first request.
inline constexpr std::chrono::seconds kIdleTimeout{5};
// From the end of an answer to the first byte of the next request on the connection. Longer:
// a waiting connection costs no worker, and a client whose timer runs late (a busy event loop)
// would otherwise send into a connection being closed.
inline constexpr std::chrono::seconds kKeepAliveTimeout{30};
// From the first byte of a request to the end of its head (request line and headers).
inline constexpr std::chrono::seconds kHeaderTimeout{5};
// From the end of the head to the end of the body.
inline constexpr std::chrono::seconds kBodyTimeout{5};
// For writing one answer.
inline constexpr std::chrono::seconds kWriteTimeout{5};
// After a stop is asked, what a worker may still take to write the answer it has computed.
inline constexpr std::chrono::milliseconds kStopGrace{1000};
// The request head: bytes in all, header fields, bytes of one line (httplib's own line limit).
inline constexpr std::size_t kMaxHeadBytes = 32 * 1024;
inline constexpr std::size_t kMaxHeaderFields = 100;
inline constexpr std::size_t kMaxLineBytes = 8192;
// Open connections; at the limit the one that has waited longest without a complete request
// is closed to make room.
inline constexpr std::size_t kMaxConnections = 512;
// Requests on one connection before it is closed (Connection: close on the last answer).
inline constexpr int kMaxRequestsPerConnection = 1000;
// The listen backlog (httplib listens with 5; the kernel caps it at net.core.somaxconn).
inline constexpr int kListenBacklog = 1024;
}  // namespace edge

// An answer the edge gives itself, without httplib: status and problem document text.
struct EdgeAnswer {
  int status;
  std::string body;  // application/problem+json
};

struct EdgeOptions {
  int workers = 16;
  // Header fields of every answer the edge gives itself (name, value), as httplib's defaults.
  std::vector<std::pair<std::string, std::string>> headers;
  // The problem document for a request the edge refuses (431, 400, 413), and a log line of it.
  std::function<EdgeAnswer(int status, const std::string& detail, const std::string& target)> refuse;
  std::function<void(int status, const std::string& detail, const std::string& target, const std::string& remote)>
      log_refusal;
};

class EdgeServer : public httplib::Server {
 public:
  explicit EdgeServer(EdgeOptions options);
  ~EdgeServer() override;
  EdgeServer(const EdgeServer&) = delete;
  EdgeServer& operator=(const EdgeServer&) = delete;

  // After bind_to_port: listen(2) again on the bound socket with edge::kListenBacklog (Linux
  // changes the backlog of a listening socket). False when the kernel refused.
  bool raise_backlog();
  // Closes every connection that waits (idle, slow, half-sent), lets the workers finish the
  // requests they hold (reads fail at once; writes get edge::kStopGrace), joins the threads.
  // Call after httplib's stop(). Idempotent.
  void shutdown_edge();

  // Connections open now (for tests and the health of the edge).
  std::size_t open_connections() const;

 private:
  // httplib calls this on its accept thread for each new connection (a virtual of
  // httplib::Server): the socket goes to the poller, the accept loop goes on at once.
  bool process_and_close_socket(socket_t sock) override;
  // One request on `stream` through httplib's parser and router (its protected process_request).
  bool serve_request(httplib::Stream& stream, bool last, bool& closed);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bikestab::server
