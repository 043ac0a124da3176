// Steady turns (core/turns) against published references: Basu-Mandal's hands-free turns (PhD
// thesis 2007, Tables 6.1 and 7.1), Peterson's precise steady turn, the Bogdanov-Takens point
// and largest stable lean of rwydaegh/whipple-steady-turns (data/checks/independent.json), and
// the upright linearisation (core) in the limit of zero lean.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <Eigen/Eigenvalues>

#include "core/stability.h"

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

// Tolerance tiers.
// Published tables: one unit in the last printed digit (the reference rounds; our solve is exact
// to ~1e-13 for these well-conditioned roots).
// Basu-Mandal 2007 Table 6.1 prints 10 decimals (lean, steer, rate, radius); Table 7.1 prints
// 9 decimals of the eigenvalues. Inputs to our solve are only the lean (and the guesses).
struct BasuMandalTurn {
  double psi, delta, spin, radius;
  std::array<std::complex<double>, 4> eig;
};
const std::array<BasuMandalTurn, 7> kBasuMandal = {{
    {1.9893886377, -3.0755121969, 26.3580011755, 13.8724247186,
     {{{0.038127379, 0}, {-21.152660576, 0}, {-2.265960434, 7.986013290}, {-2.265960434, -7.986013290}}}},
    {1.9178291654, 0.4049333918, 10.3899258905, 2.2588798195,
     {{{1.989869132, 0}, {-4.886076369, 0}, {-2.744979704, 5.459259375}, {-2.744979704, -5.459259375}}}},
    {1.7670024274, 0.7254537952, 5.5494771350, 1.1408878065,
     {{{3.091516610, 0}, {-2.853827876, 0}, {-2.485975489, 5.783418042}, {-2.485975489, -5.783418042}}}},
    {1.7183161276, 0.8549190153, 4.2289953550, 0.8939154494,
     {{{3.393903081, 0}, {-2.608053659, 0}, {-2.342566567, 5.945917170}, {-2.342566567, -5.945917170}}}},
    {2.1950752979, 0.4266815552, 14.4337001146, 1.7525375246,
     {{{-2.000953101, 0}, {-7.982680274, 0}, {5.575539147, 5.799303852}, {5.575539147, -5.799303852}}}},
    {2.0419972895, -2.6133787369, 10.9563251310, 1.4016100055,
     {{{-8.659556236, 0}, {-0.795208976, 0}, {-0.118995944, 3.110982262}, {-0.118995944, -3.110982262}}}},
    {2.3535106155, -2.8688460258, 19.4180569764, 2.3503396652,
     {{{-13.209338580, 0}, {-0.467653580, 0}, {-0.075503592, 7.402547429}, {-0.075503592, -7.402547429}}}},
}};

// Largest distance from each published eigenvalue to the nearest computed one.
double eigen_distance(const std::vector<LabelledEigenvalue>& got, const std::array<std::complex<double>, 4>& want) {
  double worst = 0;
  for (const auto& w : want) {
    double best = 1e300;
    for (const auto& g : got) best = std::min(best, std::abs(g.s - w));
    worst = std::max(worst, best);
  }
  return worst;
}

