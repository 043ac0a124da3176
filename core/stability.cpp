#include "core/stability.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unsupported/Eigen/AutoDiff>

namespace bikestab {

namespace {

using LCharPoly = BasicCharPoly<long double>;

template <int N>
std::vector<long double> coeffs(const UPoly<long double, N>& p) {
  return std::vector<long double>(p.c.begin(), p.c.end());
}

std::vector<long double> positive_roots(const std::vector<long double>& c) {
  std::vector<long double> trimmed = c;
  while (!trimmed.empty() && trimmed.back() == 0) trimmed.pop_back();
  if (trimmed.size() <= 1) return {};
  // Degree <= 2 is solved in closed form and needs no bound.
  const long double hi = trimmed.size() <= 3 ? std::numeric_limits<long double>::infinity() : root_bound(trimmed);
  std::vector<long double> out;
  for (long double u : real_roots(trimmed, 0.0L, hi))
    if (u > 0) out.push_back(u);
  return out;
}

bool stable_at(const LCharPoly& p, const UPoly<long double, 2>& R, long double u) {
  return p.a0 > 0 && p.alpha > 0 && p.gamma(u) > 0 && p.beta(u) > 0 && p.epsilon(u) > 0 && R(u) > 0;
}

// Largest real part per mode, and the count of eigenvalues with re >= 0.
struct Side {
  std::array<double, 6> max_re;
  int unstable = 0;
};
Side side(const LabelledRoots& r) {
  Side s;
  s.max_re.fill(-std::numeric_limits<double>::infinity());
  for (int i = 0; i < 4; ++i) {
    auto& m = s.max_re[static_cast<int>(r.mode[i])];
    m = std::max(m, r.s[i].real());
    if (r.s[i].real() >= 0) ++s.unstable;
  }
  return s;
}

// Relative offset of the probes either side of a crossing.
constexpr double kProbe = 1e-7;

}  // namespace

Band stability_band(const Canonical& m) {
  Band band;
  band.structure = mode_structure(m);
  band.weave_birth_speed = band.structure.weave_birth_speed;
  // The quartic in long double, as the mode structure built it.
  const LCharPoly& p = band.structure.poly;
  const UPoly<long double, 2> R = p.hurwitz();

  // Every speed where a Routh-Hurwitz quantity changes sign.
  const auto roots_R = positive_roots(coeffs(R));
  const auto roots_eps = positive_roots(coeffs(p.epsilon));
  std::vector<long double> knots = roots_R;
  knots.insert(knots.end(), roots_eps.begin(), roots_eps.end());
  for (const auto& poly : {coeffs(p.gamma), coeffs(p.beta)}) {
    const auto r = positive_roots(poly);
    knots.insert(knots.end(), r.begin(), r.end());
  }
  std::sort(knots.begin(), knots.end());
  knots.erase(std::unique(knots.begin(), knots.end()), knots.end());

  // Stability is constant between knots: read it inside each piece, merge stable neighbours.
  long double from = 0;
  for (std::size_t i = 0; i <= knots.size(); ++i) {
    const bool last = i == knots.size();
    const long double to = last ? 0 : knots[i];
    const long double probe = last ? 2 * from + 1 : 0.5L * (from + to);
    if (stable_at(p, R, probe)) {
      const double lo = std::sqrt(static_cast<double>(from));
      auto& iv = band.stable_intervals;
      if (!iv.empty() && iv.back().hi && *iv.back().hi == lo) {
        iv.back().hi = last ? std::nullopt : std::optional<double>(std::sqrt(static_cast<double>(to)));
      } else {
        iv.push_back({lo, last ? std::nullopt : std::optional<double>(std::sqrt(static_cast<double>(to)))});
      }
    }
    from = to;
  }

  // Crossings of the imaginary axis, with the mode and the direction.
  const CharPoly pd = char_poly(m);
  auto classify = [&](long double u, Condition cond) {
    const double v = std::sqrt(static_cast<double>(u));
    const auto below = labelled_roots(pd, v * (1 - kProbe), band.structure);
    const auto above = labelled_roots(pd, v * (1 + kProbe), band.structure);
    const Side sb = side(below), sa = side(above);
    if (sb.unstable == sa.unstable) return;  // a touch, or a pair of real roots +-r: no crossing
    // The mode whose largest real part changes sign.
    int best = -1;
    double best_change = 0;
    for (int k = 0; k < 6; ++k) {
      const double b = sb.max_re[k], a = sa.max_re[k];
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      if ((b >= 0) != (a >= 0) && std::abs(a - b) > best_change) {
        best = k;
        best_change = std::abs(a - b);
      }
    }
    if (best < 0) return;
    band.crossings.push_back({v, static_cast<Mode>(best), sa.unstable < sb.unstable, cond});
  };
  for (long double u : roots_R) classify(u, Condition::hurwitz);
  for (long double u : roots_eps) classify(u, Condition::det_K);
  std::sort(band.crossings.begin(), band.crossings.end(),
            [](const Crossing& a, const Crossing& b) { return a.speed < b.speed; });

  for (const auto& c : band.crossings) {
    if (!band.weave_speed && c.mode == Mode::weave && c.becomes_stable) band.weave_speed = c.speed;
    if (!band.capsize_speed && c.mode == Mode::capsize && !c.becomes_stable) band.capsize_speed = c.speed;
  }
  return band;
}

Gradient crossing_sensitivity(const Params& p, const Crossing& c) {
  constexpr int N = Params::kCount + 1;  // the parameters, then v
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;
  BasicParams<AD> pa;
  for (std::size_t i = 0; i < Params::kCount; ++i) pa[i] = AD(p[i], N, static_cast<int>(i));
  const AD v(c.speed, N, N - 1);
  const AD u = v * v;
  const auto cp = char_poly(canonical_matrices(pa));
  const AD F = c.condition == Condition::hurwitz ? cp.hurwitz()(u) : cp.epsilon(u);
  const auto& dF = F.derivatives();
  Gradient out{};
  for (std::size_t i = 0; i < Params::kCount; ++i) out[i] = -dF[static_cast<int>(i)] / dF[N - 1];
  return out;
}

Sensitivities band_sensitivities(const Params& p, const Band& band) {
  Sensitivities s;
  for (const auto& c : band.crossings) {
    if (band.weave_speed && c.speed == *band.weave_speed && c.mode == Mode::weave && !s.weave_speed)
      s.weave_speed = crossing_sensitivity(p, c);
    if (band.capsize_speed && c.speed == *band.capsize_speed && c.mode == Mode::capsize && !s.capsize_speed)
      s.capsize_speed = crossing_sensitivity(p, c);
  }
  return s;
}

}  // namespace bikestab
