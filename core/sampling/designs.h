// Sampled designs over the unit cube (docs/STUDIES.md, "Sampled designs"): a Latin hypercube and
// a scrambled Sobol sequence, both seeded, both computed point by point (point i of N costs the
// same whatever came before), so a study's work items are a deterministic list that shards.
//
//   Sampler s(Sampling::sobol, 3, 1000, 42);   // 3 dimensions, 1000 points, seed 42
//   std::vector<double> u = s.point(17);        // in [0, 1)^3
//
// - Latin hypercube: coordinate a of point i is (pi_a(i) + u_{a,i}) / N, with pi_a a seeded
//   permutation of [0, N) (a keyed 4-round Feistel network on the next even power of two,
//   cycle-walked into [0, N), so it is a bijection without a table) and u_{a,i} in (0, 1) a
//   hash of (seed, a, i) on 24 bits: each of the N strata of every axis holds exactly one point.
// - Sobol: Joe and Kuo's direction numbers (new-joe-kuo-6.21201, the first 26 dimensions; the
//   first dimension is van der Corput's), points in Gray-code order as Joe and Kuo's and SciPy's
//   generators give them, on 32 bits. Scrambled: every coordinate is nested-uniform (Owen)
//   scrambled by the hash-based permutation of Laine and Karras as Burley (2020, "Practical
//   hash-based Owen scrambling") gives it, seeded per dimension: bit k of a scrambled
//   coordinate depends only on its bits 0..k (from the most significant), which keeps every
//   (t, m, s)-net of the sequence a net; its random bit 0 is a digital shift.
//
// No I/O, no dependencies: core/.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bikestab::sampling {

enum class Sampling { lhs, sobol };
std::string sampling_name(Sampling s);  // "lhs", "sobol"

inline constexpr std::size_t kMaxSobolDimensions = 26;

// The unscrambled Sobol coordinate of point `index` in dimension `dim` (0-based, < 26), as a
// 32-bit fraction (the point is x / 2^32).
std::uint32_t sobol_bits(std::uint64_t index, std::size_t dim);
// Owen scrambling of one 32-bit coordinate with a seed (the identity on nothing: every seed
// gives another permutation).
std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed);

// A seeded permutation of [0, n), n >= 1, evaluated one index at a time.
class Permutation {
 public:
  Permutation(std::uint64_t n, std::uint64_t key);
  std::uint64_t operator()(std::uint64_t i) const;

 private:
  std::uint64_t n_, key_;
  unsigned half_bits_;
};

class Sampler {
 public:
  // `dimensions` 1..26 (Sobol) or any (LHS); `points` >= 1.
  Sampler(Sampling method, std::size_t dimensions, std::uint64_t points, std::uint64_t seed);
  // Point `i` (0 <= i < points) in [0, 1)^dimensions.
  std::vector<double> point(std::uint64_t i) const;
  std::size_t dimensions() const { return dims_; }

 private:
  Sampling method_;
  std::size_t dims_;
  std::uint64_t points_, seed_;
  std::vector<Permutation> perms_;       // LHS, one per dimension
  std::vector<std::uint32_t> scramble_;  // Sobol, one seed per dimension
};

}  // namespace bikestab::sampling