// Hands-free turns (Basu-Mandal 2007, thesis Tables 6.1 and 7.1; transcription and angle mapping
// of rwydaegh/whipple-steady-turns scripts/hands_free_turns.py: lean = psi - pi/2, steer = the
// table's steer as benchmark delta, speed = rR x rate). Our solve takes only the lean: steer and
// rate come from Newton on F_lean = F_steer = 0 started at the table values rounded to 3 digits.
TEST(Turns, BasuMandalHandsFree) {
  const auto m = benchmark();
  for (const auto& row : kBasuMandal) {
    const double lean = row.psi - std::numbers::pi / 2;
    const double round3 = std::round(row.delta * 1e3) / 1e3;
    const Turn t = hands_free_at(m, lean, round3, std::round(row.spin * 0.3 * 1e2) / 1e2, 0.0);
    // The table's lean is rounded to 10 decimals: that rounding (5e-11 rad) propagates through
    // the solve with sensitivity d(out)/d(lean), measured by a difference over 1e-6 rad. The
    // tolerance is one unit of the last printed digit plus that propagated rounding.
    const Turn t2 = hands_free_at(m, lean + 1e-6, t.steer, t.speed, t.pitch);
    const double half = 5e-11 / 1e-6;
    const double tol_steer = 1e-10 + half * std::abs(t2.steer - t.steer);
    const double tol_rate = 1e-10 + half * std::abs(t2.spin - t.spin);
    const double tol_radius = 1e-10 + half * std::abs(t2.rear_centre_radius - t.rear_centre_radius);
    double shift = 0;
    for (std::size_t i = 0; i < 4; ++i) shift = std::max(shift, std::abs(t2.free_rolling.values[i].s - t.free_rolling.values[i].s));
    const double tol_eig = 1e-9 + half * shift;
    std::printf("psi %.10f: steer %.3g (tol %.2g) rate %.3g (%.2g) radius %.3g (%.2g) eig %.3g (%.2g)\n", row.psi,
                t.steer - row.delta, tol_steer, t.spin - row.spin, tol_rate, t.rear_centre_radius - row.radius, tol_radius,
                eigen_distance(t.free_rolling.values, row.eig), tol_eig);
    EXPECT_NEAR(t.steer, row.delta, tol_steer) << row.psi;
    EXPECT_NEAR(t.spin, row.spin, tol_rate) << row.psi;
    EXPECT_NEAR(t.rear_centre_radius, row.radius, tol_radius) << row.psi;
    EXPECT_LT(eigen_distance(t.free_rolling.values, row.eig), tol_eig) << row.psi;
    EXPECT_NEAR(t.steer_torque, 0.0, 1e-12);
    EXPECT_LT(t.structural_zero, 1e-9);
  }
}

// Peterson, "Precise steady turning conditions" (UC Davis): lean 5 deg, steer
// 0.0249931148885 rad, steer torque 0.002386181 N m at 6.047634146 m/s. That speed is the
// front wheel's (rF x front rate = the front contact's speed along its path), not the rear
// contact's: we find the rear speed whose front speed is 6.047634146 (secant), then the steer and
// torque must match his digits.
TEST(Turns, PetersonSteadyTurn) {
  const auto m = benchmark();
  const double lean = 5 * kDeg, front = 6.047634146;
  auto f = [&](double v) {
    const Turn t = solve_turn(m, v, lean);
    return t.front_spin * m.front_wheel.r - front;
  };
  double v0 = front, v1 = front * 0.999, f0 = f(v0), f1 = f(v1);
  for (int i = 0; i < 30 && std::abs(v1 - v0) > 1e-14; ++i) {
    const double v2 = v1 - f1 * (v1 - v0) / (f1 - f0);
    v0 = v1;
    f0 = f1;
    v1 = v2;
    f1 = f(v1);
  }
  const Turn t = solve_turn(m, v1, lean);
  std::printf("peterson: rear speed %.10f steer %.13f torque %.10f\n", t.speed, t.steer, t.steer_torque);
  EXPECT_NEAR(t.front_spin * m.front_wheel.r, front, 1e-12);
  // His speed is printed to 9 decimals: its rounding (5e-10 m/s) propagates with d(out)/dv
  // (a difference over 1e-6 m/s); tolerance = one unit of the last printed digit plus that.
  const Turn t2 = solve_turn(m, v1 + 1e-6, lean);
  const double tol_steer = 1e-13 + 5e-10 / 1e-6 * std::abs(t2.steer - t.steer);
  const double tol_torque = 1e-9 + 5e-10 / 1e-6 * std::abs(t2.steer_torque - t.steer_torque);
  std::printf("  tolerances steer %.2g torque %.2g\n", tol_steer, tol_torque);
  EXPECT_NEAR(t.steer, 0.0249931148885, tol_steer);
  EXPECT_NEAR(t.steer_torque, 0.002386181, tol_torque);
  // The rear contact is slower than the front one in a turn (smaller radius).
  EXPECT_LT(t.speed, front);
  // The capsize root: positive (unstable) in both linearisations, as the independent model of
  // rwydaegh/whipple-steady-turns finds; 6.05 m/s is above the upright capsize speed 6.024.
  for (const TurnEigen* e : {&t.free_rolling, &t.held_rate}) {
    bool found = false;
    for (const auto& l : e->values)
      if (l.mode == "capsize") {
        found = true;
        std::printf("  capsize %.9f\n", l.s.real());
        EXPECT_GT(l.s.real(), 0.01);
      }
    EXPECT_TRUE(found);
    EXPECT_FALSE(e->stable);
  }
}

