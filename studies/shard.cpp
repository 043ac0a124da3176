#include "studies/shard.h"

#include <algorithm>
#include <cinttypes>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include <sys/mman.h>
#include <unistd.h>

#include "core/design_key.h"
#include "core/input.h"
#include "studies/sampled.h"

namespace bikestab::studies {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string shard_text(std::int64_t k, std::int64_t n) {
  return std::to_string(k) + "/" + std::to_string(n);
}

std::string describe(const store::ShardHeader& h) {
  return "shard " + shard_text(h.shard, h.shards) + " of spec " + h.spec_hash;
}

// What a study's work items are, in messages.
std::string item_noun(Kind k) {
  switch (k) {
    case Kind::sample: return "designs";
    case Kind::multistart: return "runs";
    default: return "grid points";
  }
}

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : "\n") + l;
  return out;
}

Kind kind_of_spec(const std::string& spec_text) {
  const json j = json::parse(spec_text, nullptr, false);
  if (j.is_object() && j.contains("kind") && j["kind"] == "sample") return Kind::sample;
  if (j.is_object() && j.contains("kind") && j["kind"] == "multistart") return Kind::multistart;
  return Kind::sweep;
}

// The merged document's buffer: one anonymous map of a size known beforehand, advised to be
// backed by transparent huge pages (THP in "madvise" mode, Debian's default), so that filling a
// 48 MB result touches a few dozen pages instead of 12,000 (each a page fault: a fifth of the
// merge's CPU time, docs/BENCHMARKS.md).
class DocumentBuffer {
 public:
  explicit DocumentBuffer(std::size_t capacity) : capacity_(std::max<std::size_t>(capacity, 1)) {
    void* p = ::mmap(nullptr, capacity_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    ::madvise(p, capacity_, MADV_HUGEPAGE);  // advice: without it, ordinary pages
    data_ = static_cast<char*>(p);
  }
  ~DocumentBuffer() { ::munmap(data_, capacity_); }
  DocumentBuffer(const DocumentBuffer&) = delete;
  DocumentBuffer& operator=(const DocumentBuffer&) = delete;

  void append(std::string_view s) {
    if (s.empty()) return;  // (its data() may be null)
    if (s.size() > capacity_ - size_) throw std::length_error("merge_shards: the document outgrew its bound");
    std::memcpy(data_ + size_, s.data(), s.size());
    size_ += s.size();
  }
  std::string_view view() const { return {data_, size_}; }

 private:
  char* data_ = nullptr;
  std::size_t capacity_, size_ = 0;
};

// Why a shard file of another format than kShardFormat is not used.
std::string format_problem(const store::ShardHeader& h) {
  return describe(h) + " is in shard file format " + std::to_string(h.format) +
         (h.format < kShardFormat ? " (an older bikestab's: contiguous ranges)" : std::string()) +
         "; this bikestab reads format " + std::to_string(kShardFormat) +
         " (block-cyclic): run the shard again into a new file";
}

}  // namespace

std::int64_t shard_rounds(std::int64_t items, std::int64_t shards) {
  return std::max<std::int64_t>(1, items / (shards * kShardBlockItems));
}

std::int64_t shard_items(std::int64_t items, ShardId id) {
  // floor(K P / N): K P <= P^2 <= 10^12 for P <= kMaxShardedGridPoints.
  return (id.index + 1) * items / id.count - id.index * items / id.count;
}

std::vector<ItemRange> shard_blocks(std::int64_t items, ShardId id) {
  const std::int64_t n = id.count, rounds = shard_rounds(items, n), q = items / n;
  // S(r, K) = sum over k < K of floor(r C_k / R): the items of shards 0..K-1 in rounds 0..r-1.
  // C_k is q or q + 1; a(K) of the shards below K have q + 1 (their items sum to floor(K P / N)).
  auto below = [&](std::int64_t r, std::int64_t k) {
    const std::int64_t a = k * items / n - k * q;
    return (k - a) * (r * q / rounds) + a * (r * (q + 1) / rounds);
  };
  const std::int64_t c = shard_items(items, id);
  std::vector<ItemRange> blocks;
  blocks.reserve(static_cast<std::size_t>(rounds));
  for (std::int64_t r = 0; r < rounds; ++r) {
    // Rounds 0..r-1 of every shard, then round r of the shards before K.
    const std::int64_t first = below(r, n) + below(r + 1, id.index) - below(r, id.index);
    blocks.push_back({first, first + (r + 1) * c / rounds - r * c / rounds});
  }
  return blocks;
}

