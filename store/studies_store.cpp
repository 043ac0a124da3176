#include "store/studies_store.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "core/design_key.h"  // key_hash

namespace bikestab::store {

namespace {

constexpr const char* kNow = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')";

constexpr const char* kColumns =
    "id, kind, name, spec, status, done, total, cache_hits, attempts, coalesce(best, ''), best IS NOT NULL, "
    "coalesce(error, ''), error IS NOT NULL, created, coalesce(started, ''), started IS NOT NULL, "
    "coalesce(finished, ''), finished IS NOT NULL, updated, result IS NOT NULL OR result_id IS NOT NULL";
// The states a study ends in; an ended study may be deleted once its result is stored.
constexpr const char* kEnded = "status IN ('succeeded', 'failed', 'cancelled') AND finished IS NOT NULL";
// A result this large is followed by a truncating checkpoint: the WAL holds a copy of it.
constexpr std::size_t kBigWriteBytes = Database::kJournalSizeLimit;
// What a row takes beyond its texts (columns, header, timestamps), rounded up.
constexpr std::size_t kRowOverhead = 512;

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

// BEGIN IMMEDIATE ... COMMIT around `f`, rolled back when it throws.
template <typename F>
auto in_transaction(Database& db, F&& f) {
  db.exec("BEGIN IMMEDIATE");
  try {
    auto out = f();
    db.exec("COMMIT");
    return out;
  } catch (...) {
    try {
      db.exec("ROLLBACK");
    } catch (const StoreError&) {
      // no transaction left open: nothing to undo
    }
    throw;
  }
}

std::string bytes_text(std::int64_t n) {
  return std::to_string(n) + " bytes";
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

StudiesStore::StudiesStore(const std::string& path, Retention retention)
    : StudiesStore(path, retention, Database::Mode::wal) {}

StudiesStore::StudiesStore(const std::string& path, Retention retention, Database::Mode mode)
    : db_(path, mode), retention_(retention) {
  if (retention_.max_studies < 1 || retention_.max_bytes < 1)
    throw StoreError("the studies' retention limits must be at least 1 (max_studies " +
                     std::to_string(retention_.max_studies) + ", max_bytes " + std::to_string(retention_.max_bytes) +
                     ")");
}

void StudiesStore::delete_study(std::int64_t id) {
  std::int64_t result_id = 0;
  {
    auto st = db_.prepare("SELECT coalesce(result_id, 0) FROM studies WHERE id = ?");
    st.bind(1, id);
    if (st.step()) result_id = st.integer(0);
  }
  db_.prepare("DELETE FROM studies WHERE id = ?").bind(1, id).step();
  // The document goes with its last study.
  if (result_id != 0)
    db_.prepare("DELETE FROM study_results WHERE id = ? AND NOT EXISTS (SELECT 1 FROM studies WHERE result_id = ?)")
        .bind(1, result_id)
        .bind(2, result_id)
        .step();
}

bool StudiesStore::evict_oldest(std::int64_t keep, const std::string& why) {
  auto st = db_.prepare(std::string("SELECT id FROM studies WHERE ") + kEnded + " AND id <> ? ORDER BY id LIMIT 1");
  st.bind(1, keep);
  if (!st.step()) return false;
  const std::int64_t id = st.integer(0);
  delete_study(id);
  if (on_evict_) on_evict_(id, why);
  return true;
}

bool StudiesStore::remove(std::int64_t id) {
  std::lock_guard lock(mutex_);
  return in_transaction(db_, [&] {
    auto st = db_.prepare(std::string("SELECT 1 FROM studies WHERE id = ? AND ") + kEnded);
    st.bind(1, id);
    if (!st.step()) return false;
    delete_study(id);
    return true;
  });
}

const std::string& StudiesStore::this_process() {
  static const std::string id = host_name() + " " + std::to_string(getpid());
  return id;
}

std::int64_t StudiesStore::create(std::string_view kind, std::string_view name, std::string_view spec,
                                  std::int64_t total) {
  std::lock_guard lock(mutex_);
  return in_transaction(db_, [&] {
    auto count = [&] {
      auto st = db_.prepare("SELECT count(*) FROM studies");
      return st.step() ? st.integer(0) : 0;
    };
    // Room for the row and for one rewrite of it (a progress update writes the row anew before
    // its old pages are free).
    const auto need = 2 * static_cast<std::int64_t>(spec.size() + name.size() + kRowOverhead);
    while (count() >= retention_.max_studies)
      if (!evict_oldest(0, "max_studies"))
        throw StorageFull("the database holds " + std::to_string(count()) + " studies, the limit is " +
                          std::to_string(retention_.max_studies) +
                          ", and none has ended to make room (cancel one, or raise the limit)");
    while (db_.used_bytes() + need > retention_.max_bytes)
      if (!evict_oldest(0, "max_bytes"))
        throw StorageFull("the database uses " + bytes_text(db_.used_bytes()) + " of its limit of " +
                          bytes_text(retention_.max_bytes) + " and no ended study is left to delete");
    db_.prepare("INSERT INTO studies(kind, name, spec, status, total) VALUES (?, ?, ?, 'queued', ?)")
        .bind(1, kind)
        .bind(2, name)
        .bind(3, spec)
        .bind(4, total)
        .step();
    auto st = db_.prepare("SELECT last_insert_rowid()");
    st.step();
    return st.integer(0);
  });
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
  // Rows of before migration 7 hold their whole document in `result`.
  auto st = db_.prepare(
      "SELECT r.document IS NOT NULL, coalesce(r.document, s.result), coalesce(s.statistics, '{}') FROM studies s "
      "LEFT JOIN study_results r ON r.id = s.result_id WHERE s.id = ? AND (s.result_id IS NOT NULL OR s.result IS "
      "NOT NULL)");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  std::string out = st.text(1);
  if (st.integer(0) == 0) return out;
  out.pop_back();  // the closing brace of a non-empty object
  out.append(",\"statistics\":").append(st.text(2)).push_back('}');
  return out;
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
                          std::int64_t cache_hits, std::string_view document, std::string_view statistics,
                          std::string_view error) {
  std::lock_guard lock(mutex_);
  bool stored_big = false;
  const bool ok = in_transaction(db_, [&] {
    {
      auto st = db_.prepare("SELECT 1 FROM studies WHERE id = ? AND status IN ('running', 'cancelled')");
      st.bind(1, id);
      if (!st.step()) return false;
    }
    std::string final_status(status), final_error(error);
    std::int64_t result_id = 0;
    const auto hash = document.empty() ? 0 : static_cast<std::int64_t>(key_hash(document));
    if (!document.empty()) {
      // The document is compared only with those of its hash (a merged study's can be hundreds
      // of megabytes: binding it costs a copy).
      auto candidate = db_.prepare("SELECT 1 FROM study_results WHERE hash = ?");
      candidate.bind(1, hash);
      if (candidate.step()) {
        auto same = db_.prepare("SELECT id FROM study_results WHERE hash = ? AND document = ?");
        same.bind(1, hash).bind(2, document);
        if (same.step()) result_id = same.integer(0);
      }
    }
    if (!document.empty() && result_id == 0) {
      // The document, and the row written anew beside its old pages.
      auto row_bytes = db_.prepare(
          "SELECT length(CAST(spec AS BLOB)) + length(CAST(name AS BLOB)) FROM studies "
          "WHERE id = ?");
      row_bytes.bind(1, id);
      const std::int64_t row = row_bytes.step() ? row_bytes.integer(0) : 0;
      const auto need = static_cast<std::int64_t>(document.size()) +
                        2 * (row + static_cast<std::int64_t>(statistics.size() + best.size() + kRowOverhead));
      // (Nothing is evicted for a document larger than the whole limit.)
      while (need <= retention_.max_bytes && db_.used_bytes() + need > retention_.max_bytes &&
             evict_oldest(id, "max_bytes")) {
      }
      if (db_.used_bytes() + need > retention_.max_bytes) {
        final_status = "failed";
        final_error = "its result (" + bytes_text(need) + ") does not fit: the database uses " +
                      bytes_text(db_.used_bytes()) + " of its limit of " + bytes_text(retention_.max_bytes) +
                      " and no ended study is left to delete";
      } else {
        db_.prepare("INSERT INTO study_results(hash, document) VALUES (?, ?)")
            .bind(1, hash)
            .bind_unowned(2, document)  // `document` outlives the statement
            .step();
        auto last = db_.prepare("SELECT last_insert_rowid()");
        last.step();
        result_id = last.integer(0);
        stored_big = document.size() >= kBigWriteBytes;
      }
    }
    auto st = db_.prepare(std::string("UPDATE studies SET status = CASE status WHEN 'cancelled' THEN 'cancelled' "
                                      "ELSE ? END, done = ?, best = NULLIF(?, ''), cache_hits = ?, result = NULL, "
                                      "result_id = NULLIF(?, 0), statistics = NULLIF(?, ''), error = NULLIF(?, ''), "
                                      "finished = coalesce(finished, ") +
                          kNow + "), updated = " + kNow + " WHERE id = ?");
    st.bind(1, final_status).bind(2, done).bind(3, best).bind(4, cache_hits).bind(5, result_id);
    st.bind(6, result_id != 0 ? statistics : std::string_view()).bind(7, final_error).bind(8, id);
    return changed(db_, st);
  });
  // The WAL holds a copy of a big document: copy it into the file and empty the WAL now.
  if (stored_big) db_.checkpoint_truncate();
  return ok;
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
