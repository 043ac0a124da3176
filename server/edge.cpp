#include "server/edge.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fcntl.h>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <vector>

namespace bikestab::server {

namespace {

using Clock = std::chrono::steady_clock;

// One open connection. Owned by the poller while it waits, by one worker while it is served.
struct Connection {
  int fd = -1;
  std::string in;          // received, not yet read by httplib
  std::size_t ready = 0;   // bytes that make the complete request (head, and body if its length is known)
  bool lingering = false;  // refused: answer sent, reading what the client still sends until it stops
  Clock::time_point deadline, since;
  std::string remote_ip, local_ip;
  int remote_port = 0, local_port = 0;
  int requests = 0;
};

std::string ip_of(const sockaddr_storage& a, int& port) {
  char buf[INET6_ADDRSTRLEN] = {};
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
    inet_ntop(AF_INET, &v4->sin_addr, buf, sizeof buf);
    port = ntohs(v4->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
    inet_ntop(AF_INET6, &v6->sin6_addr, buf, sizeof buf);
    port = ntohs(v6->sin6_port);
  }
  return buf;
}

// The reason phrases of the statuses the edge answers itself.
const char* reason_phrase(int status) {
  switch (status) {
    case 400:
      return "Bad Request";
    case 413:
      return "Payload Too Large";
    case 431:
      return "Request Header Fields Too Large";
    default:
      return "Error";
  }
}

int poll_ms(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return static_cast<int>(std::clamp<long long>(left, 0, 60'000));
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n'))
    s.remove_suffix(1);
  return s;
}

// The target of the request line ("/api/v1/band?x"), or "" before the line is complete.
std::string request_target(std::string_view in) {
  const std::size_t eol = in.find('\n'), sp = in.find(' ');
  if (eol == std::string_view::npos || sp == std::string_view::npos || sp > eol) return "";
  const std::size_t end = std::min(in.find(' ', sp + 1), eol);
  return std::string(trimmed(in.substr(sp + 1, end - sp - 1)));
}

// What the poller makes of a complete head.
struct Head {
  std::size_t end = 0;         // bytes of the head, its blank line included
  std::size_t body = 0;        // bytes of body to wait for (Content-Length)
  bool stream_body = false;    // chunked: the worker reads the body (kBodyTimeout)
  bool send_continue = false;  // Expect: 100-continue with a length: the edge answers 100 itself
  int refuse = 0;              // a status the edge answers itself
  std::string detail, target;
};

// The head of `in` (which holds its blank line at `end`): the limits and the body's framing.
// `in` is edited for httplib: Range dropped (no route answers ranges: the whole answer, 200);
// a request without Content-Length or chunked coding has no body (RFC 9112), so it is given
// "Content-Length: 0" (httplib would read it to the end of the connection); an
// Expect: 100-continue the edge answers itself is dropped.
Head examine_head(std::string& in, std::size_t end) {
  Head h;
  h.end = end;
  std::vector<std::pair<std::size_t, std::size_t>> ranges, expects;  // lines to drop: [from, to)
  std::optional<std::string> length;
  bool chunked = false, other_coding = false;
  std::size_t fields = 0, at = 0;
  bool first = true;
  while (at < end) {
    const std::size_t eol = in.find('\n', at);
    const std::size_t next = eol == std::string::npos ? end : eol + 1;
    const std::string_view line = trimmed(std::string_view(in).substr(at, next - at));
    if (!first && next - at > edge::kMaxLineBytes) {  // the request line: httplib's 414
      h.refuse = 431;
      h.detail = "a header line exceeds " + std::to_string(edge::kMaxLineBytes) + " bytes";
      return h;
    }
    if (first) {
      h.target = request_target(in);
      first = false;
    } else if (!line.empty()) {
      if (++fields > edge::kMaxHeaderFields) {
        h.refuse = 431;
        h.detail = "the request has more than " + std::to_string(edge::kMaxHeaderFields) + " header fields";
        return h;
      }
      const std::size_t colon = line.find(':');
      const std::string_view name = line.substr(0, colon), value = colon == std::string_view::npos
                                                                       ? std::string_view()
                                                                       : trimmed(line.substr(colon + 1));
      if (iequals(name, "range")) {
        ranges.emplace_back(at, next);
      } else if (iequals(name, "content-length")) {
        const bool digits = !value.empty() && value.size() <= 18 &&
                            std::all_of(value.begin(), value.end(), [](char c) { return c >= '0' && c <= '9'; });
        if (!digits || (length && *length != value)) {
          h.refuse = 400;
          h.detail = "Content-Length must be one decimal number of bytes (got '" + std::string(value.substr(0, 40)) +
                     "'" + (length && *length != value ? " after '" + *length + "'" : std::string()) + ")";
          return h;
        }
        length = std::string(value);
      } else if (iequals(name, "transfer-encoding")) {
        (iequals(value, "chunked") ? chunked : other_coding) = true;
      } else if (iequals(name, "expect") && iequals(value, "100-continue")) {
        expects.emplace_back(at, next);
      }
    }
    at = next;
  }
  if (other_coding || (chunked && length)) {
    h.refuse = 400;
    h.detail = other_coding ? "the only Transfer-Encoding accepted is chunked"
                            : "a request may not have both Content-Length and Transfer-Encoding";
    return h;
  }
  if (length) {
    h.body = std::stoull(*length);
    if (h.body > kMaxBodyBytes) {
      h.refuse = 413;
      h.detail = "the request body exceeds the limit of " + std::to_string(kMaxBodyBytes) + " bytes";
      return h;
    }
  }
  h.stream_body = chunked;
  if (!chunked && !expects.empty()) {
    h.send_continue = h.body > 0;
    ranges.insert(ranges.end(), expects.begin(), expects.end());
    std::sort(ranges.begin(), ranges.end());
  }
  for (auto it = ranges.rbegin(); it != ranges.rend(); ++it) {
    in.erase(it->first, it->second - it->first);
    h.end -= it->second - it->first;
  }
  if (!chunked && !length) {
    const std::size_t blank = in.compare(h.end - 2, 2, "\r\n") == 0 ? h.end - 2 : h.end - 1;
    constexpr std::string_view kNoBody = "Content-Length: 0\r\n";
    in.insert(blank, kNoBody);
    h.end += kNoBody.size();
  }
  return h;
}

// Where the head ends (after its blank line), or npos.
std::size_t head_end(const std::string& in) {
  for (std::size_t at = in.find('\n'); at != std::string::npos; at = in.find('\n', at + 1)) {
    if (at + 1 < in.size() && in[at + 1] == '\n') return at + 2;
    if (at + 2 < in.size() && in[at + 1] == '\r' && in[at + 2] == '\n') return at + 3;
  }
  return std::string::npos;
}

// httplib's Stream over a connection: its buffered bytes first, then the socket, with the
// edge's deadlines; every wait also ends when the edge stops.
class EdgeStream final : public httplib::Stream {
 public:
  EdgeStream(Connection& c, int stop_fd, const std::atomic<bool>& stopping)
      : c_(c), stop_fd_(stop_fd), stopping_(stopping), read_deadline_(Clock::now() + edge::kBodyTimeout) {}

  bool is_readable() const override { return pos_ < c_.in.size() || wait(POLLIN, read_deadline_); }
  bool is_writable() const override { return wait(POLLOUT, write_deadline()); }

  ssize_t read(char* ptr, std::size_t size) override {
    if (pos_ < c_.in.size()) {
      const std::size_t n = std::min(size, c_.in.size() - pos_);
      std::memcpy(ptr, c_.in.data() + pos_, n);
      pos_ += n;
      return static_cast<ssize_t>(n);
    }
    for (;;) {
      if (failed_ || stopping_ || !wait(POLLIN, read_deadline_)) return fail();
      const ssize_t n = ::recv(c_.fd, ptr, size, 0);
      if (n >= 0) return n;
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return fail();
    }
  }

  ssize_t write(const char* ptr, std::size_t size) override {
    if (!write_started_) {
      write_started_ = true;
      write_deadline_ = Clock::now() + edge::kWriteTimeout;
    }
    std::size_t sent = 0;
    while (sent < size) {
      if (failed_) return -1;
      const ssize_t n = ::send(c_.fd, ptr + sent, size - sent, MSG_NOSIGNAL);
      if (n > 0) {
        sent += static_cast<std::size_t>(n);
      } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
        if (!wait(POLLOUT, write_deadline())) return fail();
      } else {
        return fail();
      }
    }
    return static_cast<ssize_t>(size);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = c_.remote_ip;
    port = c_.remote_port;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = c_.local_ip;
    port = c_.local_port;
  }
  socket_t socket() const override { return c_.fd; }

  bool failed() const { return failed_; }
  std::size_t consumed() const { return pos_; }

 private:
  ssize_t fail() {
    failed_ = true;
    return -1;
  }
  Clock::time_point write_deadline() const {
    return write_started_ ? write_deadline_ : Clock::now() + edge::kWriteTimeout;
  }
  Clock::time_point stop_deadline() const {
    if (stop_seen_ == Clock::time_point{}) stop_seen_ = Clock::now();
    return stop_seen_ + edge::kStopGrace;
  }
  // Whether the socket became ready for `events` (or hung up) before the deadline. A read
  // gives up when the edge stops; a write then goes on for edge::kStopGrace at most.
  bool wait(short events, Clock::time_point deadline) const {
    for (;;) {
      const bool reading = events == POLLIN, watch_stop = reading || !stopping_;
      if (!reading && stopping_) deadline = std::min(deadline, stop_deadline());
      pollfd fds[2] = {{c_.fd, events, 0}, {stop_fd_, POLLIN, 0}};
      const int r = ::poll(fds, watch_stop ? 2 : 1, poll_ms(deadline));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
      if (fds[0].revents) return true;
      if (reading) return false;
    }
  }

  Connection& c_;
  int stop_fd_;
  const std::atomic<bool>& stopping_;
  std::size_t pos_ = 0;
  bool failed_ = false, write_started_ = false;
  Clock::time_point read_deadline_, write_deadline_;
  mutable Clock::time_point stop_seen_{};
};

// httplib's accept loop runs each "task" at once: the task hands the socket to the poller.
class InlineQueue final : public httplib::TaskQueue {
 public:
  void enqueue(std::function<void()> fn) override { fn(); }
  void shutdown() override {}
};

}  // namespace

struct EdgeServer::Impl {
  Impl(EdgeServer& server, EdgeOptions o) : owner(server), options(std::move(o)) {
    epoll_fd = ::epoll_create1(EPOLL_CLOEXEC);
    wake_fd = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    stop_fd = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    if (epoll_fd < 0 || wake_fd < 0 || stop_fd < 0) throw std::runtime_error("edge: cannot create epoll or eventfd");
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = wake_fd;
    ::epoll_ctl(epoll_fd, EPOLL_CTL_ADD, wake_fd, &ev);
    poller = std::thread([this] { poll_loop(); });
    for (int i = 0; i < std::max(1, options.workers); ++i) workers.emplace_back([this] { work_loop(); });
  }
  ~Impl() {
    shutdown();
    ::close(epoll_fd);
    ::close(wake_fd);
    ::close(stop_fd);
  }