std::string spec_hash(const std::string& spec_text) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, key_hash(spec_text));
  return buf;
}

void check_shardable(const StudySpec& spec, ShardId id) {
  if (spec.kind == Kind::optimise)
    throw ValidationError({{"kind", "\"" + kind_name(spec.kind) + "\"",
                            "one optimisation runs in one process; a sweep, a sample or a multistart runs in shards"}});
  const auto items = static_cast<std::int64_t>(spec.items());
  const std::string noun = item_noun(spec.kind);
  if (id.count < 1 || id.count > items)
    throw ValidationError({{"shards", std::to_string(id.count),
                            "must be in [1, " + std::to_string(items) + "], the study's " + noun}});
  if (id.index < 0 || id.index >= id.count)
    throw ValidationError(
        {{"shard", std::to_string(id.index), "must be in [0, " + std::to_string(id.count - 1) + "]"}});
  const std::int64_t size = shard_items(items, id);
  // A multi-start's shard: its runs' evaluations within one optimisation's budget.
  const std::int64_t per_item = spec.kind == Kind::multistart ? spec.optimise.max_evaluations : 1;
  const auto cap = spec.kind == Kind::multistart ? static_cast<std::int64_t>(kMaxEvaluations) / per_item
                                                 : static_cast<std::int64_t>(kMaxShardItems);
  if (size > cap)
    throw ValidationError(
        {{"shards", std::to_string(id.count),
          "shard " + shard_text(id.index, id.count) + " would have " + std::to_string(size) + " " + noun +
              "; at most " + std::to_string(cap) + " per shard" +
              (per_item > 1 ? " (" + std::to_string(kMaxEvaluations) + " evaluations)" : std::string()) +
              ": use at least " + std::to_string((items + cap - 1) / cap) + " shards"}});
}

