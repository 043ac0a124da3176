// The SQLite adapter: one connection to one database file, opened in WAL mode with a busy
// timeout, its schema brought to the latest version on open (store/schema.cpp lists the
// migrations). Nothing outside store/ includes sqlite3.h.
//
// A Database (and its Statements) is used by one thread at a time; open one per thread.
// WAL mode with synchronous=NORMAL: a committed transaction survives a crash of the process
// (kill -9); the file is never left corrupt.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace bikestab::store {

// Any failure of the database: cannot open, not a database, disk full, busy beyond the
// timeout, a schema newer than this build. what() names the file and SQLite's message.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A prepared statement; parameters are 1-based, columns 0-based.
class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&&) = delete;
  Statement(const Statement&) = delete;

  Statement& bind(int index, std::string_view text);
  Statement& bind(int index, std::int64_t value);
  Statement& bind_real(int index, double value);            // an IEEE double, stored and read back exactly (REAL)
  Statement& bind_blob(int index, std::string_view bytes);  // any bytes, compared exactly
  // Text SQLite does not copy: it must stay unchanged until the statement is stepped to its end
  // or reset (a document of many megabytes bound once, not copied once more).
  Statement& bind_unowned(int index, std::string_view text);
  bool step();                                              // true while a row is available; throws on error
  std::string text(int column) const;
  std::string_view text_view(int column) const;  // valid until the next step() or reset()
  std::string blob(int column) const;
  std::int64_t integer(int column) const;
  double real(int column) const;
  bool is_null(int column) const;
  void reset();  // ready for new bindings

 private:
  [[noreturn]] void fail(const char* what) const;
  sqlite3* db_;
  sqlite3_stmt* stmt_;
};

class Database {
 public:
  // How long a statement waits for another connection's lock before failing.
  static constexpr int kBusyTimeoutMs = 5000;
  // The WAL file is truncated to this size whenever a checkpoint has emptied it
  // (PRAGMA journal_size_limit), so one big write does not leave a big file behind.
  static constexpr std::int64_t kJournalSizeLimit = 4 << 20;

  // Opens (creating the file if needed), enables WAL, and applies the pending migrations in
  // one transaction. Throws StoreError, also when the file's schema is newer than this build.
  explicit Database(const std::string& path);
  // A new file to be filled in one go and then used like any other: opened in rollback-journal
  // mode (pages appended to the file are not journaled, so a big insert is written once instead
  // of into the WAL and again into the file), synchronous=FULL; enable_wal() then makes it a WAL
  // database, as the constructor above does.
  enum class Mode { wal, bulk_load };
  Database(const std::string& path, Mode mode);
  void enable_wal();
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // One or more statements that return no rows.
  void exec(std::string_view sql);
  Statement prepare(std::string_view sql) { return Statement(db_, sql); }

  // The highest migration applied to this file.
  int schema_version();
  // PRAGMA integrity_check: "ok" when the file is sound, else SQLite's findings.
  std::string integrity_check();
  // "wal" once opened (PRAGMA journal_mode).
  std::string journal_mode();
  // Bytes of the pages in use (the file's pages less the free list): what the data takes.
  std::int64_t used_bytes();
  // PRAGMA wal_checkpoint(TRUNCATE): copies the WAL into the database and truncates it to zero
  // bytes; false when a reader or writer kept it from finishing (nothing is lost, it is retried).
  bool checkpoint_truncate();

  const std::string& path() const { return path_; }

 private:
  void migrate();
  std::string path_;
  sqlite3* db_ = nullptr;
};

// The version the migrations in store/schema.cpp lead to.
int latest_schema_version();

}  // namespace bikestab::store
