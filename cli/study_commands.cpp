// bikestab study run | list | show | delete: studies (docs/STUDIES.md) from the command line, stored in
// the same SQLite database as the server's (--db, default ./var/bikestab.db), so `study list`
// shows the server's studies too and a repeated study is answered from the shared cache.
//
// `study run` runs in the foreground: a progress bar on stderr when it is a terminal, a plain
// line per tenth of the evaluations otherwise; Ctrl-C cancels (the study keeps what it computed).
//
// Sharded (docs/STUDIES.md, "Sharding"): `study run SPEC --shard K/N --db SHARD.db` computes
// shard K of N into its own file (resuming it when the file already holds part of it), `--shards N`
// takes K from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX; `study status SHARD.db...` shows each
// shard's progress and the whole; `study merge OUT.db SHARD.db...` stores the merged study in OUT.db.
// A shard file that cannot be used (another spec, a duplicate, a missing or incomplete shard) is
// refused by name: exit status 4.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/command.h"
#include "server/server.h"
#include "studies/job.h"
#include "studies/shard.h"

namespace bikestab::cli {
namespace {

using nlohmann::json;

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_sigint(int) {
  g_interrupted = 1;
}

// The spec file as JSON; its errors, the spec's own too, on fields prefixed with "<file>: ".
json read_spec_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw UsageError("cannot read '" + path + "'");
  FieldErrors errors;
  auto doc = read_json_file(path, errors);
  errors.throw_if_any();
  return std::move(*doc);
}

studies::StudySpec parse_spec_file(const std::string& path, std::size_t max_grid_points = studies::kMaxGridPoints) {
  const json doc = read_spec_file(path);
  try {
    return studies::parse_study_spec(doc, max_grid_points);
  } catch (const ValidationError& e) {
    FieldErrors errors;
    errors.add(e, path + ": ");
    errors.throw_if_any();
    throw;
  }
}

std::string number(const json& x, const char* format = "%.4f") {
  return x.is_number() ? fmt(format, x.get<double>()) : std::string("-");
}

std::string intervals_text(const json& intervals) {
  if (intervals.empty()) return "never self-stable";
  std::string out = "self-stable ";
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    const json& iv = intervals[i];
    if (i > 0) out += " and ";
    out +=
        iv[1].is_null() ? "above " + number(iv[0]) + " m/s" : "from " + number(iv[0]) + " to " + number(iv[1]) + " m/s";
  }
  return out;
}

std::string values_text(const json& values) {
  std::string out;
  for (const auto& [name, v] : values.items()) out += (out.empty() ? "" : ", ") + name + " = " + number(v, "%.6g");
  return out;
}

