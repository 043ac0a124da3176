#include "server/study_workers.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/input.h"
#include "server/problem.h"
#include "studies/job.h"

namespace bikestab::server {

namespace {

using nlohmann::json;

int default_workers() {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / 2);
}

}  // namespace

StudyWorkers::StudyWorkers(const std::string& db_path, store::ResultCache& cache, StudyWorkerOptions options,
                           std::function<void(const std::string&)> log)
    : options_(options), store_(db_path, options.retention), cache_(cache), log_(std::move(log)) {
  store_.on_evict([this](std::int64_t id, const std::string& limit) {
    log_(json{{"event", "study-evicted"}, {"id", id}, {"limit", limit}}.dump());
  });
  // A previous process stopped (or died) while these ran: they go first, oldest first.
  const std::int64_t resumed = store_.requeue_running();
  for (const std::int64_t id : store_.ids_with_status("queued")) queue_.push_back(id);
  if (resumed > 0 || !queue_.empty())
    log_(json{{"event", "studies-queued"}, {"resumed", resumed}, {"queued", queue_.size()}}.dump());
  const int n = options_.workers >= 0 ? options_.workers : default_workers();
  for (int i = 0; i < n; ++i) threads_.emplace_back([this] { work(); });
}

StudyWorkers::~StudyWorkers() {
  stopping_ = true;
  queued_cv_.notify_all();
  for (auto& t : threads_) t.join();
}

std::int64_t StudyWorkers::submit(const studies::StudySpec& spec) {
  std::lock_guard lock(mutex_);
  if (queue_.size() >= static_cast<std::size_t>(options_.max_queued))
    throw ProblemError({429,
                        "too-many-studies",
                        "Too many queued studies",
                        std::to_string(queue_.size()) + " studies are waiting, the limit is " +
                            std::to_string(options_.max_queued) +
                            "; retry when one has started, or cancel one (DELETE /api/v1/studies/{id})",
                        {}});
  std::int64_t id = 0;
  try {
    id = store_.create(studies::kind_name(spec.kind), spec.name, studies::spec_to_json(spec).dump(),
                       spec.total_evaluations());
  } catch (const store::StorageFull& e) {
    throw ProblemError({507, "storage-full", "Storage full", e.what(), {}});
  }
  queue_.push_back(id);
  queued_cv_.notify_one();
  return id;
}

std::optional<store::StudyRow> StudyWorkers::cancel(std::int64_t id, std::chrono::milliseconds wait) {
  std::unique_lock lock(mutex_);
  if (auto it = std::find(queue_.begin(), queue_.end(), id); it != queue_.end()) queue_.erase(it);
  store_.cancel(id);
  if (auto it = running_.find(id); it != running_.end()) {
    it->second->store(true);
    finished_cv_.wait_for(lock, wait, [&] { return running_.count(id) == 0; });
  }
  lock.unlock();
  return store_.get(id);
}

void StudyWorkers::work() {
  for (;;) {
    std::int64_t id = 0;
    auto cancelled = std::make_shared<std::atomic<bool>>(false);
    {
      std::unique_lock lock(mutex_);
      queued_cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      id = queue_.front();
      queue_.pop_front();
      running_[id] = cancelled;
    }
    studies::JobOptions o;
    o.studies = &store_;
    o.cache = &cache_;
    o.cancelled = [&] { return cancelled->load(std::memory_order_relaxed); };
    o.interrupted = [this] { return stopping_.load(std::memory_order_relaxed); };
    try {
      const studies::JobReport r = studies::run_stored_study(id, o);
      if (r.outcome == studies::JobOutcome::failed)
        log_(json_text(json{{"event", "study-failed"}, {"id", id}, {"error", r.error}}));
    } catch (const std::exception& e) {
      // The database itself failed: the study stays as it is (a restart resumes it).
      log_(json_text(json{{"event", "study-error"}, {"id", id}, {"error", e.what()}}));
    }
    {
      std::lock_guard lock(mutex_);
      running_.erase(id);
    }
    finished_cv_.notify_all();
  }
}

}  // namespace bikestab::server
