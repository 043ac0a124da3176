// Who may do what (docs/SECURITY.md): the checks every request passes before it is routed.
// Pure functions of the policy and the request's method, path and headers, so they are tested
// without a socket; server.cpp's pre-routing handler calls apply_access().
//
//   1. Host allow-list (DNS rebinding): a Host header naming neither a loopback name
//      (localhost, 127.0.0.1, [::1]), nor the address the server listens on, nor an
//      --allow-host name, with or without a port, is refused 421 misdirected-request.
//   2. CORS (off by default, no Access-Control-* header at all): for an --cors-origin origin,
//      Access-Control-Allow-Origin and Vary: Origin on every answer, and a preflight OPTIONS
//      answered 204 with the allowed methods and headers.
//   3. Writes (every method but GET, HEAD and OPTIONS, except the four computations POST
//      /api/v1/{eigenvalues,sweep,band,matrices}, which change nothing): when a token is
//      configured, `Authorization: Bearer <token>` (compared in constant time) or 401 with
//      WWW-Authenticate: Bearer; a browser's write from a foreign Origin is refused 403.
//      A server listening beyond loopback must have a token (check_access_options throws).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "server/problem.h"

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace bikestab::server {

struct AccessOptions {
  std::string token = {};                       // the bearer token; empty: none (loopback only)
  std::vector<std::string> allowed_hosts = {};  // Host names beside the loopback names (no port)
  std::vector<std::string> cors_origins = {};   // origins allowed cross-origin ("https://a.example")
};

// The headers of a request the checks read (nullopt: absent).
struct AccessRequest {
  std::string_view method, path;
  std::optional<std::string_view> host, authorization, origin;
  std::optional<std::string_view> preflight_method;  // Access-Control-Request-Method
  int host_headers = 0;                              // how many Host headers came
};

struct AccessDecision {
  std::optional<Problem> refusal;                            // answer this instead of routing
  bool preflight = false;                                    // answer 204 with `headers`, unrouted
  std::vector<std::pair<std::string, std::string>> headers;  // to add to the answer
};

// Whether `host` (an address or a name given to --host) is a loopback one: 127.0.0.0/8, ::1,
// localhost.
bool is_loopback(std::string_view host);

// The rules on the options for a server listening on `listen_host`: a token is required beyond
// loopback; a token is at least kMinTokenLength visible ASCII characters; allowed hosts are
// names or addresses; CORS origins are scheme://host[:port]. Throws std::invalid_argument
// naming the option, the value and the rule.
inline constexpr std::size_t kMinTokenLength = 16;
void check_access_options(const AccessOptions& o, std::string_view listen_host);

// Equality of two secrets in time that depends only on their lengths.
bool constant_time_equal(std::string_view a, std::string_view b);

// The checks above, in that order.
AccessDecision check_access(const AccessOptions& o, std::string_view listen_host, const AccessRequest& rq);

// check_access on an httplib request: sets the refusal or the preflight answer on `res` and
// returns true when the request is answered; else adds the decision's headers and returns false.
bool apply_access(const AccessOptions& o, std::string_view listen_host, const httplib::Request& req,
                  httplib::Response& res);

}  // namespace bikestab::server