// The result in words.
void print_result(const json& status, const json& r, std::ostream& out) {
  out << "study " << status.at("id") << " (" << r.at("kind").get<std::string>() << ") "
      << status.at("status").get<std::string>() << ": " << r.at("stop").at("message").get<std::string>() << "\n";
  const json& st = r.at("statistics");
  out << "  " << r.at("evaluations")
      << (r.at("kind") == "optimise" ? " evaluations and the base design: " : " evaluations: ") << st.at("cache_hits")
      << " from the cache, " << st.at("cache_misses") << " computed, " << st.at("not_computed") << " not realisable\n";
  if (r.at("kind") == "optimise") {
    const json& obj = r.at("objective");
    const json& range = obj.at("speed_range");
    out << "  objective " << obj.at("name").get<std::string>() << " (" << obj.at("sense").get<std::string>() << ") on ["
        << number(range[0], "%g") << ", " << number(range[1], "%g") << "] m/s, algorithm "
        << r.at("algorithm").at("name").get<std::string>() << ", seed " << r.at("algorithm").at("seed") << "\n";
    for (const char* which : {"base", "best"}) {
      const json& d = r.at(which);
      if (d.is_null()) continue;
      out << "  " << which << ": ";
      if (!d.at("realisable").get<bool>()) {
        out << "not realisable\n";
        continue;
      }
      out << d.at("band").at("description").get<std::string>() << "; " << obj.at("name").get<std::string>() << " "
          << number(d.at("objective")) << " m/s" << (d.at("feasible").get<bool>() ? "" : " (violates the constraints)");
      if (!d.at("evaluation").is_null()) out << " (evaluation " << d.at("evaluation") << ")";
      out << "\n";
    }
    out << "  improvement: "
        << (r.at("improvement").is_number() ? fmt("%+.4f", r["improvement"].get<double>()) + " m/s" : "-") << "\n";
    if (!r.at("best").is_null()) {
      // The variables, and the bounds they sit on: the limits a designer may want to move.
      std::string text;
      const json& bounds = r.at("spec").at("optimise").at("variables");
      for (const auto& [name, v] : r["best"].at("variables").items()) {
        text += (text.empty() ? "" : ", ") + name + " = " + number(v, "%.6g");
        if (v == bounds.at(name).at("min")) text += " (min)";
        if (v == bounds.at(name).at("max")) text += " (max)";
      }
      out << "  best design: " << text << "\n";
    }
  } else if (r.at("kind") == "sample") {
    const json& sm = r.at("summary");
    out << "  " << sm.at("designs") << " designs (" << r.at("sampling").at("method").get<std::string>() << ", seed "
        << r.at("sampling").at("seed") << "): " << sm.at("not_realisable") << " not realisable, "
        << sm.at("self_stable") << " self-stable somewhere in the speed range ("
        << number(sm.at("fraction_self_stable"), "%.3f") << ")\n";
    for (const auto& [name, d] : sm.at("objectives").items())
      out << "  " << name << ": " << d.at("count") << " designs, mean " << number(d.at("mean")) << ", std "
          << number(d.at("std")) << ", min " << number(d.at("min")) << ", median "
          << number(d.at("quantiles").at("0.5")) << ", max " << number(d.at("max")) << " m/s\n";
    for (const json& b : r.at("best"))
      out << "  best design " << b.at("design") << ": " << values_text(b.at("values")) << " ("
          << intervals_text(b.at("stable_intervals")) << ")\n";
  } else if (r.at("kind") == "multistart") {
    const json& obj = r.at("objective");
    out << "  " << r.at("starts").at("done") << " runs of " << r.at("algorithm").at("name").get<std::string>()
        << " from " << r.at("starts").at("sampling").get<std::string>() << " starts, objective "
        << obj.at("name").get<std::string>() << " (" << obj.at("sense").get<std::string>() << ")\n";
    const json& b = r.at("best");
    if (!b.is_null() && b.at("realisable").get<bool>())
      out << "  best: run " << b.at("run") << ", " << obj.at("name").get<std::string>() << " "
          << number(b.at("objective")) << " m/s" << (b.at("feasible").get<bool>() ? "" : " (violates the constraints)")
          << ", " << b.at("band").at("description").get<std::string>() << "\n  best design: "
          << values_text(b.at("variables")) << "\n";
  } else {
    std::size_t unrealisable = 0, never = 0;
    for (const json& p : r.at("points")) {
      if (!p.at("realisable").get<bool>()) {
        ++unrealisable;
      } else if (p.at("stable_range").get<double>() == 0) {
        ++never;
      }
    }
    std::string axes;
    for (const json& a : r.at("axes"))
      axes += (axes.empty() ? "" : " x ") + a.at("parameter").get<std::string>() + " (" +
              std::to_string(a.at("values").size()) + ")";
    out << "  " << r.at("points").size() << " grid points over " << axes << ": " << unrealisable << " not realisable, "
        << never << " without a self-stable speed in the speed range\n";
    if (!r.at("best").is_null()) {
      const json& b = r["best"];
      out << "  longest stable range: " << number(b.at("stable_range")) << " m/s at " << values_text(b.at("values"))
          << " (" << intervals_text(b.at("stable_intervals")) << ")\n";
    }
  }
}