  EdgeServer& owner;
  EdgeOptions options;
  int epoll_fd = -1, wake_fd = -1, stop_fd = -1;
  std::atomic<bool> stopping{false};
  std::atomic<std::size_t> open{0};
  std::once_flag shutdown_once;
  std::thread poller;
  std::vector<std::thread> workers;

  // To the poller: new sockets and connections back from a worker.
  std::mutex inbox_mutex;
  std::vector<int> new_sockets;
  std::vector<std::unique_ptr<Connection>> returned;
  // To the workers: connections with a complete request.
  std::mutex ready_mutex;
  std::condition_variable ready_cv;
  std::deque<std::unique_ptr<Connection>> ready_queue;
  // The poller's own.
  std::unordered_map<int, std::unique_ptr<Connection>> waiting;

  void wake() const {
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = ::write(wake_fd, &one, sizeof one);
  }

  void adopt(int fd) {
    {
      std::lock_guard lock(inbox_mutex);
      new_sockets.push_back(fd);
    }
    wake();
  }

  void close_connection(std::unique_ptr<Connection> c) {
    ::close(c->fd);
    --open;
  }

  void shutdown() {
    std::call_once(shutdown_once, [this] {
      stopping = true;
      const std::uint64_t one = 1;
      [[maybe_unused]] const ssize_t n = ::write(stop_fd, &one, sizeof one);
      wake();
      ready_cv.notify_all();
      if (poller.joinable()) poller.join();
      for (auto& w : workers)
        if (w.joinable()) w.join();
      std::lock_guard lock(inbox_mutex);
      for (auto& c : returned) close_connection(std::move(c));
      returned.clear();
      for (int fd : new_sockets) ::close(fd);
      new_sockets.clear();
    });
  }