ShardRunReport run_shard(const StudySpec& spec, ShardId id, store::ShardFile& file, const ShardRunOptions& options) {
  check_shardable(spec, id);
  const std::string text = spec_to_json(spec).dump();
  const auto items = static_cast<std::int64_t>(spec.items());
  const std::vector<ItemRange> blocks = shard_blocks(items, id);
  const std::int64_t count = shard_items(items, id);

  ShardRunReport report;
  if (auto h = file.header()) {
    if (h->format != kShardFormat)
      throw ShardError(file.path() + ": " + format_problem(*h) + "; give this shard a new file");
    if (h->spec != text || h->shard != id.index || h->shards != id.count)
      throw ShardError(file.path() + ": holds " + describe(*h) + ", not shard " + shard_text(id.index, id.count) +
                       " of spec " + spec_hash(text) + " (give each shard its own file)");
    report.header = *h;
  } else {
    store::ShardHeader fresh;
    fresh.spec = text;
    fresh.spec_hash = spec_hash(text);
    fresh.shard = id.index;
    fresh.shards = id.count;
    fresh.first = blocks.front().first;
    fresh.end = blocks.back().end;
    fresh.format = kShardFormat;
    fresh.blocks = static_cast<std::int64_t>(blocks.size());
    fresh.items = count;
    file.create(fresh);
    report.header = *file.header();
  }
  const store::ShardHeader& h = report.header;
  report.resumed_at = file.stored();
  // The block of the first item to compute, and the items of the blocks before it.
  std::size_t block = 0;
  std::int64_t before = 0;
  auto block_size = [&](std::size_t b) { return blocks[b].end - blocks[b].first; };
  while (block < blocks.size() && before + block_size(block) <= report.resumed_at) before += block_size(block++);

  DesignEvaluator evaluate(spec, options.cache);
  // What the attempts before this one stored: counts, and the best point so far.
  store::ShardHeader state = h;
  BestPoint best;
  if (h.best_item) best.offer(static_cast<std::size_t>(*h.best_item), h.best_range);
  std::optional<json> best_json;
  if (h.best_item) best_json = json::parse(h.best_point);
  auto update_counts = [&] {
    state.cache_hits = h.cache_hits + evaluate.counts.hits;
    state.cache_misses = h.cache_misses + evaluate.counts.misses;
    state.not_computed = h.not_computed + evaluate.counts.not_computed;
  };

  // A batch is within one block (the merge puts the blocks of all shards in item order); the
  // batches of a commit go in one transaction.
  store::ShardBatch batch;
  std::vector<store::ShardBatch> pending;
  auto close_batch = [&] {
    if (batch.items > 0) pending.push_back(std::move(batch));
    batch = {};
  };
  Clock::time_point last_commit = Clock::now();
  auto commit = [&] {
    close_batch();
    if (pending.empty()) return;
    update_counts();
    file.append(pending, state);
    pending.clear();
    last_commit = Clock::now();
  };

  Progress progress;
  progress.total = static_cast<int>(count);
  progress.best = [&] { return best_json ? *best_json : json(nullptr); };

  bool cancelled = false;
  for (std::int64_t local = report.resumed_at; local < count; ++local) {
    while (local >= before + block_size(block)) {
      close_batch();
      before += block_size(block++);
    }
    const std::int64_t next = blocks[block].first + (local - before);
    if (options.cancelled && options.cancelled()) {
      cancelled = true;
      break;
    }
    json pj;
    std::optional<double> length;  // the item's rank (a sweep's: its stable range)
    if (spec.kind == Kind::sweep) {
      const SweepPoint pt = sweep_point(spec, static_cast<std::size_t>(next), evaluate);
      length = point_stable_range(spec, pt);
      pj = point_json(spec, pt);
    } else {
      std::optional<json> doc = spec.kind == Kind::sample
                                    ? sample_point(spec, static_cast<std::size_t>(next), evaluate)
                                    : multistart_run(spec, static_cast<std::size_t>(next), evaluate, options.cancelled);
      if (!doc) {  // a run cancelled in mid-run is not stored: it is run again on resume
        cancelled = true;
        break;
      }
      length = item_rank(spec, *doc);
      pj = std::move(*doc);
    }
    std::string point = pj.dump();
    const std::optional<std::size_t> was = best.item;
    best.offer(static_cast<std::size_t>(next), length);
    if (best.item != was) {
      state.best_item = next;
      state.best_range = *length;
      state.best_point = point;
      best_json = spec.kind == Kind::multistart ? pj["best"] : std::move(pj);
    }
    if (batch.items == 0) batch.first = next;
    if (batch.items > 0) batch.points += ',';
    batch.points += point;
    ++batch.items;
    if (Clock::now() - last_commit >= options.commit_every) commit();
    if (options.on_progress) {
      progress.done = static_cast<int>(local + 1);
      update_counts();
      progress.cache = {state.cache_hits, state.cache_misses, state.not_computed};
      options.on_progress(progress);
    }
  }
  commit();
  report.done = file.stored();
  report.complete = !cancelled && report.done == count;
  report.header = *file.header();
  return report;
}

ShardStatus shard_status(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ShardError(path + ": no such file");
  store::ShardFile file(path);
  auto h = file.header();
  if (!h)
    throw ShardError(path + ": not a shard file (it holds no shard; `bikestab study run SPEC --shard K/N --db " + path +
                     "` makes one)");
  return {path, *h, file.stored()};
}