// Progress on stderr: a redrawn bar on a terminal, a line per tenth otherwise.
class ProgressView {
 public:
  explicit ProgressView(std::string noun = "evaluations") : tty_(::isatty(2) != 0), noun_(std::move(noun)) {}
  void update(const studies::Progress& p) {
    if (tty_) {
      const auto now = std::chrono::steady_clock::now();
      if (p.done < p.total && now - last_ < std::chrono::milliseconds(100)) return;
      last_ = now;
      constexpr int kWidth = 30;
      const int filled = p.total > 0 ? static_cast<int>(static_cast<long>(kWidth) * p.done / p.total) : kWidth;
      std::fprintf(stderr, "\r[%s%s] %3d%% %d/%d %s, %lld from the cache%s", std::string(filled, '#').c_str(),
                   std::string(kWidth - filled, '.').c_str(), p.total > 0 ? 100 * p.done / p.total : 100, p.done,
                   p.total, noun_.c_str(), static_cast<long long>(p.cache.hits), best_text(p).c_str());
      drawn_ = true;
    } else {
      const int tenth = p.total > 0 ? 10 * p.done / p.total : 10;
      if (tenth <= last_tenth_) return;
      last_tenth_ = tenth;
      std::fprintf(stderr, "progress %d/%d %s (%d%%), %lld from the cache%s\n", p.done, p.total, noun_.c_str(),
                   10 * tenth, static_cast<long long>(p.cache.hits), best_text(p).c_str());
    }
  }
  void finish() {
    if (drawn_) std::fputc('\n', stderr);
  }

 private:
  static std::string best_text(const studies::Progress& p) {
    const json b = p.best();
    if (b.is_object() && b.contains("objective") && b["objective"].is_number())
      return ", best " + fmt("%.4f", b["objective"].get<double>());
    if (b.is_object() && b.contains("stable_range"))
      return ", best " + fmt("%.4f", b["stable_range"].get<double>()) + " m/s";
    return "";
  }
  bool tty_;
  std::string noun_;
  bool drawn_ = false;
  int last_tenth_ = 0;
  std::chrono::steady_clock::time_point last_{};
};

struct StudyOptions {
  std::string spec;  // run: SPEC.json
  std::string id;    // show: ID
  std::string db = server::Options{}.db_path;
  OutputFlags out;
  std::string shard;               // run: --shard K/N
  std::int64_t shards = 0;         // run: --shards N (K from the environment)
  std::string merged;              // merge: OUT.db
  std::vector<std::string> files;  // merge, status: SHARD.db...
};

// Refused shard files (exit 4): each problem on its line, naming its file.
int refused(const std::string& command, const studies::ShardError& e) {
  std::string text = e.what();
  std::string indented = "  ";
  for (const char c : text) indented += c == '\n' ? std::string("\n  ") : std::string(1, c);
  std::fprintf(stderr, "bikestab study %s: refused:\n%s\n", command.c_str(), indented.c_str());
  return 4;
}

std::int64_t non_negative(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  long long v = -1;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || v < 0)
    throw UsageError(what + " must be a non-negative integer, got '" + text + "'");
  return v;
}

// --shard K/N, or --shards N with K from the scheduler's environment.
studies::ShardId shard_of(const StudyOptions& a) {
  if (!a.shard.empty()) {
    const std::size_t slash = a.shard.find('/');
    if (slash == std::string::npos) throw UsageError("--shard must be K/N (0 <= K < N), got '" + a.shard + "'");
    const studies::ShardId id{non_negative(a.shard.substr(0, slash), "--shard's K"),
                              non_negative(a.shard.substr(slash + 1), "--shard's N")};
    if (id.count < 1 || id.index >= id.count) throw UsageError("--shard K/N needs 0 <= K < N, got '" + a.shard + "'");
    return id;
  }
  std::optional<std::int64_t> k;
  std::string from;
  for (const char* var : {"SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"}) {
    const char* v = std::getenv(var);
    if (v == nullptr || *v == '\0') continue;
    const std::int64_t x = non_negative(v, var);
    if (k && *k != x) throw UsageError("--shards: " + from + " and " + var + " disagree on the shard's index");
    k = x;
    from = var;
  }
  if (!k)
    throw UsageError(
        "--shards N takes the shard's index K from SLURM_ARRAY_TASK_ID (sbatch --array=0-(N-1)) or "
        "JOB_COMPLETION_INDEX (a Kubernetes Indexed Job); neither is set: give --shard K/N");
  if (*k >= a.shards)
    throw UsageError(from + " = " + std::to_string(*k) + " is not a shard of --shards " + std::to_string(a.shards) +
                     " (0 <= K < N)");
  return {*k, a.shards};
}

