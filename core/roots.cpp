#include "core/roots.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace bikestab {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Largest real root of m^3 + A m^2 + B m + C.
double largest_cubic_root(double A, double B, double C) {
  const double P = B - A * A / 3;
  const double Q = 2 * A * A * A / 27 - A * B / 3 + C;
  const double D = Q * Q / 4 + P * P * P / 27;
  double t;
  if (D > 0) {
    const double sq = std::sqrt(D);
    const double u = std::cbrt(Q > 0 ? -Q / 2 - sq : -Q / 2 + sq);
    t = (u != 0) ? u - P / (3 * u) : 0.0;
  } else if (P < 0) {
    const double r = std::sqrt(-P / 3);
    const double arg = std::clamp(-Q / (2 * r * r * r), -1.0, 1.0);
    t = 2 * r * std::cos(std::acos(arg) / 3);
  } else {
    t = 0;
  }
  double m = t - A / 3;
  // Newton polish on the undepressed cubic.
  for (int it = 0; it < 4; ++it) {
    const double f = ((m + A) * m + B) * m + C;
    const double df = (3 * m + 2 * A) * m + B;
    if (df == 0) break;
    const double step = f / df;
    m -= step;
    if (std::abs(step) <= 4 * kEps * std::abs(m)) break;
  }
  return m;
}

// Newton polishing on the quartic; a step is kept only when it lowers |p|.
double polish(const std::array<double, 5>& a, double x) {
  auto eval = [&](double z, double& f, double& df) {
    f = a[0];
    df = 0;
    for (int i = 1; i < 5; ++i) {
      df = df * z + f;
      f = f * z + a[i];
    }
  };
  double f, df;
  eval(x, f, df);
  for (int it = 0; it < 6 && f != 0 && df != 0; ++it) {
    const double step = f / df;
    const double next = x - step;
    double fn, dfn;
    eval(next, fn, dfn);
    if (!(std::abs(fn) < std::abs(f))) break;
    x = next;
    f = fn;
    df = dfn;
    if (std::abs(step) <= kEps * std::abs(x)) break;
  }
  return x;
}

// The same for a complex root, in plain arithmetic (std::complex's operators guard against
// infinities and NaNs on every call, which this hot path does not need).
std::complex<double> polish(const std::array<double, 5>& a, std::complex<double> z0) {
  double zr = z0.real(), zi = z0.imag();
  auto eval = [&](double xr, double xi, double& fr, double& fi, double& dr, double& di) {
    fr = a[0];
    fi = 0;
    dr = 0;
    di = 0;
    for (int i = 1; i < 5; ++i) {
      const double ndr = dr * xr - di * xi + fr, ndi = dr * xi + di * xr + fi;
      const double nfr = fr * xr - fi * xi + a[i], nfi = fr * xi + fi * xr;
      dr = ndr;
      di = ndi;
      fr = nfr;
      fi = nfi;
    }
  };
  double fr, fi, dr, di;
  eval(zr, zi, fr, fi, dr, di);
  for (int it = 0; it < 6; ++it) {
    const double den = dr * dr + di * di;
    const double f2 = fr * fr + fi * fi;
    if (den == 0 || f2 == 0) break;
    const double sr = (fr * dr + fi * di) / den, si = (fi * dr - fr * di) / den;  // f / f'
    const double nr = zr - sr, ni = zi - si;
    double gr, gi, er, ei;
    eval(nr, ni, gr, gi, er, ei);
    if (!(gr * gr + gi * gi < f2)) break;
    zr = nr;
    zi = ni;
    fr = gr;
    fi = gi;
    dr = er;
    di = ei;
    if (sr * sr + si * si <= kEps * kEps * (zr * zr + zi * zi)) break;
  }
  return {zr, zi};
}

// Roots of y^2 + P y + Q appended to out (shifted by `shift`), reals or one conjugate pair.
void quadratic(double P, double Q, double shift, const std::array<double, 5>& a, QuarticRoots& out,
               std::array<double, 4>& reals, int& nreal) {
  const double disc = P * P - 4 * Q;
  if (disc >= 0) {
    const double sq = std::sqrt(disc);
    const double t = -0.5 * (P + (P >= 0 ? sq : -sq));
    const double y1 = t;
    const double y2 = (t != 0) ? Q / t : 0.0;
    reals[nreal++] = polish(a, y1 + shift);
    reals[nreal++] = polish(a, y2 + shift);
  } else {
    std::complex<double> z(-P / 2 + shift, std::sqrt(-disc) / 2);
    z = polish(a, z);
    if (z.imag() == 0) {  // polishing landed on the real axis: a double real root
      reals[nreal++] = z.real();
      reals[nreal++] = z.real();
      return;
    }
    const int k = 2 * out.pairs++;
    out.s[k] = std::complex<double>(z.real(), std::abs(z.imag()));
    out.s[k + 1] = std::conj(out.s[k]);
  }
}

}  // namespace

