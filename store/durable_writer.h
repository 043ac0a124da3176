// The durable part of the result cache: one writer thread commits queued results to SQLite in
// batches (one transaction per batch, at most kBatchDelay after its first result), keeping the
// newest `max_rows` and, of their keys, key texts and values, at most `max_bytes` (each row's
// `size`; when a batch takes the total over the bound the oldest rows go until it is under
// kTrimTo of it, so the trim, which reads every row's size, runs once per tenth of the bound
// written); WAL checkpoints (the copy into the database file, and its fsync) run on a
// thread of their own, so the writer never waits for the disk. A crash of the process loses at
// most the results of the last batch, never the file.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "store/database.h"
#include "store/memory_tier.h"

namespace bikestab::store {

class DurableWriter {
 public:
  // Beyond this many queued results enqueue() waits for the writer (bounded memory).
  static constexpr std::size_t kMaxQueued = 4096;
  // A batch is committed when it holds kMaxBatch results or kBatchDelay after its first one.
  // 128: a study waits for its last batch (docs/BENCHMARKS.md).
  static constexpr std::size_t kMaxBatch = 128;
  static constexpr std::chrono::milliseconds kBatchDelay{5};
  // How often the checkpoint thread copies committed results from the WAL into the database.
  static constexpr std::chrono::milliseconds kCheckpointInterval{250};
  // Every this many checkpoints (about 30 s) one truncates the WAL (PRAGMA
  // wal_checkpoint(TRUNCATE)); the others are PASSIVE, never waiting for readers.
  static constexpr int kTruncateEvery = 120;
  // A trim by bytes leaves this fraction of max_bytes.
  static constexpr double kTrimTo = 0.9;

  struct Stats {
    std::int64_t committed = 0;     // results written
    std::int64_t write_errors = 0;  // results lost because a batch failed to commit
    std::string last_error;
  };

  // Opens (and migrates) the database and drops the rows of other `generation`s (engine
  // versions): their results may differ from this build's.
  DurableWriter(const std::string& path, std::string generation, std::int64_t max_rows, std::int64_t max_bytes);
  ~DurableWriter();  // commits what is queued
  DurableWriter(const DurableWriter&) = delete;
  DurableWriter& operator=(const DurableWriter&) = delete;

  // Queues `r`; blocks only when the queue is full.
  void enqueue(std::shared_ptr<const StoredResult> r);
  // Blocks until everything queued before the call is committed (or has failed).
  void flush();
  Stats stats() const;

 private:
  void write_loop();
  void checkpoint_loop();
  // The rows' total size, exact; deletes the oldest rows while it is above kTrimTo * max_bytes.
  void trim_bytes();

  std::string generation_;
  std::int64_t max_rows_, max_bytes_;
  std::int64_t bytes_ = 0;  // the rows' total size, at least (an update over a row is not subtracted)
  mutable std::mutex mutex_;
  std::condition_variable queued_cv_;    // the writer waits for work
  std::condition_variable progress_cv_;  // flush() and full queues wait for the writer
  std::vector<std::shared_ptr<const StoredResult>> queue_;
  std::uint64_t enqueued_ = 0, done_ = 0;
  int flush_waiters_ = 0;
  bool stopping_ = false;
  Stats stats_;
  Database db_;  // used by the writer thread only (and the constructor)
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
