// A stored study run as a job, by a worker of the server or by `bikestab study run`:
//
//   queued -> running -> succeeded | failed | cancelled      (store/studies_store.h)
//
// Progress (evaluations made, best so far, cache hits) is written at most every
// `persist_every`, and what the cache policy keeps (core/pipeline.h) goes to the result cache
// in batches, so the database costs little of the throughput.
//
// Resume: a study interrupted by a crash (kill -9) or a stop is queued again and replayed
// from its spec and seed. The run is a function of its spec: the replay computes (or, for what
// is cached, reads) the same evaluations to the same bits, continues where the first attempt
// stopped, and ends with the result of an uninterrupted run. The progress is not written while the replay is behind the
// progress already stored, so it never goes backwards.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>

#include "store/result_cache.h"
#include "store/studies_store.h"
#include "studies/runner.h"

namespace bikestab::studies {

struct JobOptions {
  store::StudiesStore* studies = nullptr;  // required
  store::ResultCache* cache = nullptr;     // required
  // The user cancelled (DELETE, Ctrl-C): the study ends cancelled and keeps what it computed.
  std::function<bool()> cancelled;
  // The process is stopping: the study goes back to the queue, to resume on the next start.
  std::function<bool()> interrupted;
  std::function<void(const Progress&)> on_progress;  // e.g. the CLI's progress bar
  std::chrono::milliseconds persist_every{250};
};

enum class JobOutcome { succeeded, failed, cancelled, requeued, not_queued };

struct JobReport {
  JobOutcome outcome = JobOutcome::not_queued;
  std::string error;  // failed: why
};

// Runs study `id` if it is queued. Database errors while storing the outcome are thrown.
JobReport run_stored_study(std::int64_t id, const JobOptions& options);

// The status document of a study (`bikestab study show`; the API adds its links in place of
// "has_result"); `with_spec` adds the stored spec.
nlohmann::json study_status_json(const store::StudyRow& row, bool with_spec);

}  // namespace bikestab::studies
