#include "studies/job.h"

#include <stdexcept>

namespace bikestab::studies {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

json optional_text(const std::optional<std::string>& s) {
  return s ? json(*s) : json(nullptr);
}

}  // namespace

JobReport run_stored_study(std::int64_t id, const JobOptions& options) {
  if (!options.studies || !options.cache) throw std::invalid_argument("JobOptions: studies and cache are required");
  store::StudiesStore& db = *options.studies;
  const auto row = db.get(id);
  if (!row || !db.start(id)) return {JobOutcome::not_queued, {}};

  JobReport report;
  StudySpec spec;
  try {
    spec = parse_study_spec(json::parse(row->spec));
  } catch (const std::exception& e) {
    report = {JobOutcome::failed, std::string("the stored spec is no longer valid: ") + e.what()};
    db.finish(id, "failed", 0, "", 0, "", "", report.error);
    return report;
  }

  // Replaying what an interrupted attempt had done: no progress writes until past it.
  const std::int64_t replay_until = row->done;
  bool stopped_elsewhere = false;  // cancelled by another process (the row left `running`)
  Clock::time_point last_write = Clock::now();
  StudyOptions so;
  so.cache = options.cache;
  so.cancelled = [&] {
    return stopped_elsewhere || (options.cancelled && options.cancelled()) ||
           (options.interrupted && options.interrupted());
  };
  so.on_progress = [&](const Progress& p) {
    if (options.on_progress) options.on_progress(p);
    if (p.done <= replay_until) return;
    const Clock::time_point now = Clock::now();
    if (now - last_write < options.persist_every) return;
    last_write = now;
    db.progress(id, p.done, p.best().dump(), p.cache.hits);
    const auto current = db.get(id);
    stopped_elsewhere = !current || current->status != "running";
  };

  StudySummary summary;
  try {
    summary = run_study(spec, so);
  } catch (const std::exception& e) {
    report = {JobOutcome::failed, e.what()};
    db.finish(id, "failed", 0, "", 0, "", "", report.error);
    return report;
  }

  if (summary.reason == StopReason::cancelled && options.interrupted && options.interrupted() &&
      !(options.cancelled && options.cancelled()) && !stopped_elsewhere) {
    db.requeue(id);
    return {JobOutcome::requeued, {}};
  }
  json result = result_to_json(spec, summary);
  // The document without this run's cache statistics is a function of the spec: stored once
  // however many studies compute it (store/studies_store.h); the statistics stay in the row.
  const std::string statistics = result["statistics"].dump();
  result.erase("statistics");
  std::string best;
  if (spec.kind == Kind::optimise && summary.best) best = design_summary(spec, *summary.best).dump();
  if (spec.kind == Kind::sweep && summary.best_point) best = result["best"].dump();
  if (spec.kind == Kind::sample || spec.kind == Kind::multistart) best = row_best(spec, result);
  std::string status = "succeeded";
  if (summary.reason == StopReason::cancelled) {
    status = "cancelled";
    report.outcome = JobOutcome::cancelled;
  } else if (summary.reason == StopReason::failed) {
    status = "failed";
    report = {JobOutcome::failed, summary.message};
  } else {
    report.outcome = JobOutcome::succeeded;
  }
  db.finish(id, status, summary.evaluations, best, summary.cache.hits, result.dump(), statistics, report.error);
  return report;
}

json study_status_json(const store::StudyRow& row, bool with_spec) {
  json out = {{"id", row.id},
              {"kind", row.kind},
              {"name", row.name},
              {"status", row.status},
              {"progress",
               {{"done", row.done},
                {"total", row.total},
                {"fraction", row.total > 0 ? static_cast<double>(row.done) / static_cast<double>(row.total) : 0.0}}},
              {"best", row.best ? json::parse(*row.best) : json(nullptr)},
              {"cache_hits", row.cache_hits},
              {"attempts", row.attempts},
              {"error", optional_text(row.error)},
              {"created", row.created},
              {"started", optional_text(row.started)},
              {"finished", optional_text(row.finished)},
              {"updated", row.updated},
              {"has_result", row.has_result}};
  if (with_spec) out["spec"] = json::parse(row.spec);
  return out;
}

}  // namespace bikestab::studies
