#include "core/sampling/designs.h"

#include <array>
#include <stdexcept>

namespace bikestab::sampling {

namespace {

// splitmix64's finaliser: a bijective 64-bit mix.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
std::uint64_t hash(std::uint64_t a, std::uint64_t b) {
  return mix(a ^ mix(b));
}
std::uint64_t hash(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  return hash(hash(a, b), c);
}

// Joe and Kuo, new-joe-kuo-6.21201, dimensions 2 to 26: the degree s of the primitive
// polynomial, its coefficients a (the s - 1 middle bits) and the initial direction numbers m.
struct DirectionLine {
  unsigned s, a;
  std::array<std::uint32_t, 7> m;
};
constexpr std::array<DirectionLine, kMaxSobolDimensions - 1> kJoeKuo = {{
    {1, 0, {1}},                                // dimension 2
    {2, 1, {1, 3}},                             // dimension 3
    {3, 1, {1, 3, 1}},                          // dimension 4
    {3, 2, {1, 1, 1}},                          // dimension 5
    {4, 1, {1, 1, 3, 3}},                       // dimension 6
    {4, 4, {1, 3, 5, 13}},                      // dimension 7
    {5, 2, {1, 1, 5, 5, 17}},                   // dimension 8
    {5, 4, {1, 1, 5, 5, 5}},                    // dimension 9
    {5, 7, {1, 1, 7, 11, 19}},                  // dimension 10
    {5, 11, {1, 1, 5, 1, 1}},                   // dimension 11
    {5, 13, {1, 1, 1, 3, 11}},                  // dimension 12
    {5, 14, {1, 3, 5, 5, 31}},                  // dimension 13
    {6, 1, {1, 3, 3, 9, 7, 49}},                // dimension 14
    {6, 13, {1, 1, 1, 15, 21, 21}},             // dimension 15
    {6, 16, {1, 3, 1, 13, 27, 49}},             // dimension 16
    {6, 19, {1, 1, 1, 15, 7, 5}},               // dimension 17
    {6, 22, {1, 3, 1, 15, 13, 25}},             // dimension 18
    {6, 25, {1, 1, 5, 5, 19, 61}},              // dimension 19
    {7, 1, {1, 3, 7, 11, 23, 15, 103}},         // dimension 20
    {7, 4, {1, 3, 7, 13, 13, 15, 69}},          // dimension 21
    {7, 7, {1, 1, 3, 13, 7, 35, 63}},           // dimension 22
    {7, 8, {1, 3, 5, 9, 1, 25, 53}},            // dimension 23
    {7, 14, {1, 3, 1, 13, 9, 35, 107}},         // dimension 24
    {7, 19, {1, 3, 1, 5, 27, 61, 31}},          // dimension 25
    {7, 21, {1, 1, 5, 11, 19, 41, 61}},         // dimension 26
}};

using Directions = std::array<std::array<std::uint32_t, 32>, kMaxSobolDimensions>;

// V[d][k] = m_k 2^(32 - k - 1), Bratley and Fox's recurrence beyond the initial m.
Directions make_directions() {
  Directions v{};
  for (unsigned k = 0; k < 32; ++k) v[0][k] = 1U << (31 - k);
  for (std::size_t d = 1; d < kMaxSobolDimensions; ++d) {
    const DirectionLine& l = kJoeKuo[d - 1];
    for (unsigned k = 0; k < l.s; ++k) v[d][k] = l.m[k] << (31 - k);
    for (unsigned k = l.s; k < 32; ++k) {
      std::uint32_t x = v[d][k - l.s] ^ (v[d][k - l.s] >> l.s);
      for (unsigned j = 1; j < l.s; ++j)
        if ((l.a >> (l.s - 1 - j)) & 1U) x ^= v[d][k - j];
      v[d][k] = x;
    }
  }
  return v;
}

const Directions& directions() {
  static const Directions v = make_directions();
  return v;
}

std::uint32_t reverse_bits(std::uint32_t x) {
  x = ((x >> 1) & 0x55555555U) | ((x & 0x55555555U) << 1);
  x = ((x >> 2) & 0x33333333U) | ((x & 0x33333333U) << 2);
  x = ((x >> 4) & 0x0f0f0f0fU) | ((x & 0x0f0f0f0fU) << 4);
  x = ((x >> 8) & 0x00ff00ffU) | ((x & 0x00ff00ffU) << 8);
  return (x >> 16) | (x << 16);
}

}  // namespace

std::string sampling_name(Sampling s) {
  return s == Sampling::lhs ? "lhs" : "sobol";
}

std::uint32_t sobol_bits(std::uint64_t index, std::size_t dim) {
  if (dim >= kMaxSobolDimensions) throw std::out_of_range("sobol_bits: at most 26 dimensions");
  const auto& v = directions()[dim];
  std::uint64_t g = index ^ (index >> 1);  // Gray code
  std::uint32_t x = 0;
  for (unsigned k = 0; g != 0 && k < 32; ++k, g >>= 1)
    if (g & 1U) x ^= v[k];
  return x;
}

std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed) {
  // In bit-reversed order each step maps bit j to itself xor a function of bits below j (an
  // addition, and x ^= x * c with c even), a nested uniform scramble of the original digits.
  x = reverse_bits(x);
  x += seed;
  x ^= x * 0x6c50b47cU;
  x ^= x * 0xb82f1e52U;
  x ^= x * 0xc7afe638U;
  x ^= x * 0x8d22f6e6U;
  return reverse_bits(x);
}

