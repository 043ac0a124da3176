// The studies table: one row per study (its spec, status, progress, best so far, result),
// and the job state transitions, each one SQL statement so that a crash (kill -9) leaves every
// row in a state it has been in:
//
//   queued --start--> running --finish--> succeeded | failed | cancelled
//   queued | running --cancel--> cancelled        (a running study then stores what it computed)
//   running --requeue--> queued                    (server start after a crash, graceful stop)
//   succeeded | failed | cancelled --remove--> gone (with its result, unless another study
//                                                    computed the same document)
//
// Retention: at most max_studies rows, and the database's pages in use (the result cache's
// too) within max_bytes. Making room evicts the oldest ended studies (lowest id first); a
// new study that cannot be made room for is refused (StorageFull), a result that cannot is not
// stored (the study fails, saying so). A result document is stored once however many studies
// computed it: a repeated study computes the same document, and only its cache statistics,
// which stay in its row, differ.
//
// A running study names the process that runs it (`owner`: host and pid). A server starting on
// the database requeues only the running studies whose process is gone: a study that
// `bikestab study run` is running on the same file is left to it.
//
// Thread-safe: one connection, used under a mutex (writes are a handful per second per study;
// the evaluations themselves go to the result cache, store/result_cache.h).
#pragma once

#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "store/database.h"

namespace bikestab::store {

// Migration 2 of store/schema.cpp.
inline constexpr std::string_view kStudiesMigrationSql = R"sql(
  -- Studies: parameter sweeps and NLopt optimisations run as batch jobs (docs/STUDIES.md).
  CREATE TABLE studies (
    id         INTEGER PRIMARY KEY,
    kind       TEXT NOT NULL CHECK (kind IN ('sweep', 'optimise')),
    name       TEXT NOT NULL DEFAULT '',
    spec       TEXT NOT NULL,            -- the normalised spec (studies/spec.h), replayed on resume
    status     TEXT NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    done       INTEGER NOT NULL DEFAULT 0,  -- evaluations made
    total      INTEGER NOT NULL,            -- evaluations at most
    best       TEXT,                        -- JSON: the best design so far
    cache_hits INTEGER NOT NULL DEFAULT 0,
    attempts   INTEGER NOT NULL DEFAULT 0,  -- times a worker started it (a resume adds one)
    error      TEXT,
    result     TEXT,                        -- JSON: the result document
    created    TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    started    TEXT,
    finished   TEXT,
    updated    TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
  );
  CREATE INDEX studies_by_status ON studies(status, id);
)sql";

// Migration 4: the process that runs a study.
inline constexpr std::string_view kStudiesOwnerMigrationSql = R"sql(
  ALTER TABLE studies ADD COLUMN owner TEXT;  -- "host pid" of the process running it, while it runs
)sql";

// Migration 7: results stored once, apart from the rows; a study's own cache statistics.
inline constexpr std::string_view kStudyResultsMigrationSql = R"sql(
  CREATE TABLE study_results (
    id       INTEGER PRIMARY KEY,
    hash     INTEGER NOT NULL,  -- key_hash() of the document, as a signed integer
    document TEXT NOT NULL      -- the result document without its "statistics"
  );
  CREATE INDEX study_results_by_hash ON study_results(hash);
  ALTER TABLE studies ADD COLUMN result_id INTEGER REFERENCES study_results(id);
  ALTER TABLE studies ADD COLUMN statistics TEXT;  -- JSON: the cache counts of this study's run
  CREATE INDEX studies_by_result ON studies(result_id);
)sql";

// Migration 9: the kinds "sample" and "multistart" (docs/STUDIES.md). SQLite cannot change a
// CHECK constraint, so the table is built again with every column of migrations 2, 4 and 7.
inline constexpr std::string_view kStudyKindsMigrationSql = R"sql(
  CREATE TABLE studies_kinds (
    id         INTEGER PRIMARY KEY,
    kind       TEXT NOT NULL CHECK (kind IN ('sweep', 'optimise', 'sample', 'multistart')),
    name       TEXT NOT NULL DEFAULT '',
    spec       TEXT NOT NULL,
    status     TEXT NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    done       INTEGER NOT NULL DEFAULT 0,
    total      INTEGER NOT NULL,
    best       TEXT,
    cache_hits INTEGER NOT NULL DEFAULT 0,
    attempts   INTEGER NOT NULL DEFAULT 0,
    error      TEXT,
    result     TEXT,
    created    TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    started    TEXT,
    finished   TEXT,
    updated    TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    owner      TEXT,
    result_id  INTEGER REFERENCES study_results(id),
    statistics TEXT
  );
  INSERT INTO studies_kinds (id, kind, name, spec, status, done, total, best, cache_hits, attempts, error, result,
                             created, started, finished, updated, owner, result_id, statistics)
    SELECT id, kind, name, spec, status, done, total, best, cache_hits, attempts, error, result,
           created, started, finished, updated, owner, result_id, statistics FROM studies;
  DROP TABLE studies;
  ALTER TABLE studies_kinds RENAME TO studies;
  CREATE INDEX studies_by_status ON studies(status, id);
  CREATE INDEX studies_by_result ON studies(result_id);
)sql";