json shard_json(const std::string& path, const store::ShardHeader& h, std::int64_t done) {
  const std::int64_t total = h.items;
  return {{"file", path},
          {"shard", h.shard},
          {"shards", h.shards},
          {"spec_hash", h.spec_hash},
          {"items", {h.first, h.end}},  // its blocks lie in [first, end)
          {"blocks", h.blocks},
          {"format", h.format},
          {"progress",
           {{"done", done},
            {"total", total},
            {"fraction", total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0}}},
          {"complete", done == total},
          {"statistics",
           {{"cache_hits", h.cache_hits}, {"cache_misses", h.cache_misses}, {"not_computed", h.not_computed}}},
          {"updated", h.updated}};
}

// What a shard's items are, from its spec's kind.
std::string items_noun(const std::string& spec) {
  const json j = json::parse(spec, nullptr, false);
  const std::string kind = j.is_object() && j.contains("kind") && j["kind"].is_string() ? j["kind"].get<std::string>() : "";
  return kind == "sample" ? "designs" : kind == "multistart" ? "runs" : "grid points";
}

std::string shard_line(const std::string& path, const store::ShardHeader& h, std::int64_t done) {
  const std::int64_t total = h.items;
  const std::string span = "[" + std::to_string(h.first) + ", " + std::to_string(h.end) + ")";
  return "shard " + std::to_string(h.shard) + "/" + std::to_string(h.shards) + " of spec " + h.spec_hash + ": " +
         items_noun(h.spec) +
         (h.blocks > 1 && h.shards > 1
              ? " in " + std::to_string(h.blocks) + " blocks (1 in " + std::to_string(h.shards) + ") of " + span
              : " " + span) +
         ", " + std::to_string(done) +
         "/" + std::to_string(total) +
         (done == total ? " (complete)"
                        : " (" + fmt("%.0f", 100.0 * static_cast<double>(done) / static_cast<double>(total)) + "%)") +
         ", " + std::to_string(h.not_computed) + " not realisable, file " + path;
}

