#include "server/studies_routes.h"

#include <charconv>

#include "core/input.h"
#include "server/problem.h"
#include "server/study_workers.h"
#include "studies/job.h"

namespace bikestab::server {

namespace {

using nlohmann::json;

// How long DELETE waits for a running study to stop and store what it computed (cancellation
// is polled before every evaluation, which takes microseconds to milliseconds).
constexpr std::chrono::milliseconds kCancelWait{1000};
constexpr std::int64_t kListLimit = 1000;

// A study's status with the API's links to itself and its result (the studies layer knows no URLs).
json status_json(const store::StudyRow& row, bool with_spec) {
  json out = studies::study_status_json(row, with_spec);
  const std::string self = "/api/v1/studies/" + std::to_string(row.id);
  out["links"] = {{"self", self}, {"result", row.has_result ? json(self + "/result") : json(nullptr)}};
  out.erase("has_result");
  return out;
}

StudyWorkers& workers(ApiContext& ctx) {
  if (!ctx.studies) throw ProblemError(status_problem(503, "this server runs no study workers"));
  return *ctx.studies;
}

std::int64_t study_id(const ApiRequest& rq) {
  const std::string& text = rq.params.at(0);
  std::int64_t id = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), id);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || id < 1)
    throw ProblemError(status_problem(404, "no study with id '" + text + "' (ids are positive integers)"));
  return id;
}

store::StudyRow row_or_404(StudyWorkers& w, std::int64_t id) {
  auto row = w.store().get(id);
  if (!row)
    throw ProblemError(
        status_problem(404, "no study with id " + std::to_string(id) + "; GET /api/v1/studies lists them"));
  return *row;
}

ApiReply json_reply(int status, const json& body) {
  return {status, body.dump(), "application/json", {}, {}};
}

ApiReply post_study(const ApiRequest& rq, ApiContext& ctx) {
  StudyWorkers& w = workers(ctx);
  const studies::StudySpec spec = studies::parse_study_spec(parse_json_text(rq.body, limits::kMaxJsonDepth));
  const std::int64_t id = w.submit(spec);
  ApiReply reply = json_reply(202, status_json(row_or_404(w, id), false));
  reply.headers.emplace_back("Location", "/api/v1/studies/" + std::to_string(id));
  return reply;
}

ApiReply get_studies(const ApiRequest&, ApiContext& ctx) {
  json list = json::array();
  for (const auto& row : workers(ctx).store().list(kListLimit)) list.push_back(status_json(row, false));
  return json_reply(200, list);
}

ApiReply get_study(const ApiRequest& rq, ApiContext& ctx) {
  return json_reply(200, status_json(row_or_404(workers(ctx), study_id(rq)), true));
}

ApiReply get_study_result(const ApiRequest& rq, ApiContext& ctx) {
  StudyWorkers& w = workers(ctx);
  const std::int64_t id = study_id(rq);
  const store::StudyRow row = row_or_404(w, id);
  if (auto result = w.store().result(id)) return {200, std::move(*result), "application/json", {}, {}};
  std::string detail = "study " + std::to_string(id) + " is " + row.status;
  if (row.status == "queued" || row.status == "running")
    detail += " (" + std::to_string(row.done) + " of " + std::to_string(row.total) +
              " evaluations); its result is stored when it ends";
  else
    detail += " and has no result" + (row.error ? ": " + *row.error : std::string());
  throw ProblemError({409, "result-not-ready", "Result not ready", detail, {}});
}

// A queued or running study is cancelled (and kept, with what it computed); an ended one is
// deleted with its result.
ApiReply delete_study(const ApiRequest& rq, ApiContext& ctx) {
  StudyWorkers& w = workers(ctx);
  const std::int64_t id = study_id(rq);
  const store::StudyRow row = row_or_404(w, id);
  if (row.status == "queued" || row.status == "running") {
    const auto after = w.cancel(id, kCancelWait);
    if (!after) return json_reply(200, json{{"id", id}, {"deleted", true}});  // deleted meanwhile
    // 200 once cancelled (or ended on its own meanwhile); 202 while its worker is still stopping.
    return json_reply(after->status == "queued" || after->status == "running" ? 202 : 200, status_json(*after, false));
  }
  if (w.store().remove(id)) return json_reply(200, json{{"id", id}, {"deleted", true}});
  // Cancelled, and its worker is still storing what it computed.
  return json_reply(202, status_json(row_or_404(w, id), false));
}

constexpr Route kStudyRoutes[] = {
    {"POST", "/api/v1/studies", post_study},
    {"GET", "/api/v1/studies", get_studies},
    {"GET", "/api/v1/studies/{id}", get_study},
    {"DELETE", "/api/v1/studies/{id}", delete_study},
    {"GET", "/api/v1/studies/{id}/result", get_study_result},
};

}  // namespace

std::span<const Route> study_routes() {
  return kStudyRoutes;
}

}  // namespace bikestab::server
