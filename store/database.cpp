#include "store/database.h"

#include <sqlite3.h>
#include <sys/mman.h>

#include <algorithm>
#include <cstring>
#include <mutex>

#include "store/schema.h"

namespace bikestab::store {

namespace {

[[noreturn]] void fail(sqlite3* db, const std::string& what) {
  const char* file = db ? sqlite3_db_filename(db, "main") : nullptr;
  throw StoreError("database " + std::string(file && *file ? file : "(unopened)") + ": " + what + ": " +
                   (db ? sqlite3_errmsg(db) : "out of memory"));
}

// SQLite's allocator with its big blocks (at least kBigBlock: the record of a merged study's
// result of many megabytes, built before it is written) in anonymous maps advised to use
// transparent huge pages (THP "madvise" mode, Debian's default): 48 MB then costs a few dozen
// page faults instead of 12,000, a fifth of a merge's CPU time (docs/BENCHMARKS.md). Smaller
// blocks are SQLite's own allocator's. Every block carries a header: its size, and how it was
// allocated.
constexpr std::size_t kBigBlock = std::size_t{8} << 20;
constexpr std::size_t kHeader = 16;  // keeps the 8-byte alignment SQLite needs
sqlite3_mem_methods g_sqlite_default{};

struct BlockHeader {
  std::size_t size;
  std::size_t big;
};

void* block_malloc(int n) {
  if (n <= 0) return nullptr;
  const auto size = static_cast<std::size_t>(n);
  void* raw = nullptr;
  if (size >= kBigBlock) {
    raw = ::mmap(nullptr, size + kHeader, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) return nullptr;
    ::madvise(raw, size + kHeader, MADV_HUGEPAGE);  // advice only
  } else {
    raw = g_sqlite_default.xMalloc(n + static_cast<int>(kHeader));
    if (raw == nullptr) return nullptr;
  }
  auto* h = static_cast<BlockHeader*>(raw);
  h->size = size;
  h->big = size >= kBigBlock ? 1 : 0;
  return static_cast<char*>(raw) + kHeader;
}

BlockHeader* header_of(void* p) {
  return reinterpret_cast<BlockHeader*>(static_cast<char*>(p) - kHeader);
}

void block_free(void* p) {
  if (p == nullptr) return;
  BlockHeader* h = header_of(p);
  if (h->big != 0) {
    ::munmap(h, h->size + kHeader);
  } else {
    g_sqlite_default.xFree(h);
  }
}

int block_size(void* p) {
  return p == nullptr ? 0 : static_cast<int>(header_of(p)->size);
}

void* block_realloc(void* p, int n) {
  if (p == nullptr) return block_malloc(n);
  BlockHeader* h = header_of(p);
  const auto size = static_cast<std::size_t>(n);
  if (h->big == 0 && size < kBigBlock) {  // SQLite's own realloc, in place when it can
    void* raw = g_sqlite_default.xRealloc(h, n + static_cast<int>(kHeader));
    if (raw == nullptr) return nullptr;
    static_cast<BlockHeader*>(raw)->size = size;
    return static_cast<char*>(raw) + kHeader;
  }
  void* q = block_malloc(n);
  if (q == nullptr) return nullptr;
  std::memcpy(q, p, std::min(h->size, size));
  block_free(p);
  return q;
}

int block_roundup(int n) {
  return (n + 7) & ~7;
}

int block_init(void* data) {
  return g_sqlite_default.xInit(data);
}

void block_shutdown(void* data) {
  g_sqlite_default.xShutdown(data);
}

// Before SQLite's first use in the process (sqlite3_open initialises it); should it be in use
// already, sqlite3_config refuses and SQLite's allocator stays.
void install_allocator() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (sqlite3_config(SQLITE_CONFIG_GETMALLOC, &g_sqlite_default) != SQLITE_OK) return;
    static const sqlite3_mem_methods methods{block_malloc, block_free,     block_realloc, block_size,
                                             block_roundup, block_init, block_shutdown, g_sqlite_default.pAppData};
    sqlite3_config(SQLITE_CONFIG_MALLOC, &methods);
  });
}

}  // namespace

// ---- Statement ----

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db), stmt_(nullptr) {
  if (sqlite3_prepare_v3(db, sql.data(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT, &stmt_, nullptr) !=
      SQLITE_OK)
    fail("prepare");
}

Statement::~Statement() {
  sqlite3_finalize(stmt_);
}

Statement::Statement(Statement&& other) noexcept : db_(other.db_), stmt_(other.stmt_) {
  other.stmt_ = nullptr;
}

void Statement::fail(const char* what) const {
  store::fail(db_, what);
}

Statement& Statement::bind(int index, std::string_view text) {
  if (sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8) != SQLITE_OK)
    fail("bind");
  return *this;
}