// The retention limits (docs/API.md, "Retention").
struct Retention {
  static constexpr std::int64_t kDefaultMaxStudies = 1000;
  static constexpr std::int64_t kDefaultMaxBytes = std::int64_t{4} << 30;
  std::int64_t max_studies = kDefaultMaxStudies;  // rows of the studies table
  std::int64_t max_bytes = kDefaultMaxBytes;      // pages in use of the whole database file
};

// Nothing can be evicted to make room for a new study.
class StorageFull : public StoreError {
 public:
  using StoreError::StoreError;
};

struct StudyRow {
  std::int64_t id = 0;
  std::string kind, name, spec, status;
  std::int64_t done = 0, total = 0, cache_hits = 0, attempts = 0;
  std::optional<std::string> best, error;
  std::string created;
  std::optional<std::string> started, finished;
  std::string updated;
  bool has_result = false;
};

class StudiesStore {
 public:
  // Opens (and migrates) the database. Throws StoreError when a limit is below 1.
  explicit StudiesStore(const std::string& path, Retention retention = {});
  // A new file filled in one go (Database::Mode::bulk_load), then enable_wal() (a merged study).
  StudiesStore(const std::string& path, Retention retention, Database::Mode mode);
  void enable_wal() { db_.enable_wal(); }

  // Told of every study evicted to make room (its id, and which limit).
  void on_evict(std::function<void(std::int64_t, const std::string&)> f) { on_evict_ = std::move(f); }
  const Retention& retention() const { return retention_; }

  // A new queued study; returns its id. Committed when it returns. Evicts ended studies to
  // keep within the limits; StorageFull when it cannot.
  std::int64_t create(std::string_view kind, std::string_view name, std::string_view spec, std::int64_t total);

  std::optional<StudyRow> get(std::int64_t id);
  std::vector<StudyRow> list(std::int64_t limit);  // newest first
  // The result document with the study's "statistics" (its last member).
  std::optional<std::string> result(std::int64_t id);
  std::int64_t count(std::string_view status);
  std::vector<std::int64_t> ids_with_status(std::string_view status);  // oldest first

  // queued -> running (attempts + 1); false when the study is not queued.
  bool start(std::int64_t id);
  // While running: evaluations made, best so far (JSON), cache hits.
  void progress(std::int64_t id, std::int64_t done, std::string_view best, std::int64_t cache_hits);
  // running -> `status` with the result (`document`, a JSON object without "statistics", and
  // `statistics`, a JSON object; empty: none) and error. A study cancelled meanwhile stays
  // cancelled and keeps the result. A result that cannot be made room for makes the study
  // failed, without it. False when the study was neither running nor cancelled.
  bool finish(std::int64_t id, std::string_view status, std::int64_t done, std::string_view best,
              std::int64_t cache_hits, std::string_view document, std::string_view statistics, std::string_view error);
  // queued | running -> cancelled; false when it had already ended.
  bool cancel(std::int64_t id);
  // running -> queued for the studies whose process is gone: owner on this host and no longer
  // alive (no such pid, or a zombie: ended, not yet reaped), owner elsewhere and no update for kOwnerTimeout, or no owner (rows from before
  // migration 4); returns how many.
  std::int64_t requeue_running();
  bool requeue(std::int64_t id);
  // Deletes an ended study (succeeded, failed, cancelled and stored) and its result; false when
  // there is no such study or it has not ended.
  bool remove(std::int64_t id);

  // "host pid" of this process, as start() records it.
  static const std::string& this_process();

 private:
  // Deletes the oldest ended study but `keep`; false when there is none. In a transaction.
  bool evict_oldest(std::int64_t keep, const std::string& why);
  void delete_study(std::int64_t id);

  std::mutex mutex_;
  Database db_;
  Retention retention_;
  std::function<void(std::int64_t, const std::string&)> on_evict_;
};

// How long a study owned by another host may go without an update before a server here takes it
// over (its process cannot be asked whether it lives).
inline constexpr int kOwnerTimeoutSeconds = 60;

}  // namespace bikestab::store