Permutation::Permutation(std::uint64_t n, std::uint64_t key) : n_(n), key_(key), half_bits_(1) {
  if (n == 0) throw std::invalid_argument("Permutation: n >= 1");
  while ((std::uint64_t{1} << (2 * half_bits_)) < n) ++half_bits_;
}

std::uint64_t Permutation::operator()(std::uint64_t i) const {
  const std::uint64_t mask = (std::uint64_t{1} << half_bits_) - 1;
  std::uint64_t x = i;
  do {  // cycle-walking: a bijection of [0, 4^h) restricted to [0, n) by iterating it
    std::uint64_t left = x >> half_bits_, right = x & mask;
    for (std::uint64_t round = 0; round < 4; ++round) {
      const std::uint64_t f = hash(key_, round, right) & mask;
      const std::uint64_t next = left ^ f;
      left = right;
      right = next;
    }
    x = (left << half_bits_) | right;
  } while (x >= n_);
  return x;
}

Sampler::Sampler(Sampling method, std::size_t dimensions, std::uint64_t points, std::uint64_t seed)
    : method_(method), dims_(dimensions), points_(points), seed_(seed) {
  if (dimensions == 0 || points == 0) throw std::invalid_argument("Sampler: dimensions and points >= 1");
  if (method == Sampling::sobol) {
    if (dimensions > kMaxSobolDimensions) throw std::invalid_argument("Sampler: Sobol has at most 26 dimensions");
    for (std::size_t d = 0; d < dimensions; ++d)
      scramble_.push_back(static_cast<std::uint32_t>(hash(seed, 0x50b01ULL, d) >> 32));
  } else {
    for (std::size_t d = 0; d < dimensions; ++d) perms_.emplace_back(points, hash(seed, 0x1a7eULL, d));
  }
}

std::vector<double> Sampler::point(std::uint64_t i) const {
  std::vector<double> u(dims_);
  if (method_ == Sampling::sobol) {
    for (std::size_t d = 0; d < dims_; ++d) u[d] = owen_scramble(sobol_bits(i, d), scramble_[d]) * 0x1p-32;
  } else {
    for (std::size_t d = 0; d < dims_; ++d) {
      // (24 random bits + 1/2) / 2^24, in (0, 1): pi + u is exact and (pi + u) / N stays below
      // (pi + 1) / N after rounding for N <= 2^28.
      const double offset = (static_cast<double>(hash(seed_, d, i) >> 40) + 0.5) * 0x1p-24;
      u[d] = (static_cast<double>(perms_[d](i)) + offset) / static_cast<double>(points_);
    }
  }
  return u;
}

}  // namespace bikestab::sampling
