#include "store/result_cache.h"

#include "core/design_key.h"  // engine_version()

namespace bikestab::store {

struct ResultCache::Reader {
  explicit Reader(const std::string& path)
      : db(path), select(db.prepare("SELECT bytes, result FROM results WHERE key = ?")) {}
  Database db;
  Statement select;
};

ResultCache::ResultCache(const std::string& path, std::int64_t max_rows, std::int64_t max_bytes)
    : path_(path), writer_(path, std::string(engine_version()), max_rows, max_bytes), memory_(kMemoryBytes) {
  auto reader = std::make_unique<Reader>(path);
  auto count = reader->db.prepare("SELECT count(*) FROM results");
  filter_ = std::make_unique<KeyFilter>(static_cast<std::size_t>(count.step() ? count.integer(0) : 0));
  for (auto all = reader->db.prepare("SELECT key FROM results"); all.step();)
    filter_->add(static_cast<std::uint64_t>(all.integer(0)));
  readers_.push_back(std::move(reader));
}

ResultCache::~ResultCache() = default;

std::unique_ptr<ResultCache::Reader> ResultCache::acquire_reader() {
  {
    std::lock_guard lock(mutex_);
    if (!readers_.empty()) {
      auto r = std::move(readers_.back());
      readers_.pop_back();
      return r;
    }
  }
  return std::make_unique<Reader>(path_);  // one per concurrent reader, kept afterwards
}

void ResultCache::release_reader(std::unique_ptr<Reader> r) {
  std::lock_guard lock(mutex_);
  readers_.push_back(std::move(r));
}

// The row of `key` in the database, compared in full.
std::optional<std::string> ResultCache::read(const StoreKey& key) {
  auto reader = acquire_reader();
  std::optional<std::string> out;
  try {
    reader->select.bind(1, static_cast<std::int64_t>(key.hash));
    if (reader->select.step() && reader->select.blob(0) == key.bytes) out = reader->select.text(1);
    reader->select.reset();
  } catch (...) {
    reader->select.reset();
    release_reader(std::move(reader));
    throw;
  }
  release_reader(std::move(reader));
  return out;
}

std::optional<std::string> ResultCache::find(const StoreKey& key) {
  auto count = [&](bool hit, bool memory, bool filtered) {
    std::lock_guard lock(mutex_);
    ++(hit ? stats_.hits : stats_.misses);
    stats_.memory_hits += memory;
    stats_.filtered += filtered;
  };
  if (auto hit = memory_.find(key)) {
    count(true, true, false);
    return hit;
  }
  if (!filter_->may_contain(key.hash)) {
    count(false, false, true);
    return std::nullopt;
  }
  std::optional<std::string> out;
  try {
    out = read(key);
  } catch (const StoreError& e) {
    {
      std::lock_guard lock(mutex_);
      ++stats_.read_errors;
      stats_.last_error = e.what();
    }
    if (on_read_error_) on_read_error_(e.what());
  }
  count(out.has_value(), false, false);
  if (out) memory_.remember(std::make_shared<const StoredResult>(StoredResult{key, *out}));
  return out;
}

void ResultCache::put(StoreKey key, std::string value) {
  auto r = std::make_shared<const StoredResult>(StoredResult{std::move(key), std::move(value)});
  memory_.remember(r);
  filter_->add(r->key.hash);
  writer_.enqueue(std::move(r));
}

void ResultCache::flush() {
  writer_.flush();
}

std::int64_t ResultCache::count(const char* sql) {
  auto reader = acquire_reader();
  auto st = reader->db.prepare(sql);
  const std::int64_t n = st.step() ? st.integer(0) : 0;
  release_reader(std::move(reader));
  return n;
}

std::int64_t ResultCache::committed_rows() {
  return count("SELECT count(*) FROM results");
}

std::int64_t ResultCache::committed_bytes() {
  return count("SELECT coalesce(sum(size), 0) FROM results");
}

ResultCache::Stats ResultCache::stats() const {
  const DurableWriter::Stats w = writer_.stats();
  std::lock_guard lock(mutex_);
  Stats s = stats_;
  s.committed = w.committed;
  s.write_errors = w.write_errors;
  if (!w.last_error.empty()) s.last_error = w.last_error;
  return s;
}

}  // namespace bikestab::store