  // ---- The poller ----

  void watch(std::unique_ptr<Connection> c) {
    epoll_event ev{};
    ev.events = EPOLLIN | EPOLLRDHUP;
    ev.data.fd = c->fd;
    ::epoll_ctl(epoll_fd, EPOLL_CTL_ADD, c->fd, &ev);
    const int fd = c->fd;
    waiting[fd] = std::move(c);
    advance(fd);  // bytes already buffered (the next request of a keep-alive connection)
  }

  void drop(int fd) {
    auto it = waiting.find(fd);
    if (it == waiting.end()) return;
    ::epoll_ctl(epoll_fd, EPOLL_CTL_DEL, fd, nullptr);
    close_connection(std::move(it->second));
    waiting.erase(it);
  }

  void take_new(int fd) {
    if (open >= edge::kMaxConnections) {
      // Room for the new one: close the connection that has waited longest for its request.
      auto oldest = std::min_element(waiting.begin(), waiting.end(),
                                     [](const auto& a, const auto& b) { return a.second->since < b.second->since; });
      if (oldest == waiting.end()) {
        ::close(fd);
        return;
      }
      drop(oldest->first);
    }
    ++open;
    const int flags = ::fcntl(fd, F_GETFL, 0);
    ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
    const int yes = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);  // head and body go out in separate writes
    auto c = std::make_unique<Connection>();
    c->fd = fd;
    c->since = Clock::now();
    c->deadline = c->since + edge::kIdleTimeout;
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    if (::getpeername(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0) c->remote_ip = ip_of(a, c->remote_port);
    len = sizeof a;
    if (::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0) c->local_ip = ip_of(a, c->local_port);
    watch(std::move(c));
  }

