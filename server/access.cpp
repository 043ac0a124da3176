#include "server/access.h"

#include <algorithm>
#include <stdexcept>

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace bikestab::server {

namespace {

// The POST routes that compute an answer from the body and change nothing a later request sees
// (the cache they fill is not observable). Every other non-GET route is a write.
constexpr std::string_view kComputations[] = {"/api/v1/eigenvalues", "/api/v1/sweep", "/api/v1/band",
                                              "/api/v1/matrices", "/api/v1/convert"};
constexpr std::string_view kLoopbackNames[] = {"localhost", "127.0.0.1", "[::1]"};
constexpr const char* kCorsMethods = "GET, HEAD, POST, DELETE, OPTIONS";
constexpr const char* kCorsHeaders = "Authorization, Content-Type";
constexpr const char* kCorsMaxAge = "600";

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool iequal(std::string_view a, std::string_view b) {
  return a.size() == b.size() && lower(a) == lower(b);
}

// "name", "name:port", "[v6]", "[v6]:port" -> the name part ("[v6]" keeps its brackets).
std::string_view host_name_of(std::string_view host) {
  if (!host.empty() && host.front() == '[') {
    const std::size_t close = host.find(']');
    return close == std::string_view::npos ? host : host.substr(0, close + 1);
  }
  return host.substr(0, host.find(':'));
}

// How a listening address appears in a Host header: IPv6 in brackets.
std::string as_host_name(std::string_view address) {
  std::string out(address);
  if (address.find(':') != std::string_view::npos && address.front() != '[') {
    out.insert(out.begin(), '[');
    out.push_back(']');
  }
  return out;
}

bool is_wildcard(std::string_view address) {
  return address.empty() || address == "0.0.0.0" || address == "::" || address == "[::]";
}

bool host_allowed(const AccessOptions& o, std::string_view listen_host, std::string_view host) {
  const std::string_view name = host_name_of(host);
  auto same = [&](std::string_view allowed) { return iequal(name, allowed); };
  return std::any_of(std::begin(kLoopbackNames), std::end(kLoopbackNames), same) ||
         std::any_of(o.allowed_hosts.begin(), o.allowed_hosts.end(), same) ||
         (!is_wildcard(listen_host) && same(as_host_name(listen_host)));
}

bool is_write(std::string_view method, std::string_view path) {
  if (method == "GET" || method == "HEAD" || method == "OPTIONS") return false;
  return !(method == "POST" &&
           std::find(std::begin(kComputations), std::end(kComputations), path) != std::end(kComputations));
}

bool cors_allowed(const AccessOptions& o, std::string_view origin) {
  return std::find(o.cors_origins.begin(), o.cors_origins.end(), origin) != o.cors_origins.end();
}

// The origin of a page served by this server under the Host the request names. A Host without
// a port (a proxy that forwards only the name, nginx's $host) is matched by the origin's name.
bool same_origin(std::string_view origin, std::string_view host) {
  for (std::string_view scheme : {"http://", "https://"}) {
    if (origin.size() <= scheme.size() || !iequal(origin.substr(0, scheme.size()), scheme)) continue;
    const std::string_view authority = origin.substr(scheme.size());
    return iequal(authority, host) || (host_name_of(host) == host && iequal(host_name_of(authority), host));
  }
  return false;
}

// The token of "Bearer <token>" (the scheme case-insensitive), or nullopt.
std::optional<std::string_view> bearer_token(std::string_view authorization) {
  constexpr std::string_view kScheme = "bearer ";
  if (authorization.size() <= kScheme.size() || !iequal(authorization.substr(0, kScheme.size()), kScheme))
    return std::nullopt;
  std::string_view token = authorization.substr(kScheme.size());
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
  return token;
}

Problem unauthorized(std::string detail) {
  return {401, "unauthorized", "Unauthorized", std::move(detail), {}};
}

bool visible_ascii(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c > ' ' && c < 0x7f; });
}

bool valid_origin(std::string_view origin) {
  for (std::string_view scheme : {"http://", "https://"})
    if (origin.substr(0, scheme.size()) == scheme) {
      const std::string_view rest = origin.substr(scheme.size());
      return !rest.empty() && visible_ascii(rest) && rest.find('/') == std::string_view::npos &&
             lower(origin) == origin;
    }
  return false;
}

}  // namespace

bool is_loopback(std::string_view host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  if (host.substr(0, 4) != "127.") return false;
  return std::all_of(host.begin(), host.end(), [](char c) { return c == '.' || (c >= '0' && c <= '9'); });
}

