// A shard file: one shard of a study run in shards (studies/shard.h, docs/STUDIES.md
// "Sharding"), the SQLite file that `bikestab study run SPEC --shard K/N --db FILE` writes and
// `bikestab study merge` reads. It holds the shard's header (the normalised spec, its hash, K, N,
// the range of work items) and the items computed so far, written in order in batches, each batch
// one transaction together with the cache counts, so a killed shard (kill -9) leaves a prefix of
// its items and resumes after the last one.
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

// Migration 6 of store/schema.cpp (empty tables in every other database).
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
    created      TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    updated      TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
  );
  CREATE TABLE shard_items (
    item         INTEGER PRIMARY KEY,  -- index in the study's list of work items
    stable_range REAL,                 -- m/s; NULL: the design is not realisable
    point        TEXT NOT NULL         -- the point as the result's "points" hold it (compact JSON)
  );
)sql";

struct ShardHeader {
  std::string spec, spec_hash;
  std::int64_t shard = 0, shards = 1, first = 0, end = 0;
  std::int64_t cache_hits = 0, cache_misses = 0, not_computed = 0;
  std::string updated;
};

struct ShardItem {
  std::int64_t item = 0;
  std::optional<double> stable_range;
  std::string point;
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
  // Appends items (the next ones, in order) and sets the header's cache counts, in one transaction.
  void append(const std::vector<ShardItem>& items, std::int64_t cache_hits, std::int64_t cache_misses,
              std::int64_t not_computed);
  // Every stored item in item order.
  void for_each(const std::function<void(const ShardItem&)>& f);

  const std::string& path() const { return db_.path(); }

 private:
  Database db_;
};

}  // namespace bikestab::store