  // Reads what the socket has; false when the connection ended.
  // At most the head's limit (plus one byte, to see it broken) until the head is known, then
  // the request's bytes: a connection never holds more than its request.
  bool receive(Connection& c) {
    char buf[16384];
    for (;;) {
      const std::size_t cap = c.lingering ? sizeof buf : c.ready ? c.ready : edge::kMaxHeadBytes + 1;
      if (!c.lingering && c.in.size() >= cap) return true;
      const ssize_t n = ::recv(c.fd, buf, std::min(sizeof buf, cap - (c.lingering ? 0 : c.in.size())), 0);
      if (n > 0) {
        if (!c.lingering) c.in.append(buf, static_cast<std::size_t>(n));  // refused: read and forget
        continue;
      }
      if (n == 0) return false;
      return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
    }
  }

  // The edge's own answer, then a lingering close: what the client still sends is read (and
  // dropped) for a second, so that it sees the answer rather than a reset.
  void refuse(Connection& c, int status, const std::string& detail, const std::string& target) {
    const EdgeAnswer a = options.refuse(status, detail, target);
    if (options.log_refusal) options.log_refusal(status, detail, target, c.remote_ip);
    std::string text = "HTTP/1.1 " + std::to_string(a.status) + " " + reason_phrase(a.status) + "\r\n";
    for (const auto& [name, value] : options.headers) text.append(name).append(": ").append(value).append("\r\n");
    text += "Content-Type: application/problem+json\r\nContent-Length: " + std::to_string(a.body.size()) +
            "\r\nConnection: close\r\n\r\n" + a.body;
    [[maybe_unused]] const ssize_t n = ::send(c.fd, text.data(), text.size(), MSG_NOSIGNAL);
    ::shutdown(c.fd, SHUT_WR);
    c.lingering = true;
    c.in.clear();
    c.in.shrink_to_fit();
    c.deadline = Clock::now() + std::chrono::seconds(1);
  }

  // Moves a connection on from what it has buffered: to a worker when its request is complete.
  void advance(int fd) {
    Connection& c = *waiting.at(fd);
    if (c.lingering) return;
    if (c.ready == 0) {
      if (c.in.empty()) return;
      const std::size_t end = head_end(c.in);
      if (end == std::string::npos ? c.in.size() > edge::kMaxHeadBytes : end > edge::kMaxHeadBytes) {
        refuse(c, 431, "the request head exceeds " + std::to_string(edge::kMaxHeadBytes) + " bytes",
               request_target(c.in));
        return;
      }
      if (end == std::string::npos) return;
      const Head h = examine_head(c.in, end);
      if (h.refuse) {
        refuse(c, h.refuse, h.detail, h.target);
        return;
      }
      c.ready = h.stream_body ? h.end : h.end + h.body;
      if (h.send_continue && c.in.size() < c.ready) {
        constexpr std::string_view kContinue = "HTTP/1.1 100 Continue\r\n\r\n";
        [[maybe_unused]] const ssize_t n = ::send(c.fd, kContinue.data(), kContinue.size(), MSG_NOSIGNAL);
      }
      c.deadline = Clock::now() + edge::kBodyTimeout;
    }
    if (c.in.size() < c.ready) return;
    ::epoll_ctl(epoll_fd, EPOLL_CTL_DEL, fd, nullptr);
    auto owned = std::move(waiting.at(fd));
    waiting.erase(fd);
    {
      std::lock_guard lock(ready_mutex);
      ready_queue.push_back(std::move(owned));
    }
    ready_cv.notify_one();
  }