// At lean 1e-6 rad the turn's eigenvalues are the upright eigenvalues (core's closed form,
// canonical.h, in Eigen's eigensolver) to 1e-6, at speeds across the band.
TEST(Turns, SmallLeanIsUpright) {
  const auto m = benchmark();
  const Canonical c = canonical_matrices(test::preset("benchmark"));
  for (double v : {1.0, 3.0, 4.5, 5.5, 7.0, 10.0}) {
    const Turn t = solve_turn(m, v, 1e-6);
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    A.topRightCorner<2, 2>().setIdentity();
    const Eigen::Matrix2d K = c.g * c.K0 + v * v * c.K2, C = v * c.C1;
    A.bottomLeftCorner<2, 2>() = -c.M.inverse() * K;
    A.bottomRightCorner<2, 2>() = -c.M.inverse() * C;
    const Eigen::EigenSolver<Eigen::Matrix4d> es(A, false);
    std::array<std::complex<double>, 4> up{};
    for (int i = 0; i < 4; ++i) up[static_cast<std::size_t>(i)] = es.eigenvalues()(i);
    EXPECT_LT(eigen_distance(t.free_rolling.values, up), 1e-6) << v;
    EXPECT_LT(eigen_distance(t.held_rate.values, up), 1e-6) << v;
    // The steer of the small turn is the linear one: K [phi; delta] = [0; T].
    EXPECT_NEAR(t.steer / 1e-6, -K(0, 0) / K(0, 1), 1e-5) << v;
  }
}

// The map of the benchmark bicycle against rwydaegh/whipple-steady-turns
// data/checks/independent.json ("independent" column): the BT point (lean 9.257244777417085 deg,
// 2.7895602902810728 m/s, steer torque -0.8582541473927889 N m, radius 4.596791666212912 m, steer
// 0.2264663066834338 rad, a_y/g 0.17256299735228164, other eigenvalues -8.501496648714427 and
// -0.4081825258137398) and the largest stable lean (12.472453219068203 deg at 4.535583546658013
// m/s) and lateral acceleration (0.22659004614396575 g at 4.470963978099283 m/s). Two independent
// implementations of the same model: 1e-9 relative on the roots; the speed of a maximum is
// ill-conditioned (the objective is flat there: an error e in the lean moves it by ~sqrt(e)), 1e-5.
TEST(Turns, BenchmarkMap) {
  const auto m = benchmark();
  const TurnMap map = turn_map(m, canonical_matrices(test::preset("benchmark")), MapRequest{});
  ASSERT_TRUE(map.bogdanov_takens);
  const Turn& bt = *map.bogdanov_takens;
  EXPECT_NEAR(bt.lean / kDeg, 9.257244777417085, 1e-9 * 9.26);
  EXPECT_NEAR(bt.speed, 2.7895602902810728, 1e-9 * 2.79);
  EXPECT_NEAR(bt.steer_torque, -0.8582541473927889, 1e-9);
  EXPECT_NEAR(bt.radius, 4.596791666212912, 1e-9 * 4.6);
  EXPECT_NEAR(bt.steer, 0.2264663066834338, 1e-9);
  EXPECT_NEAR(bt.lateral_acceleration, 0.17256299735228164, 1e-9);
  EXPECT_LT(eigen_distance(bt.free_rolling.values, {{{-8.501496648714427, 0}, {-0.4081825258137398, 0}, {0, 0}, {0, 0}}}),
            1e-6);
  ASSERT_TRUE(map.largest_stable_lean);
  EXPECT_NEAR(map.largest_stable_lean->value / kDeg, 12.472453219068203, 1e-9 * 12.5);
  EXPECT_NEAR(map.largest_stable_lean->speed, 4.535583546658013, 1e-5);
  ASSERT_TRUE(map.largest_lateral_acceleration);
  EXPECT_NEAR(map.largest_lateral_acceleration->value, 0.22659004614396575, 1e-9);
  EXPECT_NEAR(map.largest_lateral_acceleration->speed, 4.470963978099283, 1e-5);
  // The budget: the whole map (boundaries, BT point, extrema, hands-free curve).
  EXPECT_LE(map.evaluations, 2000);
  // Every boundary point is a root of its condition (scaled by the condition's size nearby).
  for (const auto& [pts, kind] : {std::pair{&map.hopf, Boundary::hopf}, std::pair{&map.fold, Boundary::fold}}) {
    ASSERT_GE(pts->size(), 10u);
    for (std::size_t i = 1; i + 1 < pts->size(); ++i) {
      const MapPoint& p = (*pts)[i];
      const double g = boundary_condition(solve_turn(m, p.speed, p.lean), kind);
      const double g_off = boundary_condition(solve_turn(m, p.speed * 1.01, p.lean), kind);
      EXPECT_LT(std::abs(g), 1e-6 * std::abs(g_off)) << p.speed << " " << p.lean;
    }
  }
  // Hands-free points have zero steer torque.
  ASSERT_GE(map.hands_free.size(), 10u);
  for (std::size_t i = 1; i < map.hands_free.size(); i += 5) {
    const Turn t = solve_turn(m, map.hands_free[i].speed, map.hands_free[i].lean);
    EXPECT_NEAR(t.steer_torque, 0.0, 1e-9);
  }
}