Statement& Statement::bind_unowned(int index, std::string_view text) {
  if (sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_STATIC, SQLITE_UTF8) != SQLITE_OK)
    fail("bind");
  return *this;
}

Statement& Statement::bind_blob(int index, std::string_view bytes) {
  if (sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT) != SQLITE_OK) fail("bind");
  return *this;
}

Statement& Statement::bind(int index, std::int64_t value) {
  if (sqlite3_bind_int64(stmt_, index, value) != SQLITE_OK) fail("bind");
  return *this;
}

Statement& Statement::bind_real(int index, double value) {
  if (sqlite3_bind_double(stmt_, index, value) != SQLITE_OK) fail("bind");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  sqlite3_reset(stmt_);
  fail("step");
}

std::string Statement::text(int column) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
  return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column))) : std::string();
}

std::string_view Statement::text_view(int column) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
  return p ? std::string_view(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column))) : std::string_view();
}

std::string Statement::blob(int column) const {
  const auto* p = static_cast<const char*>(sqlite3_column_blob(stmt_, column));
  return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column))) : std::string();
}

std::int64_t Statement::integer(int column) const {
  return sqlite3_column_int64(stmt_, column);
}

double Statement::real(int column) const {
  return sqlite3_column_double(stmt_, column);
}

bool Statement::is_null(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

// ---- Database ----

Database::Database(const std::string& path) : Database(path, Mode::wal) {}

Database::Database(const std::string& path, Mode mode) : path_(path) {
  install_allocator();
  // NOMUTEX: one thread at a time per connection, by contract.
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw StoreError("database " + path + ": cannot open: " + msg);
  }
  try {
    sqlite3_extended_result_codes(db_, 1);
    sqlite3_busy_timeout(db_, kBusyTimeoutMs);
    if (mode == Mode::wal) {
      enable_wal();
    } else {
      exec("PRAGMA journal_mode=DELETE; PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON;");
    }
    migrate();
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

void Database::enable_wal() {
  if (journal_mode() != "wal") {
    auto st = prepare("PRAGMA journal_mode=WAL");
    const std::string mode = st.step() ? st.text(0) : "";
    if (mode != "wal")
      throw StoreError("database " + path_ + ": cannot enable WAL mode (journal_mode is '" + mode + "')");
  }
  // In WAL mode NORMAL never corrupts the file; a crash of the process loses nothing committed.
  exec("PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON; PRAGMA journal_size_limit=" +
       std::to_string(kJournalSizeLimit) + ";");
}

Database::~Database() {
  sqlite3_close(db_);
}

void Database::exec(std::string_view sql) {
  const std::string text(sql);
  char* err = nullptr;
  if (sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw StoreError("database " + path_ + ": " + msg);
  }
}

int Database::schema_version() {
  auto st = prepare("SELECT coalesce(max(version), 0) FROM schema_version");
  return st.step() ? static_cast<int>(st.integer(0)) : 0;
}

std::string Database::integrity_check() {
  auto st = prepare("PRAGMA integrity_check");
  std::string out;
  while (st.step()) {
    if (!out.empty()) out += '\n';
    out += st.text(0);
  }
  return out;
}

std::string Database::journal_mode() {
  auto st = prepare("PRAGMA journal_mode");
  return st.step() ? st.text(0) : "";
}

std::int64_t Database::used_bytes() {
  auto st = prepare(
      "SELECT (page_count - freelist_count) * page_size FROM pragma_page_count(), pragma_freelist_count(), "
      "pragma_page_size()");
  return st.step() ? st.integer(0) : 0;
}

bool Database::checkpoint_truncate() {
  // Columns: busy (1 when it could not finish), WAL frames, frames checkpointed.
  auto st = prepare("PRAGMA wal_checkpoint(TRUNCATE)");
  return st.step() && st.integer(0) == 0;
}

void Database::migrate() {
  // IMMEDIATE: two processes opening a new file at once migrate it once, one after the other.
  exec("BEGIN IMMEDIATE");
  try {
    exec(
        "CREATE TABLE IF NOT EXISTS schema_version ("
        " version INTEGER PRIMARY KEY,"
        " applied TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')))");
    const int current = schema_version();
    const int latest = latest_schema_version();
    if (current > latest)
      throw StoreError("database " + path_ + ": schema version " + std::to_string(current) +
                       " is newer than this build understands (" + std::to_string(latest) + ")");
    for (const Migration& m : migrations()) {
      if (m.version <= current) continue;
      exec(m.sql);
      prepare("INSERT INTO schema_version(version) VALUES (?)").bind(1, std::int64_t{m.version}).step();
    }
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

int latest_schema_version() {
  return migrations().empty() ? 0 : migrations().back().version;
}

}  // namespace bikestab::store
