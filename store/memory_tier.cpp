#include "store/memory_tier.h"

namespace bikestab::store {

std::optional<std::string> MemoryTier::find(const StoreKey& key) {
  std::shared_ptr<const StoredResult> hit;
  {
    std::lock_guard lock(mutex_);
    const auto it = by_hash_.find(key.hash);
    if (it == by_hash_.end() || (*it->second)->key.bytes != key.bytes) return std::nullopt;
    recent_.splice(recent_.begin(), recent_, it->second);
    hit = recent_.front();
  }
  return hit->value;  // copied outside the lock
}

void MemoryTier::remember(std::shared_ptr<const StoredResult> r) {
  std::lock_guard lock(mutex_);
  if (auto it = by_hash_.find(r->key.hash); it != by_hash_.end()) {
    bytes_ -= (*it->second)->bytes();
    recent_.erase(it->second);
    by_hash_.erase(it);
  }
  bytes_ += r->bytes();
  recent_.push_front(std::move(r));
  by_hash_[recent_.front()->key.hash] = recent_.begin();
  while (bytes_ > budget_ && recent_.size() > 1) {
    bytes_ -= recent_.back()->bytes();
    by_hash_.erase(recent_.back()->key.hash);
    recent_.pop_back();
  }
}

}  // namespace bikestab::store
