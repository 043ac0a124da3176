#include "store/key_filter.h"

#include <utility>

namespace bikestab::store {

namespace {

constexpr std::size_t kBitsPerRow = 16;
constexpr int kProbes = 8;

// splitmix64's finaliser: every input bit moves every output bit.
std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Two 64-bit numbers for double hashing.
std::pair<std::uint64_t, std::uint64_t> seeds(std::uint64_t hash) {
  return {hash, mix64(hash ^ 0x9e3779b97f4a7c15ULL) | 1};
}

}  // namespace

KeyFilter::KeyFilter(std::size_t rows) {
  // 1 MiB at least: zeroing it is part of every open (a `bikestab study run`), and 8 MiB cost
  // ~2 ms there.
  std::size_t bits = std::size_t{1} << 23;
  while (bits < 4 * rows * kBitsPerRow) bits <<= 1;
  words_ = std::make_unique<std::atomic<std::uint64_t>[]>(bits / 64);  // value-initialised: 0
  mask_ = bits - 1;
}

void KeyFilter::add(std::uint64_t hash) {
  const auto [a, b] = seeds(hash);
  for (int i = 0; i < kProbes; ++i) {
    const std::uint64_t bit = (a + static_cast<std::uint64_t>(i) * b) & mask_;
    words_[bit / 64].fetch_or(std::uint64_t{1} << (bit % 64), std::memory_order_relaxed);
  }
}

bool KeyFilter::may_contain(std::uint64_t hash) const {
  const auto [a, b] = seeds(hash);
  for (int i = 0; i < kProbes; ++i) {
    const std::uint64_t bit = (a + static_cast<std::uint64_t>(i) * b) & mask_;
    if (!(words_[bit / 64].load(std::memory_order_relaxed) >> (bit % 64) & 1)) return false;
  }
  return true;
}

}  // namespace bikestab::store
