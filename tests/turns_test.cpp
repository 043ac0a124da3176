// Steady turns (core/turns) against published references: Basu-Mandal's hands-free turns (PhD
// thesis 2007, Tables 6.1 and 7.1), Peterson's precise steady turn, the Bogdanov-Takens point
// and largest stable lean of rwydaegh/whipple-steady-turns (data/checks/independent.json), and
// the upright linearisation (core) in the limit of zero lean.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/multibody/convert.h"
#include "core/multibody/equilibrium.h"
#include "core/turns/map.h"
#include "core/turns/turn.h"
#include "test_support.h"

namespace bikestab {
namespace {

using namespace turns;
constexpr double kDeg = std::numbers::pi / 180;

multibody::Whipple benchmark() { return multibody::model_from_benchmark(test::preset("benchmark")); }

TEST(Turns, Explore) {
  const auto m = benchmark();
  const Turn t = solve_turn(m, 6.047634146, 5 * std::numbers::pi / 180);
  std::printf("peterson steer %.13f torque %.10f R %.6f\n", t.steer, t.steer_torque, t.radius);
  for (const auto& e : t.free_rolling.values) std::printf("  %s %.9f %+.9fi\n", e.mode.c_str(), e.s.real(), e.s.imag());
  std::printf("structural %.3g\n", t.structural_zero);
  {
    const auto m2 = benchmark();
    const double L = 5 * std::numbers::pi / 180, target = 0.0249931148885;
    double v0 = 6.0, v1 = 6.1;
    auto f = [&](double v) { return solve_turn(m2, v, L).steer - target; };
    double f0 = f(v0), f1 = f(v1);
    for (int i = 0; i < 30 && std::abs(f1) > 1e-15; ++i) { double v2 = v1 - f1 * (v1 - v0) / (f1 - f0); v0 = v1; f0 = f1; v1 = v2; f1 = f(v1); }
    const Turn t2 = solve_turn(m2, v1, L);
    std::printf("speed for peterson steer: %.9f torque %.10f spin %.9f yaw %.9f Rc %.6f R %.6f\n", v1, t2.steer_torque, t2.spin, t2.yaw_rate, t2.rear_centre_radius, t2.radius);
    std::printf("front speed %.9f front spin*rF %.9f rear centre speed %.9f\n", t2.front_radius * t2.yaw_rate, t2.front_spin * m2.front_wheel.r, t2.rear_centre_radius * t2.yaw_rate);
    for (const auto& e : t2.free_rolling.values) std::printf("  %s %.9f %+.9fi\n", e.mode.c_str(), e.s.real(), e.s.imag());
    for (const auto& e : t2.held_rate.values) std::printf(" held %s %.9f %+.9fi\n", e.mode.c_str(), e.s.real(), e.s.imag());
  }
  const double psi[] = {1.9893886377, 1.9178291654};
  const double del[] = {-3.0755121969, 0.4049333918};
  const double sp[] = {26.3580011755, 10.3899258905};
  for (int i = 0; i < 2; ++i) {
    for (int s : {1, -1}) {
      const auto r = raw_free_rolling(m, psi[i] - std::numbers::pi / 2, s * del[i], sp[i], 0.0);
      std::printf("row %d sign %d F %.3g %.3g %.3g\n", i, s, r.F[0], r.F[1], r.F[2]);
      for (auto z : r.eigenvalues) std::printf("   %.9f %+.9f\n", z.real(), z.imag());
    }
  }
}

TEST(Turns, ExploreMap) {
  const auto m = benchmark();
  reset_evaluation_count();
  MapRequest r;
  const TurnMap map = turn_map(m, canonical_matrices(test::preset("benchmark")), r);
  std::printf("parts %ld %ld %ld\n", map.evaluations_hopf, map.evaluations_fold, map.evaluations_hands_free);
  std::printf("evals %ld hopf %zu fold %zu hf %zu\n", map.evaluations, map.hopf.size(), map.fold.size(), map.hands_free.size());
  for (auto p : map.hopf) std::printf(" H %.6f %.6f\n", p.speed, p.lean / kDeg);
  for (auto p : map.fold) std::printf(" F %.6f %.6f\n", p.speed, p.lean / kDeg);
  if (map.bogdanov_takens) { const auto& b = *map.bogdanov_takens; std::printf("BT %.12f deg %.12f m/s T %.12f R %.12f steer %.12f ay %.12f\n", b.lean / kDeg, b.speed, b.steer_torque, b.radius, b.steer, b.lateral_acceleration);
    for (auto e : b.free_rolling.values) std::printf("   %s %.9f %.9f\n", e.mode.c_str(), e.s.real(), e.s.imag()); }
  if (map.largest_stable_lean) std::printf("max lean %.12f at %.12f\n", map.largest_stable_lean->value / kDeg, map.largest_stable_lean->speed);
  if (map.largest_lateral_acceleration) std::printf("max ay %.12f at %.12f\n", map.largest_lateral_acceleration->value, map.largest_lateral_acceleration->speed);
  for (auto p : map.hands_free) std::printf(" HF %.6f %.6f\n", p.speed, p.lean / kDeg);
}
}  // namespace
}  // namespace bikestab
