#include "core/turns/map.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "core/multibody/equilibrium.h"
#include "core/stability.h"

namespace bikestab::turns {

namespace {

using multibody::Whipple;
constexpr double kDeg = std::numbers::pi / 180;

// Turns by warm start from the last one solved (continuation keeps them close).
class Solver {
 public:
  explicit Solver(const Whipple& m) : m_(m), pitch_(multibody::equilibrium_pitch(m)) {}

  Turn at(double v, double lean) {
    Turn t;
    if (have_ && std::abs(lean - last_.lean) < 0.05 && std::abs(v - last_.speed) < 1.0 && last_.lean != 0) {
      try {
        t = turn_at(m_, v, lean, last_.steer * lean / last_.lean, last_.pitch);
      } catch (const NoTurn&) {
        t = solve_turn(m_, v, lean);
      }
    } else {
      t = solve_turn(m_, v, lean);
    }
    if (lean != 0) {
      last_ = t;
      have_ = true;
    }
    return t;
  }

 private:
  const Whipple& m_;
  double pitch_;
  Turn last_;
  bool have_ = false;
};

double a3_of(const Turn& t) { return t.free_rolling.quartic[3]; }

// Plane coordinates: (v, lean in degrees).
using P = Eigen::Vector2d;

struct Tracer {
  Solver& solver;
  Boundary kind;
  double G(const P& x) { return boundary_condition(solver.at(x(0), x(1) * kDeg), kind); }
  P grad(const P& x, double g0) {
    const double hv = 1e-6 * std::max(1.0, std::abs(x(0))), hl = 1e-6;
    P g;
    g(0) = (G(P(x(0) + hv, x(1))) - g0) / hv;
    g(1) = (G(P(x(0), x(1) + hl)) - g0) / hl;
    return g;
  }
};

// Pseudo-arclength continuation of G = 0 from x0 (a root) with initial direction dir, until the
// curve leaves the rectangle, a3 changes sign (the Bogdanov-Takens point), or max points.
// Returns the points and, if found, the last two points bracketing a3 = 0.
struct Trace {
  std::vector<P> points;
  bool bt_bracket = false;
};

Trace trace(Solver& solver, Boundary kind, P x, const P& dir, const MapRequest& r) {
  Tracer tr{solver, kind};
  Trace out;
  out.points.push_back(x);
  double g0 = tr.G(x);
  double a3_prev = a3_of(solver.at(x(0), x(1) * kDeg));
  P g = tr.grad(x, g0);
  P t(-g(1), g(0));
  t.normalize();
  if (t.dot(dir) < 0) t = -t;
  double h = r.step;
  for (int n = 0; n < 400; ++n) {
    P y;
    bool ok = false;
    while (!ok && h >= 1e-4) {
      const P pred = x + h * t;
      y = pred;
      for (int it = 0; it < 8; ++it) {
        const double gy = tr.G(y);
        Eigen::Matrix2d A;
        A << g(0), g(1), t(0), t(1);
        const P rhs(-gy, -t.dot(y - pred));
        const P d = A.partialPivLu().solve(rhs);
        y += d;
        if (!d.allFinite() || d.norm() > h) break;
        if (d.norm() < 1e-9) {
          ok = true;
          break;
        }
      }
      if (!ok) h /= 2;
    }
    if (!ok) break;
    const Turn ty = solver.at(y(0), y(1) * kDeg);
    const double gy = boundary_condition(ty, kind);
    const P gn = tr.grad(y, gy);
    P tn(-gn(1), gn(0));
    tn.normalize();
    if (tn.dot(t) < 0) tn = -tn;
    const double a3 = a3_of(ty);
    out.points.push_back(y);
    if ((a3 > 0) != (a3_prev > 0)) {
      out.bt_bracket = true;
      break;
    }
    if (y(1) < 0 || y(1) * kDeg > r.lean_max || y(0) < r.speed_min || y(0) > r.speed_max) break;
    a3_prev = a3;
    x = y;
    g = gn;
    t = tn;
    h = std::min(r.step, 1.5 * h);
  }
  return out;
}

// a3 = a4 = 0 by Newton with a finite-difference Jacobian from x.
std::optional<Turn> bogdanov_takens(Solver& solver, P x) {
  auto F = [&](const P& y) {
    const Turn t = solver.at(y(0), y(1) * kDeg);
    return P(t.free_rolling.quartic[3], t.free_rolling.quartic[4]);
  };
  for (int it = 0; it < 30; ++it) {
    const P f = F(x);
    const double hv = 1e-6 * std::max(1.0, x(0)), hl = 1e-6;
    Eigen::Matrix2d J;
    J.col(0) = (F(P(x(0) + hv, x(1))) - f) / hv;
    J.col(1) = (F(P(x(0), x(1) + hl)) - f) / hl;
    const P d = J.partialPivLu().solve(-f);
    if (!d.allFinite()) return std::nullopt;
    x += d;
    if (d.norm() < 1e-11) return solver.at(x(0), x(1) * kDeg);
  }
  return std::nullopt;
}

// Lean on the fold curve at speed v (secant in lean, degrees, from guess).
double fold_lean(Solver& solver, double v, double lean_guess_deg) {
  auto f = [&](double l) { return boundary_condition(solver.at(v, l * kDeg), Boundary::fold); };
  double l0 = lean_guess_deg, l1 = lean_guess_deg + 1e-3;
  double f0 = f(l0), f1 = f(l1);
  for (int it = 0; it < 40; ++it) {
    if (f1 == f0) break;
    const double l2 = l1 - f1 * (l1 - l0) / (f1 - f0);
    l0 = l1;
    f0 = f1;
    l1 = l2;
    f1 = f(l1);
    if (std::abs(l1 - l0) < 1e-12) break;
  }
  return l1;
}

// Maximum of a smooth function by successive parabolic interpolation around x1.
template <class F>
std::pair<double, double> maximise(F&& f, double x0, double x1, double x2) {
  double f0 = f(x0), f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < 40; ++it) {
    const double num = (x1 - x0) * (x1 - x0) * (f1 - f2) - (x1 - x2) * (x1 - x2) * (f1 - f0);
    const double den = (x1 - x0) * (f1 - f2) - (x1 - x2) * (f1 - f0);
    if (den == 0) break;
    const double x = x1 - 0.5 * num / den;
    if (!std::isfinite(x) || std::abs(x - x1) < 1e-7) break;
    const double fx = f(x);
    // keep the best three
    if (fx > f1) {
      if (x > x1) {
        x0 = x1;
        f0 = f1;
      } else {
        x2 = x1;
        f2 = f1;
      }
      x1 = x;
      f1 = fx;
    } else {
      if (x > x1) {
        x2 = x;
        f2 = fx;
      } else {
        x0 = x;
        f0 = fx;
      }
    }
  }
  return {x1, f1};
}

}  // namespace

