// What the pipeline (core/pipeline.h) asks of a result store: values by key, nothing more. The
// store (store/result_cache.h) implements it and knows nothing of bicycles; the keys are built
// in core (core/design_key.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace bikestab {

struct StoreKey {
  std::string bytes;   // the canonical key (core/design_key.h)
  std::uint64_t hash;  // key_hash(bytes)
};

class ResultStore {
 public:
  virtual ~ResultStore() = default;
  // The value stored under `key`, or nullopt (also when the store cannot be read: a store that
  // fails costs the cache, never the answer).
  virtual std::optional<std::string> find(const StoreKey& key) = 0;
  // Keeps `value` under `key`.
  virtual void put(StoreKey key, std::string value) = 0;
};

}  // namespace bikestab
