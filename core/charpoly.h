// The characteristic polynomial det(M s^2 + v C1 s + g K0 + v^2 K2) as polynomials in v.
//
//   p(s, v) = a0 s^4 + a1 s^3 + a2 s^2 + a3 s + a4, with, writing u = v^2,
//   a0 = det M,  a1 = v alpha,  a2 = gamma(u),  a3 = v beta(u),  a4 = epsilon(u),
// gamma and beta of degree 1 in u, epsilon of degree 2. The Hurwitz determinant
//   H3 = a1 a2 a3 - a0 a3^2 - a1^2 a4 = u R(u),  R(u) = alpha gamma beta - a0 beta^2 - alpha^2 epsilon,
// is of degree 2 in u. So every Routh-Hurwitz boundary is a root of a polynomial of degree <= 2
// in u: the bands are exact.
#pragma once

#include <array>

#include "core/canonical.h"

namespace bikestab {

// Polynomial in u, coefficients lowest degree first.
template <class T, int N>
struct UPoly {
  std::array<T, N + 1> c{};
  T operator()(const T& u) const {
    T acc = c[N];
    for (int i = N - 1; i >= 0; --i) acc = acc * u + c[i];
    return acc;
  }
};

template <class T>
struct BasicCharPoly {
  T a0;
  T alpha;
  UPoly<T, 1> gamma;
  UPoly<T, 1> beta;
  UPoly<T, 2> epsilon;

  // R(u) = H3 / u, of degree 2.
  UPoly<T, 2> hurwitz() const {
    // alpha gamma beta - a0 beta^2 - alpha^2 epsilon, expanded in u.
    UPoly<T, 2> r;
    const auto& g = gamma.c;
    const auto& b = beta.c;
    const auto& e = epsilon.c;
    r.c[0] = alpha * g[0] * b[0] - a0 * b[0] * b[0] - alpha * alpha * e[0];
    r.c[1] = alpha * (g[0] * b[1] + g[1] * b[0]) - T(2) * a0 * b[0] * b[1] - alpha * alpha * e[1];
    r.c[2] = alpha * g[1] * b[1] - a0 * b[1] * b[1] - alpha * alpha * e[2];
    return r;
  }

  // a0..a4 at speed v.
  std::array<T, 5> at(const T& v) const {
    const T u = v * v;
    return {a0, v * alpha, gamma(u), v * beta(u), epsilon(u)};
  }
};
using CharPoly = BasicCharPoly<double>;

namespace detail {
// cross(X, Y) = X11 Y22 - X12 Y21; the determinant is cross(X, X), and the s^k coefficient of
// det(sum_i X_i s^i) is the sum of cross(X_i, X_j) over i + j = k.
template <class T>
T cross(const Mat2<T>& X, const Mat2<T>& Y) {
  return X(0, 0) * Y(1, 1) - X(0, 1) * Y(1, 0);
}
template <class T>
T sym(const Mat2<T>& X, const Mat2<T>& Y) {
  return cross(X, Y) + cross(Y, X);
}
}  // namespace detail

template <class T>
BasicCharPoly<T> char_poly(const BasicCanonical<T>& m) {
  using detail::cross;
  using detail::sym;
  const Mat2<T> K0g = m.K0 * m.g;
  BasicCharPoly<T> p;
  p.a0 = cross(m.M, m.M);
  p.alpha = sym(m.M, m.C1);
  p.gamma.c = {sym(m.M, K0g), sym(m.M, m.K2) + cross(m.C1, m.C1)};
  p.beta.c = {sym(m.C1, K0g), sym(m.C1, m.K2)};
  p.epsilon.c = {cross(K0g, K0g), sym(K0g, m.K2), cross(m.K2, m.K2)};
  return p;
}

}  // namespace bikestab
