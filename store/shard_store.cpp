#include "store/shard_store.h"

namespace bikestab::store {

namespace {
constexpr std::int64_t kReadMapBytes = std::int64_t{1} << 30;  // SQLite caps it at its own maximum
}  // namespace

ShardFile::ShardFile(const std::string& path) : db_(path) {}

std::optional<ShardHeader> ShardFile::header() {
  auto st = db_.prepare(
      "SELECT spec, spec_hash, shard, shards, first_item, end_item, cache_hits, cache_misses, not_computed, updated, "
      "best_item, best_range, coalesce(best_point, ''), format, blocks, coalesce(items, end_item - first_item) "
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
  if (!st.is_null(10)) h.best_item = st.integer(10);
  h.best_range = st.real(11);
  h.best_point = st.text(12);
  h.format = st.integer(13);
  h.blocks = st.integer(14);
  h.items = st.integer(15);
  return h;
}

void ShardFile::create(const ShardHeader& h) {
  db_.prepare(
         "INSERT INTO shard(id, spec, spec_hash, shard, shards, first_item, end_item, format, blocks, items) "
         "VALUES (1, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
      .bind(1, h.spec)
      .bind(2, h.spec_hash)
      .bind(3, h.shard)
      .bind(4, h.shards)
      .bind(5, h.first)
      .bind(6, h.end)
      .bind(7, h.format)
      .bind(8, h.blocks)
      .bind(9, h.items)
      .step();
}

std::int64_t ShardFile::stored() {
  auto st = db_.prepare("SELECT coalesce(sum(items), 0) FROM shard_batches");
  return st.step() ? st.integer(0) : 0;
}

void ShardFile::append(const std::vector<ShardBatch>& batches, const ShardHeader& h) {
  db_.exec("BEGIN IMMEDIATE");
  try {
    auto insert = db_.prepare("INSERT INTO shard_batches(first_item, items, points) VALUES (?, ?, ?)");
    for (const ShardBatch& batch : batches) {
      insert.bind(1, batch.first).bind(2, batch.items).bind(3, batch.points).step();
      insert.reset();
    }
    auto st = db_.prepare(
        "UPDATE shard SET cache_hits = ?, cache_misses = ?, not_computed = ?, best_item = ?, best_range = ?, "
        "best_point = ?, updated = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = 1");
    st.bind(1, h.cache_hits).bind(2, h.cache_misses).bind(3, h.not_computed);
    if (h.best_item) st.bind(4, *h.best_item).bind_real(5, h.best_range).bind(6, h.best_point);
    st.step();
    db_.exec("COMMIT");
  } catch (...) {
    db_.exec("ROLLBACK");
    throw;
  }
}

std::vector<ShardBatch> ShardFile::batch_index() {
  auto st = db_.prepare("SELECT first_item, items FROM shard_batches ORDER BY first_item");
  std::vector<ShardBatch> out;
  while (st.step()) out.push_back({st.integer(0), st.integer(1), {}});
  return out;
}

std::optional<std::string_view> ShardFile::points(std::int64_t first) {
  if (!points_) {
    // Pages read from a map of the file, not copied in by a read call each (a merge reads every
    // page of every shard once).
    db_.exec("PRAGMA mmap_size=" + std::to_string(kReadMapBytes));
    points_.emplace(db_.prepare("SELECT points FROM shard_batches WHERE first_item = ?"));
  }
  points_->reset();
  points_->bind(1, first);
  if (!points_->step()) return std::nullopt;
  return points_->text_view(0);
}

void ShardFile::for_each(const std::function<void(ShardBatch&)>& f) {
  auto st = db_.prepare("SELECT first_item, items, points FROM shard_batches ORDER BY first_item");
  ShardBatch b;
  while (st.step()) {
    b.first = st.integer(0);
    b.items = st.integer(1);
    b.points = st.text(2);
    f(b);
  }
}

}  // namespace bikestab::store
