// The result cache: values under canonical keys (core/design_key.h) in the SQLite database,
// the ResultStore of the analysis pipeline (core/pipeline.h decides what is worth caching).
// It knows nothing of bicycles: a key is bytes and a 64-bit hash; the database keeps the bytes
// beside the value and compares them on every lookup, so a hash collision is a miss, never a
// wrong answer (and the key's readable text, key_text, for people).
//
// Its parts, one job each:
//   MemoryTier     (store/memory_tier.h)     recently used results, up to kMemoryBytes
//   KeyFilter      (store/key_filter.h)      most misses answered without SQLite
//   readers        (here)                    a pool of read connections (WAL: readers never
//                                            block the writer)
//   DurableWriter  (store/durable_writer.h)  batched commits, the row limit, WAL checkpoints
// Thread-safe. put() returns at once: the value is in memory for find() while the writer
// commits it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/result_store.h"
#include "store/durable_writer.h"
#include "store/key_filter.h"
#include "store/memory_tier.h"

namespace bikestab::store {

class ResultCache : public ResultStore {
 public:
  // Memory kept for recent results (their value and key).
  static constexpr std::size_t kMemoryBytes = 64 << 20;
  // Rows the database keeps by default: the newest, the older ones are deleted as new ones are
  // committed.
  static constexpr std::int64_t kDefaultMaxRows = 1'000'000;
  // Bytes of their keys, key texts and values the database keeps by default (the file takes
  // about half as much again: the key index, page slack).
  static constexpr std::int64_t kDefaultMaxBytes = std::int64_t{1} << 30;

  struct Stats {
    std::int64_t hits = 0, misses = 0;
    std::int64_t memory_hits = 0;   // of the hits, those served from memory
    std::int64_t filtered = 0;      // of the misses, those the filter answered without SQLite
    std::int64_t read_errors = 0;   // lookups the database could not answer (counted as misses)
    std::int64_t committed = 0;     // results written by this instance
    std::int64_t write_errors = 0;  // results lost because a batch failed to commit
    std::string last_error;
  };

  // Opens (and migrates) the database; drops results of other engine versions. The database
  // keeps the `max_rows` results written last (>= 1), within `max_bytes` of keys and values.
  explicit ResultCache(const std::string& path, std::int64_t max_rows = kDefaultMaxRows,
                       std::int64_t max_bytes = kDefaultMaxBytes);
  ~ResultCache() override;  // commits what is queued
  ResultCache(const ResultCache&) = delete;
  ResultCache& operator=(const ResultCache&) = delete;

  // The stored value, or nullopt (also when the database cannot be read: counted, reported to
  // on_read_error, and the caller computes).
  std::optional<std::string> find(const StoreKey& key) override;
  // Queues `value` for the writer; blocks only when the queue is full.
  void put(StoreKey key, std::string value) override;
  // Blocks until everything put before the call is committed (or has failed).
  void flush();

  // Told of every failed read (the server logs it).
  void on_read_error(std::function<void(const std::string&)> f) { on_read_error_ = std::move(f); }

  std::int64_t committed_rows();   // rows in the database
  std::int64_t committed_bytes();  // their keys, key texts and values
  Stats stats() const;
  const std::string& path() const { return path_; }

 private:
  struct Reader;
  std::unique_ptr<Reader> acquire_reader();
  void release_reader(std::unique_ptr<Reader> r);
  std::optional<std::string> read(const StoreKey& key);
  std::int64_t count(const char* sql);  // one integer a query answers

  std::string path_;
  DurableWriter writer_;  // first: it opens and migrates the file
  MemoryTier memory_;
  std::unique_ptr<KeyFilter> filter_;
  mutable std::mutex mutex_;  // readers_ and stats_
  std::vector<std::unique_ptr<Reader>> readers_;
  Stats stats_;
  std::function<void(const std::string&)> on_read_error_;
};

}  // namespace bikestab::store
