#include "core/modes.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bikestab {

std::string_view mode_name(Mode m) {
  switch (m) {
    case Mode::weave: return "weave";
    case Mode::capsize: return "capsize";
    case Mode::castor: return "castor";
    case Mode::oscillatory: return "oscillatory";
    case Mode::stable_real: return "stable-real";
    case Mode::unstable_real: return "unstable-real";
  }
  return "?";
}

namespace {

using LPoly = std::vector<long double>;  // coefficients in u, lowest first

LPoly operator*(const LPoly& a, const LPoly& b) {
  LPoly out(a.size() + b.size() - 1, 0.0L);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) out[i + j] += a[i] * b[j];
  return out;
}

// acc += k u^shift * term
void add_term(LPoly& acc, long double k, int shift, const LPoly& term) {
  if (acc.size() < term.size() + shift) acc.resize(term.size() + shift, 0.0L);
  for (std::size_t i = 0; i < term.size(); ++i) acc[i + shift] += k * term[i];
}

BasicCharPoly<long double> long_char_poly(const Canonical& m) {
  BasicCanonical<long double> ml{m.M.cast<long double>(), m.C1.cast<long double>(), m.K0.cast<long double>(),
                                 m.K2.cast<long double>(), static_cast<long double>(m.g)};
  return char_poly(ml);
}

// Discriminant of a s^4 + b s^3 + c s^2 + d s + e as a polynomial in u = v^2, with b = v alpha,
// d = v beta(u): every term holds b and d together an even number of times.
LPoly discriminant(const BasicCharPoly<long double>& p) {
  const LPoly a = {p.a0}, b = {p.alpha}, c = {p.gamma.c[0], p.gamma.c[1]}, d = {p.beta.c[0], p.beta.c[1]},
              e = {p.epsilon.c[0], p.epsilon.c[1], p.epsilon.c[2]};
  const LPoly a2 = a * a, b2 = b * b, c2 = c * c, d2 = d * d, e2 = e * e;
  LPoly D;
  add_term(D, 256, 0, a2 * a * e2 * e);
  add_term(D, -192, 1, a2 * b * d * e2);
  add_term(D, -128, 0, a2 * c2 * e2);
  add_term(D, 144, 1, a2 * c * d2 * e);
  add_term(D, -27, 2, a2 * d2 * d2);
  add_term(D, 144, 1, a * b2 * c * e2);
  add_term(D, -6, 2, a * b2 * d2 * e);
  add_term(D, -80, 1, a * b * c2 * d * e);
  add_term(D, 18, 2, a * b * c * d2 * d);
  add_term(D, 16, 0, a * c2 * c2 * e);
  add_term(D, -4, 1, a * c2 * c * d2);
  add_term(D, -27, 2, b2 * b2 * e2);
  add_term(D, 18, 2, b2 * b * c * d * e);
  add_term(D, -4, 3, b2 * b * d2 * d);
  add_term(D, -4, 1, b2 * c2 * c * e);
  add_term(D, 1, 2, b2 * c2 * d2);
  return D;
}

struct DoubleRoot {
  double v;
  double s;  // NaN when the meeting roots are not real
};

// Newton on p(s, v) = 0, dp/ds(s, v) = 0 from a start (s0, v0).
DoubleRoot polish_double_root(const BasicCharPoly<long double>& p, double s0, double v0) {
  long double s = s0, v = v0;
  const auto& g = p.gamma.c;
  const auto& b = p.beta.c;
  const auto& e = p.epsilon.c;
  for (int it = 0; it < 40; ++it) {
    const long double u = v * v;
    const long double a0 = p.a0, a1 = v * p.alpha, a2 = g[0] + g[1] * u, a3 = v * (b[0] + b[1] * u),
                      a4 = e[0] + e[1] * u + e[2] * u * u;
    const long double d1 = p.alpha, d2 = 2 * g[1] * v, d3 = b[0] + 3 * b[1] * u,
                      d4 = 2 * e[1] * v + 4 * e[2] * u * v;
    const long double f = (((a0 * s + a1) * s + a2) * s + a3) * s + a4;
    const long double fs = ((4 * a0 * s + 3 * a1) * s + 2 * a2) * s + a3;
    const long double fss = (12 * a0 * s + 6 * a1) * s + 2 * a2;
    const long double fv = ((d1 * s + d2) * s + d3) * s + d4;
    const long double fsv = (3 * d1 * s + 2 * d2) * s + d3;
    // [fs fv; fss fsv] [ds dv] = [f fs]
    const long double det = fs * fsv - fv * fss;
    if (det == 0) break;
    const long double ds = (f * fsv - fv * fs) / det;
    const long double dv = (fs * fs - fss * f) / det;
    s -= ds;
    v -= dv;
    if (!(std::isfinite(s) && std::isfinite(v))) return {v0, std::numeric_limits<double>::quiet_NaN()};
    if (std::abs(dv) <= 1e-17L * std::abs(v) && std::abs(ds) <= 1e-17L * (1 + std::abs(s))) break;
  }
  if (!(v > 0) || std::abs(v - v0) > 1e-3 * (1 + v0)) return {v0, std::numeric_limits<double>::quiet_NaN()};
  return {static_cast<double>(v), static_cast<double>(s)};
}

