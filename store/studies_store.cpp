#include "store/studies_store.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <iterator>

namespace bikestab::store {

namespace {

constexpr const char* kNow = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')";

constexpr const char* kColumns =
    "id, kind, name, spec, status, done, total, cache_hits, attempts, coalesce(best, ''), best IS NOT NULL, "
    "coalesce(error, ''), error IS NOT NULL, created, coalesce(started, ''), started IS NOT NULL, "
    "coalesce(finished, ''), finished IS NOT NULL, updated, result IS NOT NULL";

std::optional<std::string> maybe(const Statement& st, int text, int present) {
  if (st.integer(present) == 0) return std::nullopt;
  return st.text(text);
}

StudyRow row_of(const Statement& st) {
  StudyRow r;
  r.id = st.integer(0);
  r.kind = st.text(1);
  r.name = st.text(2);
  r.spec = st.text(3);
  r.status = st.text(4);
  r.done = st.integer(5);
  r.total = st.integer(6);
  r.cache_hits = st.integer(7);
  r.attempts = st.integer(8);
  r.best = maybe(st, 9, 10);
  r.error = maybe(st, 11, 12);
  r.created = st.text(13);
  r.started = maybe(st, 14, 15);
  r.finished = maybe(st, 16, 17);
  r.updated = st.text(18);
  r.has_result = st.integer(19) != 0;
  return r;
}

// An UPDATE that reports whether it changed a row.
bool changed(Database& db, Statement& st) {
  st.step();
  auto n = db.prepare("SELECT changes()");
  return n.step() && n.integer(0) > 0;
}

// UPDATE studies SET <set>, updated = now WHERE id = ? AND <where>; whether it changed the row.
bool transition(Database& db, const std::string& set, const std::string& where, std::int64_t id) {
  auto st = db.prepare("UPDATE studies SET " + set + ", updated = " + kNow + " WHERE id = ? AND " + where);
  st.bind(1, id);
  return changed(db, st);
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

// Whether the process `owner` ("host pid") may still be running its study.
bool owner_alive(const std::string& owner, std::int64_t seconds_since_update) {
  const std::size_t space = owner.rfind(' ');
  if (space == std::string::npos) return false;
  if (owner.substr(0, space) != host_name()) return seconds_since_update < kOwnerTimeoutSeconds;
  const long pid = std::strtol(owner.c_str() + space + 1, nullptr, 10);
  if (pid <= 0) return false;
  if (pid == static_cast<long>(getpid())) return false;  // this process starts afresh: not ours any more
  if (!(kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM)) return false;
  // kill(pid, 0) also succeeds on a zombie (killed, not yet reaped by its parent): it runs
  // nothing any more. Its state is the letter after the command name in /proc/PID/stat.
  // Without /proc (or a line it cannot parse) kill's answer stands.
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  const std::string line((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const std::size_t paren = line.rfind(')');
  if (paren == std::string::npos || paren + 2 >= line.size()) return true;
  const char state = line[paren + 2];
  return state != 'Z' && state != 'X' && state != 'x';
}

}  // namespace

StudiesStore::StudiesStore(const std::string& path) : db_(path) {}

const std::string& StudiesStore::this_process() {
  static const std::string id = host_name() + " " + std::to_string(getpid());
  return id;
}

std::int64_t StudiesStore::create(std::string_view kind, std::string_view name, std::string_view spec,
                                  std::int64_t total) {
  std::lock_guard lock(mutex_);
  db_.prepare("INSERT INTO studies(kind, name, spec, status, total) VALUES (?, ?, ?, 'queued', ?)")
      .bind(1, kind)
      .bind(2, name)
      .bind(3, spec)
      .bind(4, total)
      .step();
  auto st = db_.prepare("SELECT last_insert_rowid()");
  st.step();
  return st.integer(0);
}

std::optional<StudyRow> StudiesStore::get(std::int64_t id) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare(std::string("SELECT ") + kColumns + " FROM studies WHERE id = ?");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  return row_of(st);
}

std::vector<StudyRow> StudiesStore::list(std::int64_t limit) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare(std::string("SELECT ") + kColumns + " FROM studies ORDER BY id DESC LIMIT ?");
  st.bind(1, limit);
  std::vector<StudyRow> out;
  while (st.step()) out.push_back(row_of(st));
  return out;
}

std::optional<std::string> StudiesStore::result(std::int64_t id) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("SELECT result FROM studies WHERE id = ? AND result IS NOT NULL");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  return st.text(0);
}

std::int64_t StudiesStore::count(std::string_view status) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("SELECT count(*) FROM studies WHERE status = ?");
  st.bind(1, status);
  return st.step() ? st.integer(0) : 0;
}

