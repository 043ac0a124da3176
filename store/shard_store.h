// A shard file: one shard of a study run in shards (studies/shard.h, docs/STUDIES.md
// "Sharding"), the SQLite file that `bikestab study run SPEC --shard K/N --db FILE` writes and
// `bikestab study merge` reads. It holds the shard's header (the normalised spec, its hash, K, N,
// its work items (format 2: block-cyclic blocks, studies/shard.h), the cache counts, the best point
// so far) and the points computed so far in batches, in item order, each batch within one block
// and its points' text as the result holds them,
// comma-separated, so that a merge concatenates text and parses nothing. Each batch is one
// transaction together with the header's counts and best, so a killed shard (kill -9) leaves a
// prefix of its items and resumes after the last one.
//
// One connection, used by one thread.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "store/database.h"

namespace bikestab::store {

// Migration 8 of store/schema.cpp (empty tables in every other database).
inline constexpr std::string_view kShardMigrationSql = R"sql(
  -- The shard of a study this file holds, when it is a shard file (docs/STUDIES.md, "Sharding").
  CREATE TABLE shard (
    id           INTEGER PRIMARY KEY CHECK (id = 1),  -- one shard per file
    spec         TEXT NOT NULL,     -- the normalised spec (studies/spec.h)
    spec_hash    TEXT NOT NULL,     -- 16 hex digits of key_hash(spec), named in messages
    shard        INTEGER NOT NULL,  -- K, 0 <= K < N
    shards       INTEGER NOT NULL,  -- N
    first_item   INTEGER NOT NULL,  -- its work items are [first_item, end_item)
    end_item     INTEGER NOT NULL,
    cache_hits   INTEGER NOT NULL DEFAULT 0,
    cache_misses INTEGER NOT NULL DEFAULT 0,
    not_computed INTEGER NOT NULL DEFAULT 0,
    best_item    INTEGER,           -- the shard's best point so far (longest stable range, first of equals)
    best_range   REAL,              -- its stable range, m/s
    best_point   TEXT,              -- its text
    created      TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    updated      TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
  );
  CREATE TABLE shard_batches (
    first_item   INTEGER PRIMARY KEY,  -- the batch holds items [first_item, first_item + items)
    items        INTEGER NOT NULL,
    points       TEXT NOT NULL         -- their points as the result's "points" hold them, comma-separated
  );
)sql";

// Migration 10: the shard file's format. 1 (the files before it): the shard's items were the
// contiguous range [first_item, end_item). 2: they are `blocks` blocks of the block-cyclic split
// (studies/shard.h, shard_blocks), `items` in all, within [first_item, end_item). A file of
// another format is refused by name, never merged.
inline constexpr std::string_view kShardFormatMigrationSql = R"sql(
  ALTER TABLE shard ADD COLUMN format INTEGER NOT NULL DEFAULT 1;
  ALTER TABLE shard ADD COLUMN blocks INTEGER NOT NULL DEFAULT 1;  -- format 2: its blocks
  ALTER TABLE shard ADD COLUMN items  INTEGER;                     -- format 2: its items in all
)sql";

struct ShardHeader {
  std::string spec, spec_hash;
  std::int64_t shard = 0, shards = 1, first = 0, end = 0;
  std::int64_t format = 1, blocks = 1, items = 0;  // format 1: items = end - first
  std::int64_t cache_hits = 0, cache_misses = 0, not_computed = 0;
  std::optional<std::int64_t> best_item;  // none while no point is realisable
  double best_range = 0;
  std::string best_point;
  std::string updated;
};

struct ShardBatch {
  std::int64_t first = 0, items = 0;
  std::string points;  // comma-separated
};

class ShardFile {
 public:
  explicit ShardFile(const std::string& path);  // opens (creating and migrating) the file

  // The header; none when the file holds no shard.
  std::optional<ShardHeader> header();
  // Writes the header of a file that holds none (its counts start at 0).
  void create(const ShardHeader& h);
  // Items stored (a prefix of [first, end), so the next to compute is first + stored()).
  std::int64_t stored();
  // Appends batches (the next items, in order) and sets the header's cache counts and best from
  // `h`, in one transaction.
  void append(const std::vector<ShardBatch>& batches, const ShardHeader& h);
  // Every stored batch in item order.
  void for_each(const std::function<void(ShardBatch&)>& f);  // f may move the points out
  // The first item and the number of items of every stored batch, in item order (no points).
  std::vector<ShardBatch> batch_index();
  // The points of the batch that starts at item `first`, read in place (valid until the next
  // call); none when there is no such batch. The file is read through a memory map.
  std::optional<std::string_view> points(std::int64_t first);

  const std::string& path() const { return db_.path(); }

 private:
  Database db_;
  std::optional<Statement> points_;  // append_points' statement, prepared once
};

}  // namespace bikestab::store