int study_run_shard(const StudyOptions& a) {
  const studies::ShardId id = shard_of(a);
  const studies::StudySpec spec = parse_spec_file(a.spec, studies::kMaxShardedGridPoints);  // exit 3
  try {
    studies::check_shardable(spec, id);
  } catch (const ValidationError& e) {
    FieldErrors errors;
    errors.add(e, a.spec + ": ");
    errors.throw_if_any();
    throw;
  }
  if (a.db == server::Options{}.db_path)
    throw UsageError("a shard is written to its own file: give --db SHARD.db (not the server's " + a.db + ")");
  if (const auto dir = std::filesystem::path(a.db).parent_path(); !dir.empty())
    std::filesystem::create_directories(dir);
  store::ResultCache cache(a.db);
  store::ShardFile file(a.db);
  ProgressView view;
  studies::ShardRunOptions o;
  o.cache = &cache;
  o.cancelled = [] { return g_interrupted != 0; };
  o.on_progress = [&](const studies::Progress& p) { view.update(p); };
  std::signal(SIGINT, on_sigint);
  std::signal(SIGTERM, on_sigint);
  studies::ShardRunReport r;
  try {
    r = studies::run_shard(spec, id, file, o);
  } catch (const studies::ShardError& e) {
    return refused("run", e);
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  view.finish();
  cache.flush();
  if (a.out.json) {
    json j = shard_json(a.db, r.header, r.done);
    j["resumed_at"] = r.resumed_at;
    print_json(j);
  } else {
    std::cout << shard_line(a.db, r.header, r.done)
              << (r.resumed_at > 0 ? ", resumed after " + std::to_string(r.resumed_at) : std::string()) << "\n";
  }
  return r.complete ? 0 : 130;
}

int study_merge(const StudyOptions& a) {
  for (const auto& f : a.files)
    if (std::filesystem::absolute(f) == std::filesystem::absolute(a.merged))
      throw UsageError("OUT.db " + a.merged + " is also given as a shard");
  studies::MergeReport m;
  try {
    m = studies::merge_shards(a.files, a.merged);
  } catch (const studies::ShardError& e) {
    return refused("merge", e);
  }
  store::StudiesStore out(a.merged);
  const auto row = out.get(m.study);
  const json status = studies::study_status_json(*row, false);
  if (a.out.json) {
    print_json(status);
    return 0;
  }
  // From the row, not the result (which holds every point and can be hundreds of megabytes).
  const std::string kind = status.at("kind").get<std::string>();
  const char* noun = kind == "multistart" ? " runs, " : kind == "sample" ? " designs, " : " grid points, ";
  std::cout << "merged " << m.shards << " shards into study " << m.study << " of " << a.merged << ": " << m.points
            << noun << m.not_computed << " not realisable (`bikestab study show " << m.study << " --db " << a.merged
            << "` prints the result)\n";
  const json& b = status.at("best");
  if (!b.is_null() && kind == "multistart") {
    std::cout << "  best: run " << b.at("run") << ", objective " << number(b.at("objective")) << " at "
              << values_text(b.at("variables")) << "\n";
  } else if (!b.is_null()) {
    std::cout << "  " << (kind == "sample" ? "best design" : "longest stable range") << ": "
              << number(b.at("stable_range")) << " m/s at " << values_text(b.at("values")) << " ("
              << intervals_text(b.at("stable_intervals")) << ")\n";
  }
  return 0;
}

int study_status(const StudyOptions& a) {
  std::vector<std::string> problems;
  json list = json::array();
  std::int64_t done = 0, total = 0;
  std::optional<std::int64_t> shards;
  std::string noun = "grid points";
  for (const auto& f : a.files) {
    try {
      const studies::ShardStatus s = studies::shard_status(f);
      noun = items_noun(s.header.spec);
      list.push_back(shard_json(f, s.header, s.done));
      if (!a.out.json) std::cout << shard_line(f, s.header, s.done) << "\n";
      done += s.done;
      total += s.header.items;
      shards = s.header.shards;
    } catch (const studies::ShardError& e) {
      problems.emplace_back(e.what());
    }
  }
  if (a.out.json) {
    print_json(json{{"shards", list}, {"progress", {{"done", done}, {"total", total}}}, {"errors", problems}});
  } else {
    std::cout << "overall: " << done << "/" << total << " " << noun << " in " << list.size() << " of "
              << (shards ? std::to_string(*shards) : std::string("?")) << " shards\n";
    for (const auto& p : problems) std::cerr << "bikestab study status: " << p << "\n";
  }
  return problems.empty() ? 0 : 4;
}

int study_run(const StudyOptions& a) {
  if (!a.shard.empty() || a.shards > 0) return study_run_shard(a);
  const studies::StudySpec spec = parse_spec_file(a.spec);  // ValidationError: exit 3
  const std::string& path = a.db;
  if (const auto dir = std::filesystem::path(path).parent_path(); !dir.empty())
    std::filesystem::create_directories(dir);
  store::ResultCache cache(path);
  store::StudiesStore db(path);
  const std::int64_t id =
      db.create(studies::kind_name(spec.kind), spec.name, studies::spec_to_json(spec).dump(), spec.total_evaluations());
  const std::string noun = spec.kind == studies::Kind::multistart ? "runs"
                           : spec.kind == studies::Kind::sample   ? "designs"
                                                                  : "evaluations";
  std::fprintf(stderr, "study %lld: %s, %d %s at most, database %s\n", static_cast<long long>(id),
               studies::kind_name(spec.kind).c_str(), spec.total_evaluations(), noun.c_str(), path.c_str());

  ProgressView view(noun);
  studies::JobOptions o;
  o.studies = &db;
  o.cache = &cache;
  o.cancelled = [] { return g_interrupted != 0; };
  o.on_progress = [&](const studies::Progress& p) { view.update(p); };
  std::signal(SIGINT, on_sigint);
  const studies::JobReport report = studies::run_stored_study(id, o);
  std::signal(SIGINT, SIG_DFL);
  view.finish();
  cache.flush();

  const auto row = db.get(id);
  const json status = studies::study_status_json(*row, false);
  const auto result = db.result(id);
  if (a.out.json) {
    print_json(result ? json::parse(*result) : status);
  } else if (result) {
    print_result(status, json::parse(*result), std::cout);
  } else {
    std::cout << "study " << id << " " << row->status << (row->error ? ": " + terminal_text(*row->error) : "") << "\n";
  }
  if (report.outcome == studies::JobOutcome::failed) return 1;
  return report.outcome == studies::JobOutcome::cancelled ? 130 : 0;
}

int study_list(const StudyOptions& a) {
  store::StudiesStore db(a.db);
  const auto rows = db.list(1000);
  if (a.out.json) {
    json list = json::array();
    for (const auto& r : rows) list.push_back(studies::study_status_json(r, false));
    print_json(list);
    return 0;
  }
  if (a.out.csv) {
    std::printf("id,kind,status,done,total,best,created,name\n");
  } else {
    std::printf("%6s  %-8s  %-9s  %-17s  %-10s  %-24s  %s\n", "ID", "KIND", "STATUS", "PROGRESS", "BEST", "CREATED",
                "NAME");
  }
  for (const auto& r : rows) {
    std::string best = a.out.csv ? "" : "-";
    if (r.best) {
      const json b = json::parse(*r.best);
      if (b.contains("objective") && b["objective"].is_number()) best = fmt("%.4f", b["objective"].get<double>());
      if (b.contains("stable_range")) best = fmt("%.4f", b["stable_range"].get<double>());
    }
    if (a.out.csv) {
      std::printf("%lld,%s,%s,%lld,%lld,%s,%s,%s\n", static_cast<long long>(r.id), csv_cell(r.kind).c_str(),
                  csv_cell(r.status).c_str(), static_cast<long long>(r.done), static_cast<long long>(r.total),
                  best.c_str(), csv_cell(r.created).c_str(), csv_cell(r.name).c_str());
      continue;
    }
    const std::string progress = std::to_string(r.done) + "/" + std::to_string(r.total);
    std::printf("%6lld  %-8s  %-9s  %-17s  %-10s  %-24s  %s\n", static_cast<long long>(r.id), r.kind.c_str(),
                r.status.c_str(), progress.c_str(), best.c_str(), r.created.c_str(), terminal_text(r.name).c_str());
  }
  return 0;
}

// The study ID argument, a positive integer.
std::int64_t study_id(const std::string& text) {
  std::size_t used = 0;
  long long id = 0;
  try {
    id = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || id < 1)
    throw UsageError("study ID must be a positive integer, got '" + text + "'");
  return id;
}

store::StudyRow row_or_usage_error(store::StudiesStore& db, std::int64_t id, const std::string& path) {
  auto row = db.get(id);
  if (!row) throw UsageError("no study " + std::to_string(id) + " in " + path + " (`bikestab study list` lists them)");
  return *row;
}

int study_show(const StudyOptions& a) {
  const std::int64_t id = study_id(a.id);
  store::StudiesStore db(a.db);
  const auto row = row_or_usage_error(db, id, a.db);
  json status = studies::study_status_json(row, true);
  const auto result = db.result(id);
  if (a.out.json) {
    if (result) status["result"] = json::parse(*result);
    print_json(status);
    return 0;
  }
  if (result) {
    print_result(status, json::parse(*result), std::cout);
    return 0;
  }
  std::cout << "study " << id << " (" << row.kind << ") " << row.status << ": " << row.done << " of " << row.total
            << " evaluations, " << row.cache_hits << " from the cache"
            << (row.error ? "; error: " + terminal_text(*row.error) : std::string()) << "\n";
  if (row.best) std::cout << "  best so far: " << terminal_text(*row.best) << "\n";
  return 0;
}

// Deletes an ended study and its result, as DELETE /api/v1/studies/{id} does; a study still
// queued or running is left to whoever runs it.
int study_delete(const StudyOptions& a) {
  const std::int64_t id = study_id(a.id);
  store::StudiesStore db(a.db);
  const auto row = row_or_usage_error(db, id, a.db);
  if (!db.remove(id))
    throw UsageError("study " + std::to_string(id) + " is " + row.status +
                     ": only an ended study can be deleted (cancel it first: DELETE /api/v1/studies/" +
                     std::to_string(id) + ", or Ctrl-C its `bikestab study run`)");
  std::cout << "study " << id << " deleted\n";
  return 0;
}

void add_study_commands(CLI::App& app) {
  CLI::App* study = app.add_subcommand("study", "design studies (sweeps, optimisations; docs/STUDIES.md)");
  study->require_subcommand(1);
  auto o = std::make_shared<StudyOptions>();
  CLI::App* run =
      add_command(*study, "run", "run a study in the foreground (Ctrl-C cancels it)", [o] { return study_run(*o); });
  run->add_option("SPEC", o->spec, "the study spec, a JSON file (docs/STUDIES.md)")->required()->type_name("SPEC.json");
  add_db_flag(*run, o->db);
  add_output_flags(*run, o->out, false);
  auto* shard = run->add_option("--shard", o->shard,
                                "compute shard K of N (0 <= K < N) of a sweep into its own --db file, or resume it "
                                "(docs/STUDIES.md, Sharding)")
                    ->type_name("K/N");
  run->add_option("--shards", o->shards,
                  "compute one of N shards, K from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX (Slurm array, "
                  "Kubernetes Indexed Job)")
      ->type_name("N")
      ->check(CLI::PositiveNumber)
      ->excludes(shard);

  CLI::App* merge = add_command(*study, "merge", "merge the shard files of a sharded study into one study of OUT.db",
                                [o] { return study_merge(*o); });
  merge->add_option("OUT", o->merged, "the database that receives the merged study (a server's too)")
      ->required()
      ->type_name("OUT.db");
  merge->add_option("SHARDS", o->files, "every shard file of the study, each once")->required()->type_name("SHARD.db");
  add_output_flags(*merge, o->out, false);

  CLI::App* status =
      add_command(*study, "status", "the progress of shard files, each and in all", [o] { return study_status(*o); });
  status->add_option("SHARDS", o->files, "shard files")->required()->type_name("SHARD.db");
  add_output_flags(*status, o->out, false);

  CLI::App* list =
      add_command(*study, "list", "the studies in the database, newest first", [o] { return study_list(*o); });
  add_db_flag(*list, o->db);
  add_output_flags(*list, o->out, true);

  CLI::App* show = add_command(*study, "show", "one study: its status, and its result when it has one",
                               [o] { return study_show(*o); });
  show->add_option("ID", o->id, "the study's id (`bikestab study list`)")->required();
  add_db_flag(*show, o->db);
  add_output_flags(*show, o->out, false);

  CLI::App* del =
      add_command(*study, "delete", "delete an ended study and its result", [o] { return study_delete(*o); });
  del->add_option("ID", o->id, "the study's id (`bikestab study list`)")->required();
  add_db_flag(*del, o->db);
}

}  // namespace

BIKESTAB_COMMANDS(add_study_commands);

}  // namespace bikestab::cli
