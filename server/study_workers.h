// The server's pool of study workers: a queue of stored studies (store/studies_store.h) and
// threads that run them one each (studies/job.h), sharing the server's result cache.
//
// On construction the studies a previous process left running (a crash, kill -9) are queued
// again, before those that were waiting, and resumed; on destruction the running ones are
// interrupted and go back to the queue. Cancellation is polled before every evaluation, so a
// study stops within milliseconds of cancel().
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "store/result_cache.h"
#include "store/studies_store.h"
#include "studies/spec.h"

namespace bikestab::server {

struct StudyWorkerOptions {
  int workers = -1;                 // threads running studies; -1: half the hardware threads, at least one;
                                    // 0: none (studies are stored and queued, never run: for tests)
  int max_queued = 16;              // studies waiting beyond this are refused (429 too-many-studies)
  store::Retention retention = {};  // stored studies and database bytes (store/studies_store.h)
};

class StudyWorkers {
 public:
  StudyWorkers(const std::string& db_path, store::ResultCache& cache, StudyWorkerOptions options,
               std::function<void(const std::string&)> log);
  ~StudyWorkers();  // interrupts the running studies (they stay queued) and joins the threads
  StudyWorkers(const StudyWorkers&) = delete;
  StudyWorkers& operator=(const StudyWorkers&) = delete;

  // Stores and queues a study, evicting the oldest ended studies beyond the retention limits;
  // ProblemError 429 when max_queued studies are waiting, 507 when nothing can be evicted.
  std::int64_t submit(const studies::StudySpec& spec);

  // Cancels a queued or running study; waits (at most `wait`) for a running one to store what it
  // computed. nullopt when there is no such study; else its row afterwards.
  std::optional<store::StudyRow> cancel(std::int64_t id, std::chrono::milliseconds wait);

  store::StudiesStore& store() { return store_; }
  int workers() const { return static_cast<int>(threads_.size()); }
  const StudyWorkerOptions& options() const { return options_; }

 private:
  void work();

  StudyWorkerOptions options_;
  store::StudiesStore store_;
  store::ResultCache& cache_;
  std::function<void(const std::string&)> log_;
  std::mutex mutex_;
  std::condition_variable queued_cv_, finished_cv_;
  std::deque<std::int64_t> queue_;
  std::map<std::int64_t, std::shared_ptr<std::atomic<bool>>> running_;  // id -> its cancel flag
  std::atomic<bool> stopping_{false};
  std::vector<std::thread> threads_;
};

}  // namespace bikestab::server