double boundary_condition(const Turn& t, Boundary b) {
  const auto& a = t.free_rolling.quartic;
  if (b == Boundary::fold) return a[4];
  return a[1] * a[2] * a[3] - a[3] * a[3] - a[1] * a[1] * a[4];
}

double boundary_speed(const Whipple& m, Boundary b, double lean, double speed_guess) {
  Solver s(m);
  auto f = [&](double v) { return boundary_condition(s.at(v, lean), b); };
  double v0 = speed_guess, v1 = speed_guess * (1 + 1e-4);
  double f0 = f(v0), f1 = f(v1);
  for (int it = 0; it < 50; ++it) {
    if (f1 == f0) break;
    const double v2 = v1 - f1 * (v1 - v0) / (f1 - f0);
    v0 = v1;
    f0 = f1;
    v1 = v2;
    f1 = f(v1);
    if (std::abs(v1 - v0) < 1e-13 * v1) return v1;
  }
  if (!(std::abs(v1 - v0) < 1e-9 * v1)) throw NoTurn("no stability boundary near that speed");
  return v1;
}

TurnMap turn_map(const Whipple& m, const Canonical& upright, const MapRequest& r) {
  const long start = evaluation_count();
  TurnMap map;
  map.request = r;
  const Band band = stability_band(upright);
  map.weave_speed = band.weave_speed;
  map.capsize_speed = band.capsize_speed;
  Solver solver(m);
  auto to_points = [](const std::vector<P>& ps) {
    std::vector<MapPoint> out;
    out.reserve(ps.size());
    for (const P& p : ps) out.push_back({p(0), p(1) * kDeg});
    return out;
  };
  std::optional<P> bt_guess;
  if (band.weave_speed && *band.weave_speed >= r.speed_min && *band.weave_speed <= r.speed_max) {
    const Trace t = trace(solver, Boundary::hopf, P(*band.weave_speed, 0), P(0, 1), r);
    map.hopf = to_points(t.points);
    map.evaluations_hopf = evaluation_count() - start;
    if (t.bt_bracket) bt_guess = t.points.back();
  }
  Trace fold;
  if (band.capsize_speed && *band.capsize_speed >= r.speed_min && *band.capsize_speed <= r.speed_max) {
    fold = trace(solver, Boundary::fold, P(*band.capsize_speed, 0), P(0, 1), r);
    map.fold = to_points(fold.points);
    map.evaluations_fold = evaluation_count() - start - map.evaluations_hopf;
    if (fold.bt_bracket && !bt_guess) bt_guess = fold.points.back();
  }
  if (bt_guess) {
    map.bogdanov_takens = bogdanov_takens(solver, *bt_guess);
    if (map.bogdanov_takens) {
      const MapPoint bt{map.bogdanov_takens->speed, map.bogdanov_takens->lean};
      if (!map.hopf.empty()) map.hopf.back() = bt;
      if (!map.fold.empty() && fold.bt_bracket) map.fold.back() = bt;
    }
  }
  // Largest stable lean and lateral acceleration: the top of the fold curve.
  if (map.fold.size() >= 3) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < map.fold.size(); ++i)
      if (map.fold[i].lean > map.fold[k].lean) k = i;
    if (k > 0 && k + 1 < map.fold.size()) {
      const double guess = map.fold[k].lean / kDeg;
      auto lean_at = [&](double v) { return fold_lean(solver, v, guess); };
      const auto [v, l] = maximise(lean_at, map.fold[k + 1].speed, map.fold[k].speed, map.fold[k - 1].speed);
      map.largest_stable_lean = Extremum{l * kDeg, v, l * kDeg};
    }
    std::size_t j = 0;
    std::vector<double> acc;
    acc.reserve(map.fold.size());
    for (const MapPoint& p : map.fold) acc.push_back(p.lean > 0 ? solver.at(p.speed, p.lean).lateral_acceleration : 0);
    for (std::size_t i = 0; i < acc.size(); ++i)
      if (acc[i] > acc[j]) j = i;
    if (j > 0 && j + 1 < map.fold.size()) {
      double lean_hint = map.fold[j].lean / kDeg;
      auto acc_at = [&](double v) {
        lean_hint = fold_lean(solver, v, lean_hint);
        return solver.at(v, lean_hint * kDeg).lateral_acceleration;
      };
      const auto [v, a] = maximise(acc_at, map.fold[j + 1].speed, map.fold[j].speed, map.fold[j - 1].speed);
      map.largest_lateral_acceleration = Extremum{a, v, fold_lean(solver, v, lean_hint) * kDeg};
    }
  }
  const long before_hands_free = evaluation_count();
  // Hands-free curve: continued in lean from the capsize speed.
  if (band.capsize_speed) {
    double v = *band.capsize_speed, steer = 0, pitch = multibody::equilibrium_pitch(m);
    map.hands_free.push_back({v, 0});
    const double dl = 2 * r.step * kDeg;
    double prev_v = v, prev_steer = 0, prev_l = 0;
    for (double l = dl; l <= r.lean_max + 1e-12; l += dl) {
      double vg = v, sg = steer;
      if (map.hands_free.size() >= 2) {
        vg = v + (v - prev_v) / (l - dl - prev_l) * dl;
        sg = steer + (steer - prev_steer) / (l - dl - prev_l) * dl;
      } else {
        const Turn t = solve_turn(m, v, l);
        sg = t.steer;
      }
      Turn t;
      try {
        t = hands_free_at(m, l, sg, vg, pitch);
      } catch (const NoTurn&) {
        break;
      }
      if (t.speed < r.speed_min || t.speed > r.speed_max) break;
      prev_v = v;
      prev_steer = steer;
      prev_l = l - dl;
      v = t.speed;
      steer = t.steer;
      pitch = t.pitch;
      map.hands_free.push_back({v, l});
    }
  }
  map.evaluations_hands_free = evaluation_count() - before_hands_free;
  map.evaluations = evaluation_count() - start;
  return map;
}

}  // namespace bikestab::turns
