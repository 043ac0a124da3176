// The memory tier of the result cache: the most recently used results, up to a budget of bytes,
// found by the hash of their key and compared in full. A hit here takes no SQLite read
// transaction (syscalls, and threads serialised on SQLite's file locks). Thread-safe.
#pragma once

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "core/result_store.h"

namespace bikestab::store {

// One result with its key, shared by the memory tier and the writer's queue.
struct StoredResult {
  StoreKey key;
  std::string value;
  std::size_t bytes() const { return value.size() + key.bytes.size() + sizeof(StoredResult); }
};

class MemoryTier {
 public:
  explicit MemoryTier(std::size_t budget_bytes) : budget_(budget_bytes) {}

  // The value under `key`, made the most recent; nullopt when not held.
  std::optional<std::string> find(const StoreKey& key);
  // Makes `r` the most recent entry (replacing one of the same hash), dropping the least recent
  // over budget.
  void remember(std::shared_ptr<const StoredResult> r);

 private:
  using Lru = std::list<std::shared_ptr<const StoredResult>>;  // most recent first
  std::size_t budget_;
  std::mutex mutex_;
  Lru recent_;
  std::unordered_map<std::uint64_t, Lru::iterator> by_hash_;
  std::size_t bytes_ = 0;
};

}  // namespace bikestab::store
