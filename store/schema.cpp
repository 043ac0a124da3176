#include "store/schema.h"

#include "store/shard_store.h"
#include "store/studies_store.h"

namespace bikestab::store {

namespace {

// Append new migrations at the end with the next version; never edit one that has shipped.
// (The studies add their tables as migration 2.)
constexpr Migration kMigrations[] = {
    {1, R"sql(
      -- Results of the engine, keyed by the SHA-256 of their canonical text (store/result_cache.h).
      -- `canonical` is compared on every lookup, so a hash collision is a miss, never a wrong answer.
      CREATE TABLE results (
        id        INTEGER PRIMARY KEY,
        hash      TEXT NOT NULL UNIQUE,   -- sha256_hex(canonical)
        kind      TEXT NOT NULL,          -- band | matrices | sweep | ...
        model     TEXT NOT NULL,          -- closed-form | multibody
        engine    TEXT NOT NULL,          -- engine_version() of the build that computed it
        canonical TEXT NOT NULL,          -- everything the result depends on
        result    TEXT NOT NULL,          -- the JSON document, exactly as served
        created   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
      );
      CREATE INDEX results_by_engine ON results(engine);
    )sql"},
    {2, kStudiesMigrationSql},
    {3, R"sql(
      -- The results looked up by a 64-bit hash of their key (store/result_cache.h): an index of
      -- 8-byte keys, about a seventh of the pages of one of 64 hexadecimal digits, so a batch of
      -- writes (random keys) rewrites fewer of them. A cache: the rows of version 2 are dropped.
      DROP TABLE results;
      CREATE TABLE results (
        id        INTEGER PRIMARY KEY,
        key       INTEGER NOT NULL UNIQUE, -- key_hash() of the canonical key, as a signed integer
        kind      TEXT NOT NULL,           -- band | matrices | sweep | ...
        model     TEXT NOT NULL,           -- closed-form | multibody
        engine    TEXT NOT NULL,           -- engine_version() of the build that computed it
        canonical TEXT NOT NULL,           -- everything the result depends on
        result    TEXT NOT NULL,           -- the JSON document, exactly as served
        created   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
      );
      CREATE INDEX results_by_engine ON results(engine);
    )sql"},
    {4, kStudiesOwnerMigrationSql},
    {5, R"sql(
      -- The store keeps keys and values and knows nothing of bicycles (store/result_cache.h): the
      -- kind and the model are part of the key. Keys are compared as bytes (any bytes: the store
      -- does not read them). A cache: the rows of version 4 are dropped.
      DROP TABLE results;
      CREATE TABLE results (
        id        INTEGER PRIMARY KEY,
        key       INTEGER NOT NULL UNIQUE, -- key_hash() of the canonical key, as a signed integer
        engine    TEXT NOT NULL,           -- engine_version() of the build that computed it
        bytes     BLOB NOT NULL,           -- the canonical key, compared on every lookup
        canonical TEXT NOT NULL,           -- key_text() of the key, for people
        result    TEXT NOT NULL,           -- the value, exactly as stored
        created   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
      );
      CREATE INDEX results_by_engine ON results(engine);
    )sql"},
    {6, R"sql(
      -- The cache is bounded in bytes too (store/durable_writer.h): each row says what its key,
      -- key text and value take, in a column before them, so the bound is kept by reading the
      -- small columns only. A cache: the rows of version 5 are dropped.
      DROP TABLE results;
      CREATE TABLE results (
        id        INTEGER PRIMARY KEY,
        key       INTEGER NOT NULL UNIQUE, -- key_hash() of the canonical key, as a signed integer
        size      INTEGER NOT NULL,        -- bytes of `bytes`, `canonical` and `result`
        engine    TEXT NOT NULL,           -- engine_version() of the build that computed it
        bytes     BLOB NOT NULL,           -- the canonical key, compared on every lookup
        canonical TEXT NOT NULL,           -- key_text() of the key, for people
        result    TEXT NOT NULL,           -- the value, exactly as stored
        created   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
      );
      CREATE INDEX results_by_engine ON results(engine);
    )sql"},
    {7, kStudyResultsMigrationSql},
    {8, kShardMigrationSql},
    {9, kStudyKindsMigrationSql},
    {10, kShardFormatMigrationSql},
};

}  // namespace

std::span<const Migration> migrations() {
  return kMigrations;
}

}  // namespace bikestab::store
