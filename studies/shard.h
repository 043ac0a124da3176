// Studies in shards (docs/STUDIES.md, "Sharding"): a study is a deterministic list of P work
// items (a sweep's grid points in grid order, studies/runner.h sweep_point; a sample's designs; a
// multi-start's runs). Shard K of N (0 <= K < N) holds C_K = floor((K+1) P / N) - floor(K P / N)
// items, as many as the contiguous split would give it, but in R blocks spread over the whole
// list (block-cyclic, shard file format 2): the items are cut into N R blocks in the order
// (round 0: shard 0's block, shard 1's, ..., shard N-1's; round 1: ...), shard K's block of round r
// holding floor((r+1) C_K / R) - floor(r C_K / R) items, R = max(1, floor(P / (N kShardBlockItems))).
// So every shard samples every region of a grid (a contiguous split gave one shard the expensive
// half of a grid: 8.4 s against 4 s), and a block of about 127 to 254 items is a batch of the
// shard file. R = 1 is the contiguous split.
//
// Each shard is one process writing its own SQLite file (store/shard_store.h); the merge reads
// the files' blocks in item order, so the merged study is the unsharded run's result, byte for
// byte: the same points (each stored as the text the result holds), the same best (BestPoint over
// the items in order), the same spec and stop. Only "statistics" can differ, for a multibody
// study: each shard has its own cache.
//
// Limits are per shard: a shard has at most kMaxShardItems items, the whole grid at most
// kMaxShardedGridPoints (core/limits.h).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/result_store.h"
#include "store/shard_store.h"
#include "store/studies_store.h"
#include "studies/runner.h"

namespace bikestab::studies {

// A shard file that cannot be used for what was asked (another spec, another shard, a missing,
// duplicated or incomplete shard); what() names the file and what is wrong.
class ShardError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ShardId {
  std::int64_t index = 0;  // K, 0-based (SLURM_ARRAY_TASK_ID of --array=0-(N-1), JOB_COMPLETION_INDEX)
  std::int64_t count = 1;  // N
};

struct ItemRange {
  std::int64_t first = 0, end = 0;  // [first, end)
};

// The shard file format run_shard writes and merge_shards reads (store/shard_store.h).
inline constexpr std::int64_t kShardFormat = 2;
// About this many items a block (at least, up to twice as many); odd, so that a round of N
// blocks seldom lines up with a grid's rows.
inline constexpr std::int64_t kShardBlockItems = 127;

// R, the blocks of each shard of `items` items in `shards` shards.
std::int64_t shard_rounds(std::int64_t items, std::int64_t shards);
// Shard `id`'s items: its R blocks, in item order (ranges of the P items, none empty).
std::vector<ItemRange> shard_blocks(std::int64_t items, ShardId id);
// C_K, the number of items of shard `id` (the sum of its blocks' sizes).
std::int64_t shard_items(std::int64_t items, ShardId id);

// 16 hexadecimal digits of core's key_hash of the normalised spec's text.
std::string spec_hash(const std::string& spec_text);

// The spec of a sharded study, with the limits of one: at most kMaxShardedGridPoints in all, and
// shard `id` at most kMaxShardItems. A spec that is not a sweep is refused (only sweeps shard).
// Throws ValidationError naming the field.
void check_shardable(const StudySpec& spec, ShardId id);

struct ShardRunOptions {
  ResultStore* cache = nullptr;     // may be null
  std::function<bool()> cancelled;  // polled before every item
  std::function<void(const Progress&)> on_progress;
  std::chrono::milliseconds commit_every{250};  // items are committed at least this often
};

struct ShardRunReport {
  store::ShardHeader header;
  std::int64_t resumed_at = 0;  // items found in the file when it started
  std::int64_t done = 0;        // items in the file when it returned
  bool complete = false;        // false: cancelled
};

// Computes shard `id` of `spec` into the shard file `file`, or resumes it: a file that holds this
// shard of this spec continues after its last item; a file holding another spec or another shard
// is refused (ShardError naming the file).
ShardRunReport run_shard(const StudySpec& spec, ShardId id, store::ShardFile& file, const ShardRunOptions& options);

struct ShardStatus {
  std::string path;
  store::ShardHeader header;
  std::int64_t done = 0;
};
// The header and progress of an existing shard file; ShardError when it is none.
ShardStatus shard_status(const std::string& path);

// Checks the shard files (one spec, one N, every K exactly once, each complete; every problem is
// named with its file) and only then stores the merged study in the database `out_path` (created
// when missing; a server's database too) as a succeeded study.
struct MergeReport {
  std::int64_t study = 0;  // its id in out_path
  std::int64_t shards = 0, points = 0, not_computed = 0;
};
MergeReport merge_shards(const std::vector<std::string>& paths, const std::string& out_path);

}  // namespace bikestab::studies