MergeReport merge_shards(const std::vector<std::string>& paths, const std::string& out_path) {
  if (paths.empty()) throw ShardError("no shard files given");
  std::vector<std::string> problems;
  std::vector<ShardStatus> shards;
  for (const auto& p : paths) {
    try {
      shards.push_back(shard_status(p));
    } catch (const ShardError& e) {
      problems.emplace_back(e.what());
    } catch (const std::exception& e) {  // not a database, unreadable
      problems.emplace_back(e.what());
    }
  }
  if (shards.empty()) throw ShardError(join(problems));
  const ShardStatus& ref = shards.front();
  std::map<std::int64_t, const ShardStatus*> by_index;
  for (const ShardStatus& s : shards) {
    const store::ShardHeader& h = s.header;
    if (h.format != kShardFormat) {
      problems.push_back(s.path + ": " + format_problem(h));
      continue;
    }
    if (h.spec != ref.header.spec) {
      problems.push_back(s.path + ": " + describe(h) + " is a shard of another spec than " + ref.path + " (spec " +
                         ref.header.spec_hash + ")");
      continue;
    }
    if (h.shards != ref.header.shards) {
      problems.push_back(s.path + ": " + describe(h) + " is one of " + std::to_string(h.shards) + " shards, " +
                         ref.path + " one of " + std::to_string(ref.header.shards));
      continue;
    }
    if (auto [it, fresh] = by_index.emplace(h.shard, &s); !fresh) {
      problems.push_back(s.path + ": " + describe(h) + " again (" + it->second->path + " holds it too)");
      continue;
    }
    if (s.done != h.items)
      problems.push_back(s.path + ": " + describe(h) + " is incomplete: " + std::to_string(s.done) + " of " +
                         std::to_string(h.items) + " " + item_noun(kind_of_spec(h.spec)) +
                         " (run its command again to resume it)");
  }
  for (std::int64_t k = 0; k < ref.header.shards; ++k)
    if (!by_index.contains(k)) {
      problems.push_back("shard " + shard_text(k, ref.header.shards) + " of spec " + ref.header.spec_hash +
                         " is missing: none of the files given holds it");
    }
  if (!problems.empty()) throw ShardError(join(problems));

  const StudySpec spec = parse_study_spec(json::parse(ref.header.spec), kMaxShardedGridPoints);
  StudySummary summary;
  summary.kind = spec.kind;
  summary.reason = StopReason::completed;
  summary.message = spec.kind == Kind::sweep    ? "every grid point is evaluated"
                    : spec.kind == Kind::sample ? "every design is evaluated"
                                                : "every run is finished";
  // A sample's statistics and best designs, a multi-start's best run: the run's accumulator
  // over the stored items, parsed, in item order.
  const bool accumulate = spec.kind != Kind::sweep;
  ItemsAccumulator acc(spec);
  // The points, in item order, as the text each shard stored: every shard's batches (each
  // within one of its blocks), sorted by their first item, must follow one another from item 0
  // to the last. Only their index is read here; the texts are read below, in item order,
  // straight into the result.
  struct Batch {
    std::int64_t first, items;
    std::size_t shard;  // in files
  };
  std::vector<Batch> batches;
  std::vector<std::unique_ptr<store::ShardFile>> files;
  std::vector<const std::string*> file_paths;
  std::uintmax_t file_bytes = 0;  // the shard files' sizes: at least their texts'
  // The best by the run's own rule over the shards' bests in item order (each the first of its
  // equals in its shard, so this is the first of the whole study's).
  std::vector<const store::ShardHeader*> bests;
  for (const auto& entry : by_index) {
    const ShardStatus* s = entry.second;
    files.push_back(std::make_unique<store::ShardFile>(s->path));
    file_paths.push_back(&s->path);
    for (const store::ShardBatch& b : files.back()->batch_index())
      batches.push_back({b.first, b.items, files.size() - 1});
    std::error_code ec;
    for (const char* suffix : {"", "-wal"})
      if (const auto size = std::filesystem::file_size(s->path + suffix, ec); !ec) file_bytes += size;
    if (s->header.best_item) bests.push_back(&s->header);
    summary.cache.hits += s->header.cache_hits;
    summary.cache.misses += s->header.cache_misses;
    summary.cache.not_computed += s->header.not_computed;
  }
  std::sort(batches.begin(), batches.end(), [](const Batch& a, const Batch& b) { return a.first < b.first; });
  std::int64_t expected = 0;
  for (const Batch& b : batches) {
    if (b.first != expected)
      throw ShardError(*file_paths[b.shard] + ": a batch of items from " + std::to_string(b.first) + " where item " +
                       std::to_string(expected) + " was expected (a shard file is damaged)");
    expected += b.items;
  }
  if (expected != static_cast<std::int64_t>(spec.items()))
    throw ShardError(ref.path + ": the shards hold " + std::to_string(expected) + " of the study's " +
                     std::to_string(spec.items()) + " " + item_noun(spec.kind) + " (a shard file is damaged)");
  auto batch_points = [&](const Batch& b) {
    const std::optional<std::string_view> p = files[b.shard]->points(b.first);
    if (!p)
      throw ShardError(*file_paths[b.shard] + ": its batch of items from " + std::to_string(b.first) +
                       " went missing while it was read");
    return *p;
  };
  if (accumulate) {  // first the items themselves, parsed in item order
    std::string points;
    for (const Batch& b : batches) {
      points.assign("[");
      points += batch_points(b);
      points += ']';
      for (const json& item : json::parse(points)) acc.add(item);
    }
  }
  std::sort(bests.begin(), bests.end(), [](const auto* a, const auto* b) { return *a->best_item < *b->best_item; });
  BestPoint best;
  std::string best_text;
  for (const store::ShardHeader* h : bests) {
    const std::optional<std::size_t> was = best.item;
    best.offer(static_cast<std::size_t>(*h->best_item), h->best_range);
    if (best.item != was) best_text = h->best_point;
  }
  summary.evaluations = static_cast<int>(expected);
  if (accumulate) summary.items_summary = acc.finish();
  json result = result_to_json(spec, summary);  // "points": [] and "best": null, spliced below
  if (best.item && !accumulate) result["best"] = json::parse(best_text);
  // Stored as job.cpp stores a study's result: the document, and its statistics apart.
  const std::string statistics = result["statistics"].dump();
  result.erase("statistics");
  const std::string skeleton = result.dump();
  const std::string marker = "\"" + items_key(spec.kind) + "\":[]";
  const std::size_t at = skeleton.find(marker);
  if (at == std::string::npos) throw std::logic_error("merge_shards: the result has no empty \"points\"");
  // One allocation of the whole document (the files' sizes bound the texts'): the skeleton with
  // the items' texts read into it.
  DocumentBuffer buffer(skeleton.size() + static_cast<std::size_t>(file_bytes) + batches.size());
  buffer.append(std::string_view(skeleton).substr(0, at + marker.size() - 1));
  for (std::size_t i = 0; i < batches.size(); ++i) {
    if (i > 0) buffer.append(",");
    buffer.append(batch_points(batches[i]));
  }
  buffer.append(std::string_view(skeleton).substr(at + marker.size() - 1));
  files.clear();
  const std::string_view text = buffer.view();

  namespace fs = std::filesystem;
  if (const auto dir = fs::path(out_path).parent_path(); !dir.empty()) fs::create_directories(dir);
  auto store_in = [&](const std::string& path, store::Database::Mode mode) {
    store::StudiesStore out(path, {}, mode);
    const std::int64_t study = out.create(kind_name(spec.kind), spec.name, ref.header.spec, expected);
    out.start(study);
    out.finish(study, "succeeded", expected, row_best(spec, result), summary.cache.hits, text, statistics, "");
    if (mode == store::Database::Mode::bulk_load) out.enable_wal();
    return study;
  };
  std::error_code ec;
  if (!fs::exists(out_path, ec) && !fs::exists(out_path + "-wal", ec)) {
    // A new OUT.db: built beside it without a WAL (the result written once, not into the WAL and
    // again into the file), made a WAL database, then linked into place, so that OUT.db is
    // either absent or the whole merged study. Should OUT.db appear meanwhile, it is used below.
    const std::string tmp = out_path + ".merging-" + std::to_string(::getpid());
    for (const char* suffix : {"", "-journal", "-wal", "-shm"}) fs::remove(tmp + suffix, ec);
    try {
      const std::int64_t id = store_in(tmp, store::Database::Mode::bulk_load);
      fs::create_hard_link(tmp, out_path, ec);
      if (ec && !fs::exists(out_path)) {  // a file system without hard links
        ec.clear();
        fs::rename(tmp, out_path, ec);
      }
      const bool placed = !ec;
      fs::remove(tmp, ec);
      if (placed) return {id, ref.header.shards, expected, summary.cache.not_computed};
    } catch (...) {
      for (const char* suffix : {"", "-journal", "-wal", "-shm"}) fs::remove(tmp + suffix, ec);
      throw;
    }
  }
  const std::int64_t id = store_in(out_path, store::Database::Mode::wal);
  return {id, ref.header.shards, expected, summary.cache.not_computed};
}

}  // namespace bikestab::studies