QuarticRoots quartic_roots(const std::array<double, 5>& a) {
  const double b = a[1] / a[0], c = a[2] / a[0], d = a[3] / a[0], e = a[4] / a[0];
  // Depressed quartic y^4 + p y^2 + q y + r, s = y - b/4.
  const double shift = -b / 4;
  const double b2 = b * b;
  const double p = c - 3 * b2 / 8;
  const double q = d - b * c / 2 + b2 * b / 8;
  const double r = e - b * d / 4 + b2 * c / 16 - 3 * b2 * b2 / 256;

  QuarticRoots out;
  std::array<double, 4> reals{};
  int nreal = 0;
  const double m = (q != 0) ? largest_cubic_root(p, p * p / 4 - r, -q * q / 8) : 0.0;
  if (m > 0) {
    // (y^2 - s y + p/2 + m + q/(2s)) (y^2 + s y + p/2 + m - q/(2s)), s = sqrt(2m).
    const double s = std::sqrt(2 * m);
    quadratic(-s, p / 2 + m + q / (2 * s), shift, a, out, reals, nreal);
    quadratic(s, p / 2 + m - q / (2 * s), shift, a, out, reals, nreal);
  } else {
    // Biquadratic in y: z^2 + p z + r with z = y^2.
    const std::complex<double> disc = std::sqrt(std::complex<double>(p * p - 4 * r, 0));
    for (const std::complex<double> z : {(-p + disc) / 2.0, (-p - disc) / 2.0}) {
      const std::complex<double> y = std::sqrt(z);
      if (z.imag() == 0 && z.real() >= 0) {
        reals[nreal++] = polish(a, y.real() + shift);
        reals[nreal++] = polish(a, -y.real() + shift);
      } else {
        // y^2 = z gives y and -y; for a real quartic the pairs are conj(y) and -conj(y).
        for (const std::complex<double> root : {y + shift, -y + shift}) {
          const std::complex<double> pz = polish(a, root);
          if (pz.imag() > 0 || (pz.imag() == 0 && root.imag() > 0)) {
            if (pz.imag() == 0) {
              reals[nreal++] = pz.real();
              reals[nreal++] = pz.real();
            } else {
              const int k = 2 * out.pairs++;
              out.s[k] = pz;
              out.s[k + 1] = std::conj(pz);
            }
          }
        }
      }
    }
  }
  // Insertion sort of the (at most four) real roots, ascending.
  for (int i = 1; i < nreal; ++i)
    for (int j = i; j > 0 && reals[j] < reals[j - 1]; --j) std::swap(reals[j], reals[j - 1]);
  for (int i = 0; i < nreal && 2 * out.pairs + i < 4; ++i) out.s[2 * out.pairs + i] = reals[i];
  return out;
}

long double root_bound(const std::vector<long double>& c) {
  // Fujiwara: |x| <= 2 max_k |c[n-k] / c[n]|^(1/k) (the constant term's share halved).
  // A root exactly on the bound is possible, so the bound is widened by 1%.
  const std::size_t n = c.size() - 1;
  const long double lead = std::abs(c.back());
  long double m = 0;
  for (std::size_t k = 1; k <= n; ++k) {
    long double ratio = std::abs(c[n - k]) / lead;
    if (k == n) ratio /= 2;
    if (ratio > 0) m = std::max(m, static_cast<long double>(std::pow(static_cast<double>(ratio), 1.0 / static_cast<double>(k))));
  }
  return 2 * m * 1.01L;  // the bound is attained (degree 1): keep rounding off the edge
}