// As the lean goes to zero the map's stable speed interval is core's exact upright band: the
// fold and Hopf roots at lean 1e-4 rad, found by secant from 1% away, equal the band's capsize
// and weave speeds (closed form, core/stability.h) to 1e-6 (the curves are even in the lean: the
// offset is O(lean^2) ~ 1e-8 m/s).
TEST(Turns, MapMeetsUprightBand) {
  const auto m = benchmark();
  const Band band = stability_band(canonical_matrices(test::preset("benchmark")));
  ASSERT_TRUE(band.weave_speed && band.capsize_speed);
  EXPECT_NEAR(boundary_speed(m, Boundary::hopf, 1e-4, *band.weave_speed * 1.01), *band.weave_speed, 1e-6);
  EXPECT_NEAR(boundary_speed(m, Boundary::fold, 1e-4, *band.capsize_speed * 0.99), *band.capsize_speed, 1e-6);
  // Stable just inside the band, unstable just outside, at a small lean.
  EXPECT_TRUE(solve_turn(m, 0.5 * (*band.weave_speed + *band.capsize_speed), 0.01).free_rolling.stable);
  EXPECT_FALSE(solve_turn(m, *band.weave_speed - 0.05, 0.01).free_rolling.stable);
  EXPECT_FALSE(solve_turn(m, *band.capsize_speed + 0.05, 0.01).free_rolling.stable);
}

// A turn of given radius has that radius; the structural zero is below round-off.
TEST(Turns, RadiusInput) {
  const auto m = benchmark();
  const Turn t = solve_turn_radius(m, 5.0, 20.0);
  EXPECT_NEAR(t.radius, 20.0, 1e-8);
  const Turn u = solve_turn(m, 5.0, t.lean);
  EXPECT_NEAR(u.steer, t.steer, 1e-10);
  EXPECT_LT(t.structural_zero, 1e-9);
}

// Bad input: no turn.
TEST(Turns, NoTurn) {
  const auto m = benchmark();
  EXPECT_THROW(solve_turn(m, -1.0, 0.1), NoTurn);
  EXPECT_THROW(solve_turn(m, 5.0, 1.6), NoTurn);
  EXPECT_THROW(solve_turn_radius(m, 5.0, 0.0), NoTurn);
}

}  // namespace
}  // namespace bikestab