// Start for the double root at v: the mean of the two closest real roots.
double closest_real_pair(const QuarticRoots& r) {
  double best = std::numeric_limits<double>::infinity(), s = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const double gap = std::abs(r.s[i] - r.s[j]);
      if (gap < best) {
        best = gap;
        s = 0.5 * (r.s[i].real() + r.s[j].real());
      }
    }
  return s;
}

// Rank (0..2) of a double root s_d among the four roots at speed v: how many of the other two
// roots lie below it. nullopt when the other two are complex.
std::optional<int> double_root_rank(const BasicCharPoly<long double>& p, double v, double s_d) {
  if (!std::isfinite(s_d)) return std::nullopt;
  const auto a = p.at(static_cast<long double>(v));
  // p / (s - s_d)^2 = c0 s^2 + c1 s + c2
  const long double sd = s_d;
  const long double c0 = a[0], c1 = a[1] + 2 * sd * c0, c2 = a[2] + 2 * sd * c1 - sd * sd * c0;
  const long double disc = c1 * c1 - 4 * c0 * c2;
  if (disc < 0) return std::nullopt;
  const long double sq = std::sqrt(disc);
  const long double r1 = (-c1 - sq) / (2 * c0), r2 = (-c1 + sq) / (2 * c0);
  return static_cast<int>(r1 < sd) + static_cast<int>(r2 < sd);
}

std::array<double, 5> to_double(const std::array<long double, 5>& a) {
  return {static_cast<double>(a[0]), static_cast<double>(a[1]), static_cast<double>(a[2]),
          static_cast<double>(a[3]), static_cast<double>(a[4])};
}

std::array<Mode, 4> labels(const QuarticRoots& r, const ModeStructure* structure, double v) {
  std::array<Mode, 4> out{};
  if (r.pairs == 2) {
    out.fill(Mode::oscillatory);
    return out;
  }
  if (r.pairs == 1) {
    out = {Mode::weave, Mode::weave, Mode::castor, Mode::capsize};  // reals stored ascending
    return out;
  }
  std::optional<int> rank;
  if (structure) {
    const auto& segs = structure->segments;
    // The segment holding v, then the nearest four-real one with a known rank.
    std::size_t k = 0;
    while (k + 1 < segs.size() && v >= segs[k].to) ++k;
    if (!segs.empty()) {
      if (segs[k].pairs == 0) {
        rank = segs[k].weave_rank;
      } else {
        const bool below = k > 0 && segs[k - 1].pairs == 0 && segs[k - 1].weave_rank;
        const bool above = k + 1 < segs.size() && segs[k + 1].pairs == 0 && segs[k + 1].weave_rank;
        if (below && (!above || v - segs[k].from <= segs[k].to - v)) rank = segs[k - 1].weave_rank;
        else if (above) rank = segs[k + 1].weave_rank;
      }
    }
  }
  if (!rank) {
    for (int i = 0; i < 4; ++i) out[i] = r.s[i].real() < 0 ? Mode::stable_real : Mode::unstable_real;
    return out;
  }
  int others = 0;
  for (int i = 0; i < 4; ++i) {
    if (i == *rank || i == *rank + 1) out[i] = Mode::weave;
    else out[i] = (others++ == 0) ? Mode::castor : Mode::capsize;
  }
  return out;
}

// Null vector of M s^2 + v C1 s + K, scaled so that its larger component is 1.
void eigenvector(const Canonical& m, double v, std::complex<double> s, std::complex<double>& lean,
                 std::complex<double>& steer) {
  using C = std::complex<double>;
  C P[2][2];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      P[i][j] = m.M(i, j) * s * s + v * m.C1(i, j) * s + (m.g * m.K0(i, j) + v * v * m.K2(i, j));
  C x0 = -P[0][1], x1 = P[0][0];
  const C y0 = P[1][1], y1 = -P[1][0];
  if (std::norm(y0) + std::norm(y1) > std::norm(x0) + std::norm(x1)) {
    x0 = y0;
    x1 = y1;
  }
  const C scale = std::abs(x0) >= std::abs(x1) ? x0 : x1;
  if (scale == C(0)) {  // P(s) = 0: every direction is an eigenvector
    lean = 1;
    steer = 0;
    return;
  }
  lean = x0 / scale;
  steer = x1 / scale;
}

}  // namespace

