// The polynomial root finders on polynomials built from known roots.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/roots.h"

namespace bikestab {
namespace {

using C = std::complex<double>;

std::array<double, 5> from_roots(const std::array<C, 4>& r) {
  // (s - r0)(s - r1)(s - r2)(s - r3), real when the complex roots come in conjugate pairs.
  std::array<C, 5> c = {1, 0, 0, 0, 0};
  for (int k = 0; k < 4; ++k)
    for (int i = k + 1; i >= 1; --i) c[i] -= r[k] * c[i - 1];
  return {c[0].real(), c[1].real(), c[2].real(), c[3].real(), c[4].real()};
}

void expect_roots(const std::array<C, 4>& want, double tol) {
  const QuarticRoots got = quartic_roots(from_roots(want));
  std::vector<C> rest(want.begin(), want.end());
  for (const C& z : got.s) {
    auto it = std::min_element(rest.begin(), rest.end(), [&](C a, C b) { return std::abs(a - z) < std::abs(b - z); });
    EXPECT_LT(std::abs(*it - z), tol * std::max(1.0, std::abs(*it))) << z << " vs " << *it;
    rest.erase(it);
  }
  int pairs = 0;
  for (const C& z : want) pairs += z.imag() > 0;
  EXPECT_EQ(got.pairs, pairs);
  for (int i = 0; i < got.pairs; ++i) EXPECT_EQ(got.s[2 * i + 1], std::conj(got.s[2 * i]));
  for (int i = 2 * got.pairs; i < 4; ++i) EXPECT_EQ(got.s[i].imag(), 0);
}

TEST(Quartic, FourRealRoots) { expect_roots({C(-5.5), C(-3.1), C(3.1), C(5.5)}, 1e-14); }
TEST(Quartic, OnePairTwoReals) { expect_roots({C(-0.7, 4.4), C(-0.7, -4.4), C(-14.0), C(-0.32)}, 1e-14); }
TEST(Quartic, TwoPairs) { expect_roots({C(1, 2), C(1, -2), C(-3, 0.5), C(-3, -0.5)}, 1e-14); }
TEST(Quartic, PureImaginaryPairAndZeroRoot) { expect_roots({C(0, 3.4), C(0, -3.4), C(0), C(-18)}, 1e-14); }
TEST(Quartic, BiquadraticSymmetricRoots) { expect_roots({C(-2), C(2), C(0, 1), C(0, -1)}, 1e-14); }
TEST(Quartic, WidelySeparatedMagnitudes) { expect_roots({C(-1e3), C(-1e-3), C(0.5, 1), C(0.5, -1)}, 1e-12); }
// A double root is conditioned like sqrt(eps): ~1e-8 is what any solver can give.
TEST(Quartic, DoubleRealRoot) { expect_roots({C(3.78), C(3.78), C(-3), C(-7)}, 1e-7); }

TEST(Quartic, RandomRootSetsAgainstConstruction) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-20, 20);
  for (int t = 0; t < 2000; ++t) {
    std::array<C, 4> r;
    switch (t % 3) {
      case 0: r = {C(u(rng)), C(u(rng)), C(u(rng)), C(u(rng))}; break;
      case 1: {
        const double a = u(rng), b = std::abs(u(rng)) + 0.1;
        r = {C(a, b), C(a, -b), C(u(rng)), C(u(rng))};
        break;
      }
      default: {
        const double a = u(rng), b = std::abs(u(rng)) + 0.1, c = u(rng), d = std::abs(u(rng)) + 0.1;
        r = {C(a, b), C(a, -b), C(c, d), C(c, -d)};
      }
    }
    // Skip near-coincident roots (ill-conditioned by nature).
    bool close = false;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) close |= std::abs(r[i] - r[j]) < 0.05;
    if (close) continue;
    expect_roots(r, 1e-10);
  }
}

TEST(RealRoots, FindsEveryRootInsideTheIntervalWithoutAGrid) {
  // (x - 0.5)(x - 1)(x - 1.001)(x + 2)(x - 7)
  std::vector<long double> c = {1};
  for (long double r : {0.5L, 1.0L, 1.001L, -2.0L, 7.0L}) {
    std::vector<long double> next(c.size() + 1, 0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      next[i + 1] += c[i];
      next[i] -= r * c[i];
    }
    c = next;
  }
  const auto roots = real_roots(c, 0.0L, 10.0L);  // long double
  ASSERT_EQ(roots.size(), 4u);
  const long double want[] = {0.5L, 1.0L, 1.001L, 7.0L};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(static_cast<double>(roots[i]), static_cast<double>(want[i]), 1e-15);
}

TEST(RealRoots, QuadraticWithoutRealRootsAndLinearAndConstant) {
  using L = std::vector<long double>;
  EXPECT_TRUE(real_roots(L{1, 0, 1}, -10.0L, 10.0L).empty());
  const auto lin = real_roots(L{-3, 2}, 0.0L, 10.0L);
  ASSERT_EQ(lin.size(), 1u);
  EXPECT_EQ(lin[0], 1.5L);
  EXPECT_TRUE(real_roots(L{4}, 0.0L, 10.0L).empty());
  EXPECT_TRUE(real_roots(L{0, 0, 0}, 0.0L, 10.0L).empty());
  EXPECT_GE(root_bound(L{-6, 1, 1}), 3.0L);  // roots 2 and -3
  // Fujiwara's bound is attained by a linear polynomial: the root on the bound is still found.
  const L linear = {-3, 2};
  EXPECT_EQ(real_roots(linear, 0.0L, root_bound(linear)).size(), 1u);
  // The double-precision variant on the same polynomial.
  const auto d = real_roots(std::vector<double>{-6, 1, 1}, -10.0, 10.0);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_DOUBLE_EQ(d[0], -3.0);
  EXPECT_DOUBLE_EQ(d[1], 2.0);
}

}  // namespace
}  // namespace bikestab