std::vector<std::int64_t> StudiesStore::ids_with_status(std::string_view status) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("SELECT id FROM studies WHERE status = ? ORDER BY id");
  st.bind(1, status);
  std::vector<std::int64_t> out;
  while (st.step()) out.push_back(st.integer(0));
  return out;
}

bool StudiesStore::start(std::int64_t id) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare(std::string("UPDATE studies SET status = 'running', attempts = attempts + 1, owner = ?, "
                                    "started = coalesce(started, ") +
                        kNow + "), updated = " + kNow + " WHERE id = ? AND status = 'queued'");
  st.bind(1, this_process()).bind(2, id);
  return changed(db_, st);
}

void StudiesStore::progress(std::int64_t id, std::int64_t done, std::string_view best, std::int64_t cache_hits) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare(std::string("UPDATE studies SET done = ?, best = NULLIF(?, ''), cache_hits = ?, updated = ") +
                        kNow + " WHERE id = ? AND status = 'running'");
  st.bind(1, done).bind(2, best).bind(3, cache_hits).bind(4, id).step();
}

bool StudiesStore::finish(std::int64_t id, std::string_view status, std::int64_t done, std::string_view best,
                          std::int64_t cache_hits, std::string_view result, std::string_view error) {
  std::lock_guard lock(mutex_);
  auto st =
      db_.prepare(std::string("UPDATE studies SET status = CASE status WHEN 'cancelled' THEN 'cancelled' ELSE ? END, "
                              "done = ?, best = NULLIF(?, ''), cache_hits = ?, result = NULLIF(?, ''), "
                              "error = NULLIF(?, ''), finished = coalesce(finished, ") +
                  kNow + "), updated = " + kNow + " WHERE id = ? AND status IN ('running', 'cancelled')");
  st.bind(1, status).bind(2, done).bind(3, best).bind(4, cache_hits).bind(5, result).bind(6, error).bind(7, id);
  return changed(db_, st);
}

bool StudiesStore::cancel(std::int64_t id) {
  std::lock_guard lock(mutex_);
  // A queued study ends here; a running one gets `finished` when its worker stores the result.
  return transition(
      db_,
      std::string("status = 'cancelled', finished = CASE status WHEN 'queued' THEN ") + kNow + " ELSE finished END",
      "status IN ('queued', 'running')", id);
}

std::int64_t StudiesStore::requeue_running() {
  std::lock_guard lock(mutex_);
  std::vector<std::int64_t> gone;
  {
    auto st = db_.prepare(
        "SELECT id, coalesce(owner, ''), CAST((julianday('now') - julianday(updated)) * 86400 AS INTEGER) "
        "FROM studies "
        "WHERE status = 'running' ORDER BY id");
    while (st.step())
      if (!owner_alive(st.text(1), st.integer(2))) gone.push_back(st.integer(0));
  }
  std::int64_t n = 0;
  for (const std::int64_t id : gone) n += transition(db_, "status = 'queued'", "status = 'running'", id);
  return n;
}

bool StudiesStore::requeue(std::int64_t id) {
  std::lock_guard lock(mutex_);
  return transition(db_, "status = 'queued'", "status = 'running'", id);
}

}  // namespace bikestab::store