namespace {

// Fixed-capacity polynomial for the recursion (no allocation): degree <= kMaxDegree.
constexpr int kMaxDegree = 8;
template <class T>
struct Poly {
  std::array<T, kMaxDegree + 1> c{};
  int n = 0;  // degree + 1
};
template <class T>
struct Roots {
  std::array<T, kMaxDegree> x{};
  int n = 0;
};

template <class T>
T horner(const Poly<T>& p, T x) {
  T acc = p.c[p.n - 1];
  for (int i = p.n - 2; i >= 0; --i) acc = acc * x + p.c[i];
  return acc;
}

// Bisection point of [lo, hi]: geometric on wide positive brackets, so that a bound of 1e6
// against a root of 10 costs a few halvings of the exponent, not of the value.
template <class T>
T split(T lo, T hi) {
  if (lo > 0 && hi > 8 * lo) return std::sqrt(lo * hi);
  return T(0.5) * (lo + hi);
}

// The one root of a monotone polynomial inside [lo, hi] whose ends have opposite signs:
// Newton, safeguarded by bisection.
template <class T>
T bracketed_root(const Poly<T>& p, const Poly<T>& dp, T lo, T hi, T flo, T tol) {
  T x = split(lo, hi);
  for (int it = 0; it < 200; ++it) {
    const T f = horner(p, x);
    if (f == 0) return x;
    if ((f < 0) == (flo < 0)) lo = x;
    else hi = x;
    const T df = horner(dp, x);
    T next = (df != 0) ? x - f / df : split(lo, hi);
    if (!(next > lo && next < hi)) next = split(lo, hi);
    if (std::abs(next - x) <= tol * std::abs(x) || next == x)
      return next;
    x = next;
  }
  return x;
}

template <class T>
Roots<T> roots_in(Poly<T> p, T lo, T hi, T tol) {
  while (p.n > 0 && p.c[p.n - 1] == 0) --p.n;
  Roots<T> out;
  if (p.n <= 1) return out;
  auto keep = [&](T x) {
    if (x >= lo && x <= hi) out.x[out.n++] = x;
  };
  if (p.n == 2) {
    keep(-p.c[0] / p.c[1]);
    return out;
  }
  if (p.n == 3) {
    // c2 x^2 + c1 x + c0 without cancellation: q = -(c1 + sign(c1) sqrt(disc)) / 2, roots q/c2, c0/q.
    const T disc = p.c[1] * p.c[1] - 4 * p.c[2] * p.c[0];
    if (disc < 0) return out;
    const T sq = std::sqrt(disc);
    const T q = -T(0.5) * (p.c[1] + (p.c[1] >= 0 ? sq : -sq));
    T x1 = q / p.c[2], x2 = (q != 0) ? p.c[0] / q : x1;
    if (x2 < x1) std::swap(x1, x2);
    keep(x1);
    if (x2 != x1) keep(x2);
    return out;
  }
  Poly<T> dp;
  dp.n = p.n - 1;
  for (int i = 1; i < p.n; ++i) dp.c[i - 1] = p.c[i] * static_cast<T>(i);

  // Pieces of monotonicity: lo, the derivative's roots inside, hi.
  std::array<T, kMaxDegree + 2> knots{};
  int nk = 0;
  knots[nk++] = lo;
  const Roots<T> inner = roots_in(dp, lo, hi, tol);
  for (int i = 0; i < inner.n; ++i)
    if (inner.x[i] > knots[nk - 1]) knots[nk++] = inner.x[i];
  if (hi > knots[nk - 1]) knots[nk++] = hi;

  T fprev = horner(p, knots[0]);
  if (fprev == 0) out.x[out.n++] = knots[0];
  for (int i = 1; i < nk; ++i) {
    const T f = horner(p, knots[i]);
    if (f == 0) {
      if (out.n == 0 || out.x[out.n - 1] != knots[i]) out.x[out.n++] = knots[i];
    } else if (fprev != 0 && (f < 0) != (fprev < 0)) {
      out.x[out.n++] = bracketed_root(p, dp, knots[i - 1], knots[i], fprev, tol);
    }
    fprev = f;
  }
  return out;
}

template <class T>
std::vector<T> real_roots_of(std::vector<T> c, T lo, T hi, T tol) {
  while (!c.empty() && c.back() == 0) c.pop_back();
  if (c.size() > kMaxDegree + 1) throw std::invalid_argument("real_roots: degree above 8");
  Poly<T> p;
  p.n = static_cast<int>(c.size());
  std::copy(c.begin(), c.end(), p.c.begin());
  const Roots<T> r = roots_in(p, lo, hi, std::max(tol, 2 * std::numeric_limits<T>::epsilon()));
  return std::vector<T>(r.x.begin(), r.x.begin() + r.n);
}

}  // namespace

std::vector<long double> real_roots(std::vector<long double> c, long double lo, long double hi) {
  return real_roots_of(std::move(c), lo, hi, 0.0L);
}
std::vector<double> real_roots(std::vector<double> c, double lo, double hi, double rel_tol) {
  return real_roots_of(std::move(c), lo, hi, rel_tol);
}

}  // namespace bikestab