ModeStructure mode_structure(const Canonical& m) {
  const auto pl = long_char_poly(m);
  const LPoly D = discriminant(pl);
  ModeStructure out;

  // Candidate speeds: positive roots of the discriminant in u, polished on the double root.
  std::vector<long double> Dc = D;
  while (!Dc.empty() && Dc.back() == 0) Dc.pop_back();
  std::vector<DoubleRoot> meets;
  if (Dc.size() > 1) {
    for (long double u : real_roots(Dc, 0.0L, root_bound(Dc))) {
      if (!(u > 0)) continue;
      const double v0 = std::sqrt(static_cast<double>(u));
      const auto r = quartic_roots(to_double(pl.at(v0)));
      meets.push_back(polish_double_root(pl, closest_real_pair(r), v0));
    }
  }
  std::sort(meets.begin(), meets.end(), [](auto& x, auto& y) { return x.v < y.v; });

  auto pairs_at = [&](double v) { return quartic_roots(to_double(pl.at(v))).pairs; };
  const DoubleRoot none{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()};
  double from = 0;
  std::vector<DoubleRoot> edges;  // the meeting between segments[i] and segments[i+1]
  for (std::size_t i = 0; i <= meets.size(); ++i) {
    const double to = i < meets.size() ? meets[i].v : std::numeric_limits<double>::infinity();
    if (!(to > from)) continue;
    const double probe = std::isfinite(to) ? 0.5 * (from + to) : 2 * from + 1;
    const int pairs = pairs_at(probe);
    if (!out.segments.empty() && out.segments.back().pairs == pairs) {
      out.segments.back().to = to;  // a meeting that changes nothing (tangency, complex roots)
      edges.back() = i < meets.size() ? meets[i] : none;
    } else {
      out.segments.push_back({from, to, pairs, std::nullopt});
      edges.push_back(i < meets.size() ? meets[i] : none);
    }
    from = to;
  }

  // Ranks of the weave pair in four-real segments, from the neighbouring birth (prefer above).
  auto rank_at_edge = [&](std::size_t e) -> std::optional<int> {
    if (e >= edges.size() || !std::isfinite(edges[e].v)) return std::nullopt;
    return double_root_rank(pl, edges[e].v, edges[e].s);
  };
  for (std::size_t k = 0; k < out.segments.size(); ++k) {
    auto& seg = out.segments[k];
    if (seg.pairs != 0) continue;
    const bool above = k + 1 < out.segments.size() && out.segments[k + 1].pairs == 1;
    const bool below = k > 0 && out.segments[k - 1].pairs == 1;
    if (above) seg.weave_rank = rank_at_edge(k);
    if (!seg.weave_rank && below) seg.weave_rank = rank_at_edge(k - 1);
    if (above && !out.weave_birth_speed && std::isfinite(edges[k].s)) {
      out.weave_birth_speed = edges[k].v;
      out.weave_birth_root = edges[k].s;
    }
  }
  return out;
}

EigenResult eigen_at(const Canonical& m, double v, const ModeStructure* structure) {
  return eigen_at(m, char_poly(m), v, structure);
}

EigenResult eigen_at(const Canonical& m, const CharPoly& p, double v, const ModeStructure* structure) {
  const QuarticRoots r = quartic_roots(p.at(v));
  std::optional<ModeStructure> computed;
  if (r.pairs == 0 && !structure) {
    computed = mode_structure(m);
    structure = &*computed;
  }
  const auto mode = labels(r, structure, v);
  EigenResult out;
  out.speed = v;
  out.stable = true;
  for (int i = 0; i < 4; ++i) {
    auto& e = out.modes[i];
    e.s = r.s[i];
    e.mode = mode[i];
    eigenvector(m, v, e.s, e.lean, e.steer);
    if (!(e.s.real() < 0)) out.stable = false;
  }
  std::sort(out.modes.begin(), out.modes.end(), [](const Eigenpair& x, const Eigenpair& y) {
    if (x.mode != y.mode) return x.mode < y.mode;
    if (x.s.imag() != y.s.imag()) return x.s.imag() > y.s.imag();
    return x.s.real() > y.s.real();
  });
  return out;
}

}  // namespace bikestab