void check_access_options(const AccessOptions& o, std::string_view listen_host) {
  if (o.token.empty() && !is_loopback(listen_host))
    throw std::invalid_argument(
        "--host " + std::string(listen_host) +
        ": listening beyond loopback needs a bearer token for the write routes; give it with --token-file FILE "
        "or the environment variable BIKESTAB_TOKEN (docs/SECURITY.md)");
  if (!o.token.empty() && (o.token.size() < kMinTokenLength || !visible_ascii(o.token)))
    throw std::invalid_argument("the bearer token (" + std::to_string(o.token.size()) +
                                " characters) must be at least " + std::to_string(kMinTokenLength) +
                                " visible ASCII characters without spaces, e.g. `openssl rand -hex 32`");
  for (const std::string& h : o.allowed_hosts)
    if (h.empty() || !visible_ascii(h) || h.find('/') != std::string::npos ||
        (h.front() != '[' && h.find(':') != std::string::npos) || (h.front() == '[' && h.back() != ']'))
      throw std::invalid_argument("--allow-host '" + h +
                                  "': must be a host name or address without a port (IPv6 in brackets, [::1])");
  for (const std::string& origin : o.cors_origins)
    if (!valid_origin(origin))
      throw std::invalid_argument("--cors-origin '" + origin +
                                  "': must be an origin, scheme://host[:port] in lower case with no path, e.g. "
                                  "https://bikes.example.org");
}

bool constant_time_equal(std::string_view a, std::string_view b) {
  // Every byte of `a` is read whatever the contents; the lengths are compared last.
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : static_cast<char>(~a[i])));
  return diff == 0 && a.size() == b.size();
}

AccessDecision check_access(const AccessOptions& o, std::string_view listen_host, const AccessRequest& rq) {
  AccessDecision d;
  if (rq.host_headers > 1) {
    d.refusal = status_problem(400, "the request has " + std::to_string(rq.host_headers) + " Host headers; send one");
    return d;
  }
  // A request without Host (HTTP/1.0) does not come from a browser, so it cannot be rebound.
  if (rq.host && !host_allowed(o, listen_host, *rq.host)) {
    d.refusal = Problem{421,
                        "misdirected-request",
                        "Misdirected request",
                        "this server does not answer for the host '" + std::string(*rq.host) +
                            "' (allowed: localhost, 127.0.0.1, [::1]" +
                            (is_wildcard(listen_host) ? "" : ", " + as_host_name(listen_host)) +
                            (o.allowed_hosts.empty() ? "" : ", the --allow-host names") + ")",
                        {}};
    return d;
  }

  const bool cors = rq.origin && cors_allowed(o, *rq.origin);
  if (!o.cors_origins.empty()) d.headers.emplace_back("Vary", "Origin");
  if (cors) d.headers.emplace_back("Access-Control-Allow-Origin", std::string(*rq.origin));
  if (cors && rq.method == "OPTIONS" && rq.preflight_method) {
    d.preflight = true;
    d.headers.emplace_back("Access-Control-Allow-Methods", kCorsMethods);
    d.headers.emplace_back("Access-Control-Allow-Headers", kCorsHeaders);
    d.headers.emplace_back("Access-Control-Max-Age", kCorsMaxAge);
    return d;
  }

  if (!is_write(rq.method, rq.path)) return d;
  if (rq.origin && !cors && !(rq.host && same_origin(*rq.origin, *rq.host))) {
    d.refusal = Problem{403,
                        "forbidden-origin",
                        "Cross-origin write refused",
                        "a " + std::string(rq.method) + " from the page of origin '" + std::string(*rq.origin) +
                            "' is refused: only the server's own page and --cors-origin origins may write",
                        {}};
    return d;
  }
  if (o.token.empty()) return d;
  const auto token = rq.authorization ? bearer_token(*rq.authorization) : std::nullopt;
  if (!token) {
    d.refusal =
        unauthorized(std::string(rq.method) + " " + std::string(rq.path) +
                     " changes the server's state and needs `Authorization: Bearer <token>` (" +
                     (rq.authorization ? "the Authorization header is not a bearer token" : "none was sent") + ")");
    d.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"bikestab\"");
    return d;
  }
  if (!constant_time_equal(*token, o.token)) {
    d.refusal = unauthorized("the bearer token is not this server's");
    d.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"bikestab\", error=\"invalid_token\"");
  }
  return d;
}

bool apply_access(const AccessOptions& o, std::string_view listen_host, const httplib::Request& req,
                  httplib::Response& res) {
  auto header = [&](const char* name) -> std::optional<std::string_view> {
    const auto it = req.headers.find(name);
    if (it == req.headers.end()) return std::nullopt;
    return std::string_view(it->second);
  };
  const AccessRequest rq{req.method,
                         req.path,
                         header("Host"),
                         header("Authorization"),
                         header("Origin"),
                         header("Access-Control-Request-Method"),
                         static_cast<int>(req.headers.count("Host"))};
  const AccessDecision d = check_access(o, listen_host, rq);
  for (const auto& [name, value] : d.headers) res.set_header(name, value);
  if (d.refusal) {
    res.status = d.refusal->status;
    res.body = problem_body(*d.refusal, req.path);
    res.set_header("Content-Type", "application/problem+json");
    // Refused before its body was read: the connection cannot carry another request.
    res.set_header("Connection", "close");
    return true;
  }
  if (d.preflight) {
    res.status = 204;
    return true;
  }
  return false;
}

}  // namespace bikestab::server
