#include "store/shard_store.h"

namespace bikestab::store {

ShardFile::ShardFile(const std::string& path) : db_(path) {}

std::optional<ShardHeader> ShardFile::header() {
  auto st = db_.prepare(
      "SELECT spec, spec_hash, shard, shards, first_item, end_item, cache_hits, cache_misses, not_computed, updated "
      "FROM shard WHERE id = 1");
  if (!st.step()) return std::nullopt;
  ShardHeader h;
  h.spec = st.text(0);
  h.spec_hash = st.text(1);
  h.shard = st.integer(2);
  h.shards = st.integer(3);
  h.first = st.integer(4);
  h.end = st.integer(5);
  h.cache_hits = st.integer(6);
  h.cache_misses = st.integer(7);
  h.not_computed = st.integer(8);
  h.updated = st.text(9);
  return h;
}

void ShardFile::create(const ShardHeader& h) {
  db_.prepare(
         "INSERT INTO shard(id, spec, spec_hash, shard, shards, first_item, end_item) VALUES (1, ?, ?, ?, ?, ?, ?)")
      .bind(1, h.spec)
      .bind(2, h.spec_hash)
      .bind(3, h.shard)
      .bind(4, h.shards)
      .bind(5, h.first)
      .bind(6, h.end)
      .step();
}

std::int64_t ShardFile::stored() {
  auto st = db_.prepare("SELECT count(*) FROM shard_items");
  return st.step() ? st.integer(0) : 0;
}

void ShardFile::append(const std::vector<ShardItem>& items, std::int64_t cache_hits, std::int64_t cache_misses,
                       std::int64_t not_computed) {
  db_.exec("BEGIN IMMEDIATE");
  try {
    auto insert = db_.prepare("INSERT INTO shard_items(item, stable_range, point) VALUES (?, ?, ?)");
    for (const ShardItem& it : items) {
      insert.bind(1, it.item);
      if (it.stable_range) insert.bind_real(2, *it.stable_range);
      insert.bind(3, it.point);
      insert.step();
      insert.reset();
    }
    db_.prepare(
           "UPDATE shard SET cache_hits = ?, cache_misses = ?, not_computed = ?, "
           "updated = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = 1")
        .bind(1, cache_hits)
        .bind(2, cache_misses)
        .bind(3, not_computed)
        .step();
    db_.exec("COMMIT");
  } catch (...) {
    db_.exec("ROLLBACK");
    throw;
  }
}

void ShardFile::for_each(const std::function<void(const ShardItem&)>& f) {
  auto st = db_.prepare("SELECT item, stable_range, point FROM shard_items ORDER BY item");
  ShardItem it;
  while (st.step()) {
    it.item = st.integer(0);
    it.stable_range = st.is_null(1) ? std::nullopt : std::optional<double>(st.real(1));
    it.point = st.text(2);
    f(it);
  }
}

}  // namespace bikestab::store
