#include "store/result_cache.h"

#include <bit>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cstdio>

#include "store/engine_version_data.h"

namespace bikestab::store {

namespace {

// Beyond this many queued results put() waits for the writer (bounded memory under overload).
constexpr std::size_t kMaxQueued = 4096;
// A batch is committed when it holds kMaxBatch results or kBatchDelay after its first one.
// 128: a study waits for its last batch (docs/BENCHMARKS.md: 256 cost a 2000-evaluation study
// ~4 % of its time, 64 more commits than it saved).
constexpr std::size_t kMaxBatch = 128;
constexpr std::chrono::milliseconds kBatchDelay{5};
// How often the checkpoint thread copies committed results from the WAL into the database.
constexpr std::chrono::milliseconds kCheckpointInterval{250};
// The filter is sized for 4x the rows found on open (at least 2^17), 16 bits and 8 probes per
// key: 0.06 % false positives at that size, growing gracefully beyond it until the next open.
constexpr std::size_t kFilterBitsPerRow = 16;
constexpr int kFilterProbes = 8;

// splitmix64's finaliser: every input bit moves every output bit.
std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Two 64-bit numbers for the filter's double hashing.
std::pair<std::uint64_t, std::uint64_t> filter_seeds(std::uint64_t hash) {
  return {hash, mix64(hash ^ 0x9e3779b97f4a7c15ULL) | 1};
}

// Names of a non-benchmark parametrisation come from the request: escape all but [A-Za-z0-9_]
// so that no name can forge a line of the canonical text.
std::string escaped(std::string_view name) {
  std::string out;
  for (const char ch : name) {
    const auto u = static_cast<unsigned char>(ch);
    if (std::isalnum(u) || ch == '_') {
      out += ch;
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", u);
      out += buf;
    }
  }
  return out;
}

}  // namespace

void append_exact(std::string& out, double x) {
  char buf[32];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
}

std::string_view engine_version() {
  return BIKESTAB_ENGINE_VERSION;
}

// Appends each piece (appending also avoids GCC 12's false -Wrestrict on "literal" + string).
template <class... Pieces>
void append(std::string& out, const Pieces&... pieces) {
  (out.append(std::string_view(pieces)), ...);
}

std::uint64_t key_hash(std::string_view key) {
  // Eight bytes at a time, little-endian whatever the host, each word mixed before it is folded
  // in (the words are independent, so the multiplications overlap).
  auto word = [&](std::size_t i, std::size_t n) {
    std::uint64_t w = 0;
    for (std::size_t b = 0; b < n; ++b) w |= std::uint64_t{static_cast<unsigned char>(key[i + b])} << (8 * b);
    return w;
  };
  std::uint64_t h = 0x243f6a8885a308d3ULL ^ key.size();
  std::size_t i = 0;
  for (; i + 8 <= key.size(); i += 8) h = (h ^ mix64(word(i, 8))) * 0x9e3779b97f4a7c15ULL;
  if (i < key.size()) h = (h ^ mix64(word(i, key.size() - i) ^ 0xff)) * 0x9e3779b97f4a7c15ULL;
  return mix64(h);
}

void append_key_number(std::string& out, double x) {
  const auto bits = std::bit_cast<std::uint64_t>(x);
  out += kNumberMark;
  for (int b = 0; b < 8; ++b) out += static_cast<char>(bits >> (8 * b) & 0xff);
}

std::string canonical_text(std::string_view key) {
  std::string out;
  out.reserve(key.size() + key.size() / 2);
  for (std::size_t i = 0; i < key.size(); ++i) {
    if (key[i] != kNumberMark || i + 8 >= key.size()) {
      out += key[i];
      continue;
    }
    std::uint64_t bits = 0;
    for (int b = 0; b < 8; ++b) bits |= std::uint64_t{static_cast<unsigned char>(key[i + 1 + b])} << (8 * b);
    append_exact(out, std::bit_cast<double>(bits));
    i += 8;
  }
  return out;
}

CacheKey result_key(std::string_view kind, const Bike& bike, Model model, std::span<const double> speeds) {
  CacheKey key{std::string(kind), std::string(model_name(model)), {}, {}};
  std::string& t = key.canonical;
  t.reserve(640 + 10 * speeds.size());
  append(t, "bikestab result v2\nengine ", engine_version(), "\nkind ", escaped(kind), "\nmodel ", key.model,
         "\nparametrisation ", escaped(bike.parametrisation), "\n");
  if (bike.parametrisation == "benchmark") {
    for (std::size_t i = 0; i < Params::kCount; ++i) {
      append(t, kParamNames[i], " ");
      append_key_number(t, bike.params[i]);
      t += '\n';
    }
  } else {
    for (const auto& [name, value] : bike.values) {  // sorted
      append(t, escaped(name), " ");
      append_key_number(t, value);
      t += '\n';
    }
  }
  if (!speeds.empty()) {
    t += "speeds";
    for (const double v : speeds) {
      t += ' ';
      append_key_number(t, v);
    }
    t += "\n";
  }
  key.hash = key_hash(t);
  return key;
}

struct ResultCache::Entry {
  CacheKey key;
  std::string result;
  std::size_t bytes() const { return result.size() + key.canonical.size() + sizeof(Entry); }
};

struct ResultCache::Reader {
  explicit Reader(const std::string& path)
      : db(path), select(db.prepare("SELECT canonical, result FROM results WHERE key = ?")) {}
  Database db;
  Statement select;
};

ResultCache::ResultCache(const std::string& path, std::int64_t max_rows)
    : path_(path),
      max_rows_(max_rows),
      writer_db_(path),  // opens and migrates
      insert_(writer_db_.prepare(
          "INSERT INTO results(key, kind, model, engine, canonical, result, created) VALUES (?, ?, ?, ?, ?, ?, ?) "
          "ON CONFLICT(key) DO UPDATE SET kind = excluded.kind, model = excluded.model, "
          "engine = excluded.engine, canonical = excluded.canonical, result = excluded.result, "
          "created = excluded.created")),
      batch_time_(writer_db_.prepare("SELECT strftime('%Y-%m-%dT%H:%M:%fZ', 'now')")),
      // Row ids grow with every insert (an update keeps its row's), so the newest rows are the
      // highest ids: one range delete on the primary key, usually of nothing.
      trim_(writer_db_.prepare("DELETE FROM results WHERE id <= (SELECT max(id) FROM results) - ?")),
      checkpoint_db_(path) {
  if (max_rows < 1)
    throw StoreError("the result cache must keep at least 1 row (asked for " + std::to_string(max_rows) + ")");
  writer_db_.prepare("DELETE FROM results WHERE engine <> ?").bind(1, engine_version()).step();
  auto count = writer_db_.prepare("SELECT count(*) FROM results");
  const auto rows = static_cast<std::size_t>(count.step() ? count.integer(0) : 0);
  // 1 MiB at least: zeroing it is part of every open (a `bikestab study run`), and 8 MiB cost
  // ~2 ms there, a tenth of a 2000-evaluation study.
  std::size_t bits = std::size_t{1} << 23;  // 2^17 rows found (2^19 at 0.06 %)
  while (bits < 4 * rows * kFilterBitsPerRow) bits <<= 1;
  filter_.assign(bits / 64, 0);
  filter_mask_ = bits - 1;
  for (auto all = writer_db_.prepare("SELECT key FROM results"); all.step();)
    filter_add(static_cast<std::uint64_t>(all.integer(0)));
  readers_.push_back(std::make_unique<Reader>(path));
  writer_db_.exec("PRAGMA wal_autocheckpoint = 0");  // checkpoint_loop() does it
  writer_ = std::thread([this] { write_loop(); });
  checkpointer_ = std::thread([this] { checkpoint_loop(); });
}

ResultCache::~ResultCache() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  queued_cv_.notify_all();
  checkpoint_cv_.notify_all();
  writer_.join();
  checkpointer_.join();
}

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

