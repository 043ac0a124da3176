// Polynomial root finders used by the engine.
//
// quartic_roots: the four roots of a real quartic (Ferrari's factorisation into two real
//   quadratics through the largest root of the resolvent cubic, then Newton polishing of every
//   root on the original polynomial). Real roots come back with im exactly 0 and complex roots
//   as exact conjugate pairs, so the number of oscillatory pairs is never ambiguous.
// real_roots: every real root of a real polynomial inside [lo, hi], without a grid: the roots
//   of p lie between consecutive roots of p' (Rolle), so the roots of the derivatives, found
//   recursively, split [lo, hi] into pieces where p is monotone; each piece holds at most one
//   root, found by safeguarded Newton-bisection.
#pragma once

#include <array>
#include <complex>
#include <vector>

namespace bikestab {

struct QuarticRoots {
  std::array<std::complex<double>, 4> s;
  int pairs = 0;  // number of complex-conjugate pairs, stored first: s[0], s[1] = conj(s[0]), ...
};

// Roots of a[0] s^4 + a[1] s^3 + a[2] s^2 + a[3] s + a[4], a[0] != 0.
QuarticRoots quartic_roots(const std::array<double, 5>& a);

// Real roots in [lo, hi] of c[0] + c[1] x + ... + c[n] x^n, ascending, n <= 8. Trailing exact
// zeros of c are dropped; a polynomial that is identically zero has no roots reported.
std::vector<long double> real_roots(std::vector<long double> c, long double lo, long double hi);
// In double; rel_tol > 0 stops each root at that relative accuracy (for starting values).
std::vector<double> real_roots(std::vector<double> c, double lo, double hi, double rel_tol = 0);

// Upper bound on the modulus of every root (Cauchy); c must have a non-zero last entry.
long double root_bound(const std::vector<long double>& c);

}  // namespace bikestab
