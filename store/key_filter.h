// The filter of the result cache: a Bloom filter of the hashes of the keys in the database
// (built on open, extended by every put), so that most misses touch no SQLite. "No" is certain;
// "maybe" goes on to the database. Rows another process adds after the open are not in it: they
// are recomputed, never answered wrongly. Lock-free: bits are set with atomic OR.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace bikestab::store {

class KeyFilter {
 public:
  // Sized for 4x `rows` (2^19 keys at least), 16 bits and 8 probes a key: 0.06 % false
  // positives at that size, growing gracefully beyond it until the next open.
  explicit KeyFilter(std::size_t rows);

  void add(std::uint64_t hash);
  bool may_contain(std::uint64_t hash) const;

 private:
  std::unique_ptr<std::atomic<std::uint64_t>[]> words_;
  std::uint64_t mask_;  // bits - 1 (a power of two)
};

}  // namespace bikestab::store