void ResultCache::remember(std::shared_ptr<const Entry> e) {
  // Called with mutex_ held.
  if (auto it = by_hash_.find(e->key.hash); it != by_hash_.end()) {
    recent_bytes_ -= (*it->second)->bytes();
    recent_.erase(it->second);
    by_hash_.erase(it);
  }
  recent_bytes_ += e->bytes();
  recent_.push_front(std::move(e));
  by_hash_[recent_.front()->key.hash] = recent_.begin();
  while (recent_bytes_ > kMemoryBytes && recent_.size() > 1) {
    recent_bytes_ -= recent_.back()->bytes();
    by_hash_.erase(recent_.back()->key.hash);
    recent_.pop_back();
  }
}

void ResultCache::filter_add(std::uint64_t hash) {
  const auto [a, b] = filter_seeds(hash);
  for (int i = 0; i < kFilterProbes; ++i) {
    const std::uint64_t bit = (a + static_cast<std::uint64_t>(i) * b) & filter_mask_;
    filter_[bit / 64] |= std::uint64_t{1} << (bit % 64);
  }
}

bool ResultCache::filter_may_contain(std::uint64_t hash) const {
  const auto [a, b] = filter_seeds(hash);
  for (int i = 0; i < kFilterProbes; ++i) {
    const std::uint64_t bit = (a + static_cast<std::uint64_t>(i) * b) & filter_mask_;
    if (!(filter_[bit / 64] >> (bit % 64) & 1)) return false;
  }
  return true;
}

