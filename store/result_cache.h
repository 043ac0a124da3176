// The result cache: engine results (bands, matrices, sweeps, ...) stored in the SQLite
// database under a canonical key that names everything they depend on: the
// engine version, the kind of result, the model, every parameter of the bicycle (exact) and,
// for sweeps, the speeds. The key is a text in which each number is a mark and its 8 bytes
// (nothing to format, a third shorter than decimals: studies make one per evaluation); the
// database stores it rendered with decimal numbers (canonical_text), beside the result, and
// compares it on lookup, so a hash collision is a miss, never a wrong answer.
//
// Thread-safe, in two tiers. The most recently used results (up to kMemoryBytes) are kept in
// memory: a hit there takes no SQLite read transaction, which costs syscalls and serialises
// threads on SQLite's file locks. Other lookups read the database through a pool of read
// connections (WAL: readers never block the writer), unless a Bloom filter of the hashes in the
// database (built on open, extended by every put) says the key cannot be there: most misses
// touch no SQLite either. Rows another process adds after the open are not in the filter: they
// are recomputed, never answered wrongly. put() returns at once: the result is in
// memory for find(), and one writer thread commits what is queued in batches (one transaction
// per batch, at most 5 ms after its first result). WAL checkpoints (the copy into the database
// file, and its fsync) run on a thread of their own, so the writer never waits for the disk. A
// crash of the process loses at most the results of that last batch, never the file.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <vector>

#include "core/engine.h"
#include "store/database.h"

namespace bikestab::store {

// The version of the engine whose results the cache holds: the project version and a hash of
// the sources of core/ taken at build time, so a result never outlives the code that made it.
std::string_view engine_version();

struct CacheKey {
  std::string kind;       // "band", "matrices", "sweep", ...
  std::string model;      // model_name()
  std::string canonical;  // the canonical key: text, numbers as kNumberMark + 8 bytes
  std::uint64_t hash;     // key_hash(canonical)
};

// The 64-bit hash of a canonical key that finds its row, its entry in memory and its bits in the
// filter. Not cryptographic (0.1 us instead of SHA-256's 0.4 on a study's 500-byte keys): equal
// hashes are followed by a comparison of the keys, so a collision costs a miss, never a wrong
// answer.
std::uint64_t key_hash(std::string_view canonical);

// In a canonical key a number is this byte and the 8 bytes of the double, little-endian (the
// rest of the key is printable text, names escaped to [A-Za-z0-9_%]).
inline constexpr char kNumberMark = '\x01';
void append_key_number(std::string& out, double x);
// The key with each number written by append_exact(): what the database stores and people read.
std::string canonical_text(std::string_view key);

// A number of the canonical text: the shortest digits that read back to the same double
// (std::to_chars without a precision), so two numbers print alike exactly when they are equal
// bit for bit (0 and -0 differ). The text and the key determine each other.
void append_exact(std::string& out, double x);

// The key of one computation. Benchmark parameters in the order of kParamNames, those of
// another parametrisation sorted by name; `speeds` for results that depend on them.
CacheKey result_key(std::string_view kind, const Bike& bike, Model model, std::span<const double> speeds = {});

class ResultCache {
 public:
  // Memory kept for recent results (their text and canonical key).
  static constexpr std::size_t kMemoryBytes = 64 << 20;

  struct Stats {
    std::int64_t hits = 0, misses = 0;
    std::int64_t memory_hits = 0;   // of the hits, those served from memory
    std::int64_t filtered = 0;      // of the misses, those the filter answered without SQLite
    std::int64_t committed = 0;     // results written by this instance
    std::int64_t write_errors = 0;  // results lost because a batch failed to commit
    std::string last_error;
  };

  // Rows the database keeps by default: the newest, the older ones are deleted as new ones are
  // committed (a band row is ~2.4 kB, so ~2.4 GB at most).
  static constexpr std::int64_t kDefaultMaxRows = 1'000'000;

  // Opens (and migrates) the database; drops results of other engine versions. The database
  // keeps the `max_rows` results written last (>= 1).
  explicit ResultCache(const std::string& path, std::int64_t max_rows = kDefaultMaxRows);
  ~ResultCache();  // commits what is queued
  ResultCache(const ResultCache&) = delete;
  ResultCache& operator=(const ResultCache&) = delete;

  // The stored result, or nullopt. Throws StoreError when the database cannot be read.
  std::optional<std::string> find(const CacheKey& key);
  // Queues `result` for the writer; blocks only when the queue is full.
  void put(CacheKey key, std::string result);
  // Blocks until everything put before the call is committed (or has failed).
  void flush();

  std::int64_t committed_rows();  // rows in the database
  Stats stats() const;
  const std::string& path() const { return path_; }

 private:
  struct Entry;
  struct Reader;
  using Lru = std::list<std::shared_ptr<const Entry>>;  // most recent first
  void write_loop();
  void checkpoint_loop();
  // Makes `e` the most recent entry of the memory tier, dropping the least recent over budget.
  void remember(std::shared_ptr<const Entry> e);
  void filter_add(std::uint64_t hash);
  bool filter_may_contain(std::uint64_t hash) const;
  std::unique_ptr<Reader> acquire_reader();
  void release_reader(std::unique_ptr<Reader> r);

  std::string path_;
  std::int64_t max_rows_;
  mutable std::mutex mutex_;
  std::condition_variable queued_cv_;    // the writer waits for work
  std::condition_variable progress_cv_;  // flush() and full queues wait for the writer
  Lru recent_;
  // Into recent_, by key_hash (an entry whose hash another one shares is replaced by it: a
  // miss, as in the database).
  std::unordered_map<std::uint64_t, Lru::iterator> by_hash_;
  std::size_t recent_bytes_ = 0;
  std::vector<std::uint64_t> filter_;                // Bloom filter of the hashes in the database
  std::uint64_t filter_mask_ = 0;                    // bits - 1 (a power of two)
  std::vector<std::shared_ptr<const Entry>> queue_;  // waiting for the writer
  std::uint64_t enqueued_ = 0, done_ = 0;
  int flush_waiters_ = 0;
  bool stopping_ = false;
  Stats stats_;
  std::vector<std::unique_ptr<Reader>> readers_;
  Database writer_db_;  // used by the writer thread only
  Statement insert_;
  Statement batch_time_;  // the `created` of a batch's rows
  Statement trim_;        // deletes all but the newest max_rows rows
  std::thread writer_;
  Database checkpoint_db_;  // used by the checkpoint thread only
  bool commits_since_checkpoint_ = false;
  std::condition_variable checkpoint_cv_;
  std::thread checkpointer_;
};

}  // namespace bikestab::store