  void poll_loop() {
    std::vector<epoll_event> events(256);
    while (!stopping) {
      const int n = ::epoll_wait(epoll_fd, events.data(), static_cast<int>(events.size()), 100);
      std::vector<int> fresh;
      std::vector<std::unique_ptr<Connection>> back;
      {
        std::lock_guard lock(inbox_mutex);
        fresh.swap(new_sockets);
        back.swap(returned);
      }
      if (stopping) {
        for (int fd : fresh) ::close(fd);
        for (auto& c : back) close_connection(std::move(c));
        break;
      }
      for (int fd : fresh) take_new(fd);
      for (auto& c : back) watch(std::move(c));
      for (int i = 0; i < n; ++i) {
        const int fd = events[static_cast<std::size_t>(i)].data.fd;
        if (fd == wake_fd) {
          std::uint64_t count = 0;
          [[maybe_unused]] const ssize_t r = ::read(wake_fd, &count, sizeof count);
          continue;
        }
        auto it = waiting.find(fd);
        if (it == waiting.end()) continue;
        Connection& c = *it->second;
        const bool was_idle = c.in.empty() && c.ready == 0;
        if (!receive(c)) {
          drop(fd);
          continue;
        }
        if (was_idle && !c.in.empty() && !c.lingering) c.deadline = Clock::now() + edge::kHeaderTimeout;
        advance(fd);
      }
      // Deadlines: idle, head, body and lingering connections that ran out of time are closed.
      const auto now = Clock::now();
      std::vector<int> late;
      for (const auto& [fd, c] : waiting)
        if (c->deadline <= now) late.push_back(fd);
      for (int fd : late) drop(fd);
    }
    for (auto& [fd, c] : waiting) close_connection(std::move(c));
    waiting.clear();
  }

  // ---- The workers ----

  void work_loop() {
    for (;;) {
      std::unique_ptr<Connection> c;
      {
        std::unique_lock lock(ready_mutex);
        ready_cv.wait(lock, [&] { return stopping || !ready_queue.empty(); });
        if (ready_queue.empty()) return;  // stopping, nothing left
        c = std::move(ready_queue.front());
        ready_queue.pop_front();
      }
      serve(std::move(c));
    }
  }

  void serve(std::unique_ptr<Connection> c) {
    ++c->requests;
    const bool last = stopping || c->requests >= edge::kMaxRequestsPerConnection;
    bool closed = false, ok = false;
    EdgeStream stream(*c, stop_fd, stopping);
    try {
      ok = owner.serve_request(stream, last, closed);
    } catch (...) {
      ok = false;  // httplib answered what it could; the connection is given up
    }
    if (!ok || closed || last || stream.failed() || stopping) {
      close_connection(std::move(c));
      return;
    }
    c->in.erase(0, stream.consumed());
    if (c->in.capacity() > 2 * edge::kMaxHeadBytes) c->in.shrink_to_fit();
    c->ready = 0;
    c->since = Clock::now();
    c->deadline = c->since + edge::kKeepAliveTimeout;
    {
      std::lock_guard lock(inbox_mutex);
      returned.push_back(std::move(c));
    }
    wake();
  }
};

EdgeServer::EdgeServer(EdgeOptions options) {
  new_task_queue = [] { return new InlineQueue; };
  impl_ = std::make_unique<Impl>(*this, std::move(options));
  // The Keep-Alive header httplib writes: the edge's own figures.
  set_keep_alive_timeout(edge::kKeepAliveTimeout.count());
  set_keep_alive_max_count(edge::kMaxRequestsPerConnection);
}

EdgeServer::~EdgeServer() {
  shutdown_edge();
}

bool EdgeServer::raise_backlog() {
  const socket_t sock = svr_sock_;
  return sock != INVALID_SOCKET && ::listen(sock, edge::kListenBacklog) == 0;
}

void EdgeServer::shutdown_edge() {
  impl_->shutdown();
}

std::size_t EdgeServer::open_connections() const {
  return impl_->open;
}

bool EdgeServer::process_and_close_socket(socket_t sock) {
  if (impl_->stopping) {
    ::close(sock);
    return false;
  }
  impl_->adopt(sock);
  return true;
}

bool EdgeServer::serve_request(httplib::Stream& stream, bool last, bool& closed) {
  return process_request(stream, last, closed, nullptr);
}

}  // namespace bikestab::server