std::optional<std::string> ResultCache::find(const CacheKey& key) {
  std::shared_ptr<const Entry> hit;
  {
    std::lock_guard lock(mutex_);
    if (auto it = by_hash_.find(key.hash); it != by_hash_.end() && (*it->second)->key.canonical == key.canonical) {
      recent_.splice(recent_.begin(), recent_, it->second);
      hit = recent_.front();
      ++stats_.hits;
      ++stats_.memory_hits;
    } else if (!filter_may_contain(key.hash)) {
      ++stats_.misses;
      ++stats_.filtered;
      return std::nullopt;
    }
  }
  if (hit) return hit->result;  // copied outside the lock

  auto reader = acquire_reader();
  std::optional<std::string> out;
  try {
    reader->select.bind(1, static_cast<std::int64_t>(key.hash));
    if (reader->select.step() && reader->select.text(0) == canonical_text(key.canonical)) out = reader->select.text(1);
    reader->select.reset();
  } catch (...) {
    reader->select.reset();
    release_reader(std::move(reader));
    throw;
  }
  release_reader(std::move(reader));
  std::lock_guard lock(mutex_);
  if (out) {
    ++stats_.hits;
    remember(std::make_shared<const Entry>(Entry{key, *out}));
  } else {
    ++stats_.misses;
  }
  return out;
}

void ResultCache::put(CacheKey key, std::string result) {
  auto entry = std::make_shared<const Entry>(Entry{std::move(key), std::move(result)});
  {
    std::unique_lock lock(mutex_);
    progress_cv_.wait(lock, [&] { return queue_.size() < kMaxQueued || stopping_; });
    remember(entry);
    filter_add(entry->key.hash);
    queue_.push_back(std::move(entry));
    ++enqueued_;
    if (queue_.size() != 1 && queue_.size() != kMaxBatch) return;  // the writer is awake or waiting out its delay
  }
  queued_cv_.notify_one();
}

void ResultCache::flush() {
  std::unique_lock lock(mutex_);
  const std::uint64_t target = enqueued_;
  ++flush_waiters_;
  queued_cv_.notify_one();
  progress_cv_.wait(lock, [&] { return done_ >= target; });
  --flush_waiters_;
}

std::int64_t ResultCache::committed_rows() {
  auto reader = acquire_reader();
  auto st = reader->db.prepare("SELECT count(*) FROM results");
  const std::int64_t n = st.step() ? st.integer(0) : 0;
  release_reader(std::move(reader));
  return n;
}

ResultCache::Stats ResultCache::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

void ResultCache::write_loop() {
  for (;;) {
    std::vector<std::shared_ptr<const Entry>> batch;
    {
      std::unique_lock lock(mutex_);
      queued_cv_.wait(lock, [&] { return !queue_.empty() || stopping_; });
      // Let a batch gather: one transaction (and one wake-up) for many results. Queued results
      // are in the memory tier meanwhile; flush() and shutdown cut the wait short.
      queued_cv_.wait_for(lock, kBatchDelay,
                          [&] { return stopping_ || flush_waiters_ > 0 || queue_.size() >= kMaxBatch; });
      if (queue_.empty()) return;  // stopping, nothing left
      batch.swap(queue_);
    }
    progress_cv_.notify_all();  // room in the queue again
    std::string error;
    try {
      writer_db_.exec("BEGIN IMMEDIATE");
      const std::string created = batch_time_.step() ? batch_time_.text(0) : std::string();  // once a batch
      batch_time_.reset();
      for (const auto& e : batch) {
        insert_.bind(1, static_cast<std::int64_t>(e->key.hash)).bind(2, e->key.kind).bind(3, e->key.model);
        insert_.bind(4, engine_version()).bind(5, canonical_text(e->key.canonical)).bind(6, e->result);
        insert_.bind(7, created).step();
        insert_.reset();
      }
      trim_.bind(1, max_rows_).step();
      trim_.reset();
      writer_db_.exec("COMMIT");
    } catch (const std::exception& ex) {
      error = ex.what();
      insert_.reset();
      trim_.reset();
      try {
        writer_db_.exec("ROLLBACK");
      } catch (const std::exception&) {
        // no transaction open: nothing to undo
      }
    }
    {
      std::lock_guard lock(mutex_);
      done_ += batch.size();
      commits_since_checkpoint_ = commits_since_checkpoint_ || error.empty();
      if (error.empty()) {
        stats_.committed += static_cast<std::int64_t>(batch.size());
      } else {
        stats_.write_errors += static_cast<std::int64_t>(batch.size());
        stats_.last_error = error;
      }
    }
    progress_cv_.notify_all();
  }
}

void ResultCache::checkpoint_loop() {
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      checkpoint_cv_.wait_for(lock, kCheckpointInterval, [&] { return stopping_; });
      if (stopping_) return;  // closing the last connection checkpoints what is left
      if (!commits_since_checkpoint_) continue;
      commits_since_checkpoint_ = false;
    }
    try {
      // PASSIVE: copies what no reader still needs, never blocks the writer or the readers.
      checkpoint_db_.exec("PRAGMA wal_checkpoint(PASSIVE)");
    } catch (const std::exception& e) {
      std::lock_guard lock(mutex_);
      stats_.last_error = e.what();  // the next interval tries again
    }
  }
}

}  // namespace bikestab::store
