#include "store/durable_writer.h"

#include "core/design_key.h"

namespace bikestab::store {

DurableWriter::DurableWriter(const std::string& path, std::string generation, std::int64_t max_rows,
                             std::int64_t max_bytes)
    : generation_(std::move(generation)),
      max_rows_(max_rows),
      max_bytes_(max_bytes),
      db_(path),  // opens and migrates
      insert_(db_.prepare("INSERT INTO results(key, size, engine, bytes, canonical, result, created) "
                          "VALUES (?, ?, ?, ?, ?, ?, ?) "
                          "ON CONFLICT(key) DO UPDATE SET size = excluded.size, engine = excluded.engine, "
                          "bytes = excluded.bytes, canonical = excluded.canonical, result = excluded.result, "
                          "created = excluded.created")),
      batch_time_(db_.prepare("SELECT strftime('%Y-%m-%dT%H:%M:%fZ', 'now')")),
      // Row ids grow with every insert (an update keeps its row's), so the newest rows are the
      // highest ids: one range delete on the primary key, usually of nothing.
      trim_(db_.prepare("DELETE FROM results WHERE id <= (SELECT max(id) FROM results) - ?")),
      checkpoint_db_(path) {
  if (max_rows < 1)
    throw StoreError("the result cache must keep at least 1 row (asked for " + std::to_string(max_rows) + ")");
  if (max_bytes < 1)
    throw StoreError("the result cache must keep at least 1 byte (asked for " + std::to_string(max_bytes) + ")");
  db_.prepare("DELETE FROM results WHERE engine <> ?").bind(1, generation_).step();
  trim_bytes();
  db_.exec("PRAGMA wal_autocheckpoint = 0");  // checkpoint_loop() does it
  writer_ = std::thread([this] { write_loop(); });
  checkpointer_ = std::thread([this] { checkpoint_loop(); });
}

DurableWriter::~DurableWriter() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  queued_cv_.notify_all();
  checkpoint_cv_.notify_all();
  writer_.join();
  checkpointer_.join();
}

void DurableWriter::enqueue(std::shared_ptr<const StoredResult> r) {
  {
    std::unique_lock lock(mutex_);
    progress_cv_.wait(lock, [&] { return queue_.size() < kMaxQueued || stopping_; });
    queue_.push_back(std::move(r));
    ++enqueued_;
    if (queue_.size() != 1 && queue_.size() != kMaxBatch) return;  // the writer is awake or waiting out its delay
  }
  queued_cv_.notify_one();
}

void DurableWriter::flush() {
  std::unique_lock lock(mutex_);
  const std::uint64_t target = enqueued_;
  ++flush_waiters_;
  queued_cv_.notify_one();
  progress_cv_.wait(lock, [&] { return done_ >= target; });
  --flush_waiters_;
}

DurableWriter::Stats DurableWriter::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

void DurableWriter::write_loop() {
  for (;;) {
    std::vector<std::shared_ptr<const StoredResult>> batch;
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
      db_.exec("BEGIN IMMEDIATE");
      const std::string created = batch_time_.step() ? batch_time_.text(0) : std::string();  // once a batch
      batch_time_.reset();
      for (const auto& r : batch) {
        const std::string text = key_text(r->key.bytes);
        const auto size = static_cast<std::int64_t>(r->key.bytes.size() + text.size() + r->value.size());
        insert_.bind(1, static_cast<std::int64_t>(r->key.hash)).bind(2, size).bind(3, generation_);
        insert_.bind_blob(4, r->key.bytes).bind(5, text).bind(6, r->value).bind(7, created).step();
        insert_.reset();
        bytes_ += size;
      }
      trim_.bind(1, max_rows_).step();
      trim_.reset();
      if (bytes_ > max_bytes_) trim_bytes();
      db_.exec("COMMIT");
    } catch (const std::exception& ex) {
      error = ex.what();
      insert_.reset();
      trim_.reset();
      try {
        db_.exec("ROLLBACK");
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

void DurableWriter::trim_bytes() {
  auto total = db_.prepare("SELECT coalesce(sum(size), 0) FROM results");
  bytes_ = total.step() ? total.integer(0) : 0;
  if (bytes_ <= max_bytes_) return;
  const auto target = static_cast<std::int64_t>(kTrimTo * static_cast<double>(max_bytes_));
  // The oldest rows first (ids grow with every insert), until the rest is under the target.
  std::int64_t last = 0;
  for (auto st = db_.prepare("SELECT id, size FROM results ORDER BY id"); bytes_ > target && st.step();) {
    last = st.integer(0);
    bytes_ -= st.integer(1);
  }
  db_.prepare("DELETE FROM results WHERE id <= ?").bind(1, last).step();
}

void DurableWriter::checkpoint_loop() {
  int checkpoints = 0;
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
      // Now and then TRUNCATE (it waits for them, at most the busy timeout): an empty WAL.
      if (++checkpoints % kTruncateEvery == 0) {
        checkpoint_db_.checkpoint_truncate();
      } else {
        checkpoint_db_.exec("PRAGMA wal_checkpoint(PASSIVE)");
      }
    } catch (const std::exception& e) {
      std::lock_guard lock(mutex_);
      stats_.last_error = e.what();  // the next interval tries again
    }
  }
}

}  // namespace bikestab::store
