#include "core/modes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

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

// A polynomial in u of degree <= 6, coefficients lowest first (fixed size: no allocation).
struct LPoly {
  std::array<long double, 7> c{};
  int n = 0;  // degree + 1
  LPoly() = default;
  LPoly(std::initializer_list<long double> init) : n(static_cast<int>(init.size())) {
    std::copy(init.begin(), init.end(), c.begin());
  }
};

LPoly operator*(const LPoly& a, const LPoly& b) {
  LPoly out;
  out.n = a.n + b.n - 1;
  for (int i = 0; i < a.n; ++i)
    for (int j = 0; j < b.n; ++j) out.c[i + j] += a.c[i] * b.c[j];
  return out;
}

// acc += k u^shift * term
void add_term(LPoly& acc, long double k, int shift, const LPoly& term) {
  acc.n = std::max(acc.n, term.n + shift);
  for (int i = 0; i < term.n; ++i) acc.c[i + shift] += k * term.c[i];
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

long double eval(const LPoly& p, long double u) {
  long double acc = 0;
  for (int i = p.n - 1; i >= 0; --i) acc = acc * u + p.c[i];
  return acc;
}

// Number of complex pairs at speed v from the signs of the discriminant D and of the quartic's
// P = 8ac - 3b^2 and D2 = 64a^3e - 16a^2c^2 + 16ab^2c - 16a^2bd - 3b^4: D < 0 one pair; D > 0
// four real roots when P < 0 and D2 < 0, else two pairs.
int pair_count(const BasicCharPoly<long double>& p, const LPoly& disc, double v) {
  const long double D = eval(disc, static_cast<long double>(v) * v);
  if (D < 0) return 1;
  const auto a = p.at(static_cast<long double>(v));
  const long double P = 8 * a[0] * a[2] - 3 * a[1] * a[1];
  const long double D2 = 64 * a[0] * a[0] * a[0] * a[4] - 16 * a[0] * a[0] * a[2] * a[2] +
                         16 * a[0] * a[1] * a[1] * a[2] - 16 * a[0] * a[0] * a[1] * a[3] - 3 * a[1] * a[1] * a[1] * a[1];
  return (P < 0 && D2 < 0) ? 0 : 2;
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
    if (std::abs(dv) <= 1e-16L * std::abs(v) && std::abs(ds) <= 1e-16L * (1 + std::abs(s))) break;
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

// Rank (0..2) of a double root s_d among the real roots at speed v: how many of the other two
// roots are real and lie below it (0 when the other two are a complex pair).
std::optional<int> double_root_rank(const BasicCharPoly<long double>& p, double v, double s_d) {
  if (!std::isfinite(s_d)) return std::nullopt;
  const auto a = p.at(static_cast<long double>(v));
  // p / (s - s_d)^2 = c0 s^2 + c1 s + c2
  const long double sd = s_d;
  const long double c0 = a[0], c1 = a[1] + 2 * sd * c0, c2 = a[2] + 2 * sd * c1 - sd * sd * c0;
  const long double disc = c1 * c1 - 4 * c0 * c2;
  if (disc < 0) return 0;
  const long double sq = std::sqrt(disc);
  const long double r1 = (-c1 - sq) / (2 * c0), r2 = (-c1 + sq) / (2 * c0);
  return static_cast<int>(r1 < sd) + static_cast<int>(r2 < sd);
}

std::array<double, 5> to_double(const std::array<long double, 5>& a) {
  return {static_cast<double>(a[0]), static_cast<double>(a[1]), static_cast<double>(a[2]),
          static_cast<double>(a[3]), static_cast<double>(a[4])};
}

std::array<Mode, 4> fallback_labels(const std::array<std::complex<double>, 4>& s) {
  std::array<Mode, 4> out{};
  for (int i = 0; i < 4; ++i)
    out[i] = s[i].imag() != 0 ? Mode::oscillatory : (s[i].real() < 0 ? Mode::stable_real : Mode::unstable_real);
  return out;
}

QuarticRoots roots_at(const BasicCharPoly<long double>& p, double v) { return quartic_roots(to_double(p.at(v))); }

// Follows the two upper roots of a two-pair segment from (v0, z0) to v1 by small steps,
// matching by nearness; returns the upper roots at v1 in the order of z0.
std::array<std::complex<double>, 2> follow_pairs(const BasicCharPoly<long double>& p, double v0,
                                                  std::array<std::complex<double>, 2> z, double v1) {
  constexpr int kSteps = 200;
  for (int k = 1; k <= kSteps; ++k) {
    const double v = v0 + (v1 - v0) * k / kSteps;
    const QuarticRoots r = roots_at(p, v);
    if (r.pairs != 2) continue;  // at an edge, by round-off
    const auto a = r.s[0], b = r.s[2];
    if (std::abs(a - z[0]) + std::abs(b - z[1]) <= std::abs(a - z[1]) + std::abs(b - z[0])) z = {a, b};
    else z = {b, a};
  }
  return z;
}

// Labels of roots r (canonical order) at speed v inside a segment whose labels are known.
std::array<Mode, 4> segment_labels(const BasicCharPoly<long double>& p, const ModeStructure::Segment& seg,
                                   const QuarticRoots& r, double v) {
  if (seg.pairs < 2) return seg.order;
  const auto z = follow_pairs(p, seg.ref_speed, seg.ref_upper, v);
  // z[0] is the pair labelled order[0..1]; is it r.s[0] or r.s[2]?
  if (std::abs(z[0] - r.s[0]) <= std::abs(z[0] - r.s[2])) return seg.order;
  return {seg.order[2], seg.order[3], seg.order[0], seg.order[1]};
}

// Inherits the labels of segment A into its neighbour B across the meeting at speed d with real
// double root s_d. A's labels are read at vA, a speed inside A close to d; vB likewise in B.
void inherit(const BasicCharPoly<long double>& p, const ModeStructure::Segment& A, ModeStructure::Segment& B,
             double d, double s_d, double vA, double vB) {
  const std::optional<int> rank = double_root_rank(p, d, s_d);
  if (!rank || std::abs(A.pairs - B.pairs) != 1) return;
  // Roots near the meeting are needed only to tell two pairs apart.
  const bool two = A.pairs == 2 || B.pairs == 2;
  QuarticRoots ra, rb;
  if (two) {
    ra = roots_at(p, vA);
    rb = roots_at(p, vB);
    if (ra.pairs != A.pairs || rb.pairs != B.pairs) return;
  }
  const auto la = segment_labels(p, A, ra, vA);
  std::vector<Mode> a_pairs(la.begin(), la.begin() + 2 * A.pairs), a_reals(la.begin() + 2 * A.pairs, la.end());
  std::vector<Mode> b_pairs, b_reals;
  if (B.pairs > A.pairs) {
    // Two of A's real roots, adjacent at ranks rank, rank + 1, become a pair.
    const Mode lo = a_reals[*rank], hi = a_reals[*rank + 1];
    b_reals = a_reals;
    b_reals.erase(b_reals.begin() + *rank, b_reals.begin() + *rank + 2);
    if (B.pairs == 1) {
      b_pairs = {lo, hi};
    } else {
      // Two pairs in B: the new one is the pair with the smaller |im| just after the meeting.
      const bool new_first = std::abs(rb.s[0].imag()) < std::abs(rb.s[2].imag());
      b_pairs = new_first ? std::vector<Mode>{lo, hi, a_pairs[0], a_pairs[1]}
                          : std::vector<Mode>{a_pairs[0], a_pairs[1], lo, hi};
    }
  } else {
    // One of A's pairs (the one with the smaller |im| just before the meeting) becomes two real
    // roots at ranks rank, rank + 1 in B.
    std::size_t meeting = 0;
    if (A.pairs == 2 && std::abs(ra.s[2].imag()) < std::abs(ra.s[0].imag())) meeting = 2;
    const Mode up = a_pairs[meeting], down = a_pairs[meeting + 1];
    if (A.pairs == 2) b_pairs = {a_pairs[2 - meeting], a_pairs[3 - meeting]};
    b_reals = a_reals;
    b_reals.insert(b_reals.begin() + *rank, {up, down});
  }
  for (std::size_t i = 0; i < b_pairs.size(); ++i) B.order[i] = b_pairs[i];
  for (std::size_t i = 0; i < b_reals.size(); ++i) B.order[b_pairs.size() + i] = b_reals[i];
  if (B.pairs == 2) {
    B.ref_speed = vB;
    B.ref_upper = {rb.s[0], rb.s[2]};
  }
  B.known = true;
}

// A speed inside segment `seg`, near its edge at `edge`.
double near_edge(const ModeStructure::Segment& seg, double edge) {
  const double len = std::isfinite(seg.to) ? seg.to - seg.from : std::max(1.0, seg.from);
  const double eps = 1e-6 * len;
  return edge == seg.from ? edge + eps : edge - eps;
}

void assign_labels(ModeStructure& st) {
  auto& segs = st.segments;
  int anchor = -1;
  for (int k = 0; k < static_cast<int>(segs.size()); ++k)
    if (segs[k].pairs == 1) anchor = k;
  if (anchor < 0) return;
  segs[anchor].order = {Mode::weave, Mode::weave, Mode::castor, Mode::capsize};
  segs[anchor].known = true;
  for (int k = anchor + 1; k < static_cast<int>(segs.size()) && segs[k - 1].known; ++k) {
    const double d = segs[k - 1].to;
    inherit(st.poly, segs[k - 1], segs[k], d, segs[k - 1].meet_root, near_edge(segs[k - 1], d), near_edge(segs[k], d));
  }
  for (int k = anchor - 1; k >= 0 && segs[k + 1].known; --k) {
    const double d = segs[k].to;
    inherit(st.poly, segs[k + 1], segs[k], d, segs[k].meet_root, near_edge(segs[k + 1], d), near_edge(segs[k], d));
  }
}

// Labels at speed v for roots in canonical order.
std::array<Mode, 4> labels(const QuarticRoots& r, const ModeStructure& st, double v) {
  const auto& segs = st.segments;
  if (segs.empty()) return fallback_labels(r.s);
  std::size_t k = 0;
  while (k + 1 < segs.size() && v >= segs[k].to) ++k;
  // Right at an edge round-off may show the neighbour's structure: use that neighbour.
  if (segs[k].pairs != r.pairs) {
    const bool below = k > 0 && segs[k - 1].pairs == r.pairs;
    const bool above = k + 1 < segs.size() && segs[k + 1].pairs == r.pairs;
    if (below && (!above || v - segs[k].from <= segs[k].to - v)) --k;
    else if (above) ++k;
    else return fallback_labels(r.s);
  }
  if (!segs[k].known) return fallback_labels(r.s);
  return segment_labels(st.poly, segs[k], r, v);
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

std::array<Mode, 4> label_roots(std::array<std::complex<double>, 4> s, const ModeStructure* structure, double v) {
  // Canonical order, whatever order the roots come in: complex with im > 0 first, each followed
  // by its conjugate, then the reals ascending.
  std::array<int, 4> idx = {0, 1, 2, 3};
  auto key = [&](int i) {
    const auto z = s[i];
    const bool real = z.imag() == 0;
    return std::make_tuple(real, real ? z.real() : -std::abs(z.imag()), z.real(), -z.imag());
  };
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return key(a) < key(b); });
  QuarticRoots sorted;
  for (int i = 0; i < 4; ++i) {
    sorted.s[i] = s[idx[i]];
    if (sorted.s[i].imag() > 0) ++sorted.pairs;
  }
  const auto sorted_modes = structure ? labels(sorted, *structure, v) : fallback_labels(sorted.s);
  std::array<Mode, 4> out{};
  for (int i = 0; i < 4; ++i) out[idx[i]] = sorted_modes[i];
  return out;
}

ModeStructure mode_structure(const Canonical& m) {
  ModeStructure out;
  out.poly = long_char_poly(m);
  const auto& pl = out.poly;

  // Candidate speeds: positive roots of the discriminant in u, polished on the double root.
  // (in double: they only start the Newton polish in long double below)
  const LPoly Dp = discriminant(pl);
  std::vector<long double> D(Dp.c.begin(), Dp.c.begin() + Dp.n);
  while (!D.empty() && D.back() == 0) D.pop_back();
  std::vector<DoubleRoot> meets;
  if (D.size() > 1) {
    const double bound = static_cast<double>(root_bound(D));
    for (double u : real_roots(std::vector<double>(D.begin(), D.end()), 0.0, bound, 1e-8)) {
      if (!(u > 0)) continue;
      const double v0 = std::sqrt(static_cast<double>(u));
      meets.push_back(polish_double_root(pl, closest_real_pair(roots_at(pl, v0)), v0));
    }
  }
  std::sort(meets.begin(), meets.end(), [](auto& x, auto& y) { return x.v < y.v; });

  // Segments between meetings; a meeting that changes nothing (a touch) is merged away.
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  double from = 0;
  for (std::size_t i = 0; i <= meets.size(); ++i) {
    const double to = i < meets.size() ? meets[i].v : inf;
    const double root = i < meets.size() ? meets[i].s : nan;
    if (!(to > from)) continue;
    const int pairs = pair_count(pl, Dp, std::isfinite(to) ? 0.5 * (from + to) : 2 * from + 1);
    if (!out.segments.empty() && out.segments.back().pairs == pairs) {
      out.segments.back().to = to;
      out.segments.back().meet_root = root;
    } else {
      ModeStructure::Segment seg;
      seg.from = from;
      seg.to = to;
      seg.pairs = pairs;
      seg.meet_root = root;
      out.segments.push_back(seg);
    }
    from = to;
  }
  assign_labels(out);

  // The weave birth: the lowest meeting where two real roots labelled weave become the pair.
  for (std::size_t k = 0; k + 1 < out.segments.size(); ++k) {
    const auto& lo = out.segments[k];
    const auto& hi = out.segments[k + 1];
    if (!lo.known || !hi.known || hi.pairs != lo.pairs + 1 || !std::isfinite(lo.meet_root)) continue;
    const bool weave_pair_above = (hi.order[0] == Mode::weave && hi.order[1] == Mode::weave) ||
                                  (hi.pairs == 2 && hi.order[2] == Mode::weave && hi.order[3] == Mode::weave);
    const bool weave_pair_below = lo.pairs == 1 && lo.order[0] == Mode::weave;
    if (weave_pair_above && !weave_pair_below) {
      out.weave_birth_speed = lo.to;
      out.weave_birth_root = lo.meet_root;
      break;
    }
  }
  return out;
}

LabelledRoots labelled_roots(const CharPoly& p, double v, const ModeStructure& structure) {
  const QuarticRoots r = quartic_roots(p.at(v));
  return {r.s, labels(r, structure, v)};
}

EigenResult eigen_at(const Canonical& m, double v, const ModeStructure* structure) {
  return eigen_at(m, char_poly(m), v, structure);
}

EigenResult eigen_at(const Canonical& m, const CharPoly& p, double v, const ModeStructure* structure) {
  const QuarticRoots r = quartic_roots(p.at(v));
  std::optional<ModeStructure> computed;
  if (!structure) {
    computed = mode_structure(m);
    structure = &*computed;
  }
  const auto mode = labels(r, *structure, v);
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
