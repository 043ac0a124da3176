#include "core/turns/turn.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <unsupported/Eigen/AutoDiff>

#include "core/multibody/dynamics.h"
#include "core/multibody/equilibrium.h"
#include "core/multibody/linearise.h"
#include "core/roots.h"

namespace bikestab::turns {

namespace {

using namespace multibody;

std::atomic<long> g_evaluations{0};

// Derivative directions: q (0, 1), q' (2, 3), q'' (4, 5), spin (6), spin' (7).
constexpr int kDirections = 8;
using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, kDirections, 1>>;

// One AD pass at a steady state (q' = q'' = 0): residuals F (lean, steer, spin) in the multibody
// convention, their derivatives, and the motion's values.
struct Pass {
  Eigen::Vector3d F;
  Eigen::Matrix<double, 3, kDirections> J;  // dF / d[q, q', q'', spin, spin']
  double pitch = 0, yaw_rate = 0, front_spin = 0;
  Eigen::Vector2d rear_velocity, front_contact, rear_centre;  // horizontal, multibody axes
};

Pass pass(const Whipple& m, double lean, double steer, double spin, double pitch_guess) {
  State<AD> x;
  for (int i = 0; i < 2; ++i) {
    x.q(i) = AD(i == 0 ? lean : steer, kDirections, i);
    x.qd(i) = AD(0.0, kDirections, 2 + i);
    x.qdd(i) = AD(0.0, kDirections, 4 + i);
  }
  x.spin = AD(spin, kDirections, 6);
  x.spind = AD(0.0, kDirections, 7);
  Motion<AD> mo;
  try {
    mo = motion(m, x, pitch_guess);
  } catch (const std::domain_error& e) {
    throw NoTurn(e.what());
  }
  const GeneralisedForces<AD> Q = generalised_forces(m, mo);
  Pass p;
  for (int i = 0; i < 3; ++i) {
    const AD f = Q.inertial(i) + AD(m.g) * Q.gravity(i);
    p.F(i) = f.value();
    p.J.row(i) = f.derivatives().transpose();
  }
  p.pitch = mo.pose.pitch.value();
  p.yaw_rate = mo.rates(kYaw).value();
  p.front_spin = mo.rates(kFrontSpin).value();
  p.rear_velocity = {mo.rates(kX).value(), mo.rates(kY).value()};
  p.front_contact = {mo.kin.front_contact(0).value(), mo.kin.front_contact(1).value()};
  p.rear_centre = {mo.kin.p[kRearWheel](0).value(), mo.kin.p[kRearWheel](1).value()};
  return p;
}

std::string label_real(int index, int reals) {
  if (index == 0) return "castor";
  if (reals == 2) return "capsize";
  return "real";
}

// Labelled roots and Routh-Hurwitz stability of s^4 + a1 s^3 + a2 s^2 + a3 s + a4.
TurnEigen from_quartic(const std::array<double, 5>& a) {
  TurnEigen e;
  e.quartic = a;
  const QuarticRoots r = quartic_roots(a);
  std::vector<double> reals;
  reals.reserve(4);
  e.values.reserve(4);
  for (int i = 0; i < 4; ++i) {
    if (i < 2 * r.pairs)
      e.values.push_back({r.s[i], "weave"});
    else
      reals.push_back(r.s[i].real());
  }
  std::sort(reals.begin(), reals.end());
  for (std::size_t i = 0; i < reals.size(); ++i)
    e.values.push_back({Complex(reals[i], 0.0), label_real(static_cast<int>(i), static_cast<int>(reals.size()))});
  const double a1 = a[1], a2 = a[2], a3 = a[3], a4 = a[4];
  e.stable = a1 > 0 && a2 > 0 && a3 > 0 && a4 > 0 && a1 * a2 * a3 - a3 * a3 - a1 * a1 * a4 > 0;
  return e;
}

// Monic polynomial coefficients from roots: prod (s - r_i), coefficients c[k] of s^(n-k).
template <std::size_t N>
std::array<Complex, N + 1> poly_from_roots(const std::array<Complex, N>& r) {
  std::array<Complex, N + 1> c{};
  c[0] = 1;
  for (std::size_t i = 0; i < N; ++i) {
    for (std::size_t k = i + 1; k > 0; --k) c[k] -= r[i] * c[k - 1];
  }
  return c;
}

struct Jacobians {
  Eigen::Matrix<double, 5, 5> free;
  Eigen::Matrix4d held;
};

Jacobians state_matrices(const Pass& p) {
  // Free rolling: unknown accelerations [q0'', q1'', spin'] (columns 4, 5, 7).
  Eigen::Matrix3d M3;
  M3 << p.J.col(4), p.J.col(5), p.J.col(7);
  Eigen::Matrix<double, 3, 5> N;  // d/d[q0, q1, q0', q1', spin]
  N << p.J.col(0), p.J.col(1), p.J.col(2), p.J.col(3), p.J.col(6);
  Jacobians j;
  j.free.setZero();
  j.free(0, 2) = 1;
  j.free(1, 3) = 1;
  j.free.bottomRows<3>() = -M3.partialPivLu().solve(N);
  // Held rate: lean and steer equations only, spin fixed.
  const Eigen::Matrix2d M = p.J.block<2, 2>(0, 4), C = p.J.block<2, 2>(0, 2), K = p.J.block<2, 2>(0, 0);
  const Eigen::PartialPivLU<Eigen::Matrix2d> lu(M);
  j.held.setZero();
  j.held.topRightCorner<2, 2>().setIdentity();
  j.held.bottomLeftCorner<2, 2>() = -lu.solve(K);
  j.held.bottomRightCorner<2, 2>() = -lu.solve(C);
  return j;
}

// Benchmark convention: delta = -steer, so every coordinate pair (lean, steer, lean', steer', spin)
// maps by S = diag(1, -1, 1, -1, 1) and A -> S A S (the same eigenvalues).
template <class Mat>
Mat to_benchmark(const Mat& A, const std::vector<int>& flip) {
  Mat B = A;
  for (int i = 0; i < A.rows(); ++i)
    for (int j = 0; j < A.cols(); ++j) {
      const bool fi = std::find(flip.begin(), flip.end(), i) != flip.end();
      const bool fj = std::find(flip.begin(), flip.end(), j) != flip.end();
      if (fi != fj) B(i, j) = -A(i, j);
    }
  return B;
}

void linearise_turn(const Pass& p, Turn& t) {
  const Jacobians j = state_matrices(p);
  // Free rolling: deflate the structural zero.
  const Eigen::EigenSolver<Eigen::Matrix<double, 5, 5>> es(j.free, false);
  std::array<Complex, 5> ev{};
  for (int i = 0; i < 5; ++i) ev[static_cast<std::size_t>(i)] = es.eigenvalues()(i);
  double smallest = std::abs(ev[0]);
  for (const Complex& z : ev) smallest = std::min(smallest, std::abs(z));
  t.structural_zero = smallest;
  const auto c5 = poly_from_roots<5>(ev);  // c5[5] = -prod ~ 0 (dropped)
  t.free_rolling = from_quartic({1.0, c5[1].real(), c5[2].real(), c5[3].real(), c5[4].real()});
  const Eigen::EigenSolver<Eigen::Matrix4d> eh(j.held, false);
  std::array<Complex, 4> e4{};
  for (int i = 0; i < 4; ++i) e4[static_cast<std::size_t>(i)] = eh.eigenvalues()(i);
  const auto c4 = poly_from_roots<4>(e4);
  t.held_rate = from_quartic({1.0, c4[1].real(), c4[2].real(), c4[3].real(), c4[4].real()});
}

void check_inputs(double speed, double lean) {
  if (!(speed > 0) || !std::isfinite(speed)) throw NoTurn("speed must be a positive number");
  if (!std::isfinite(lean) || !(std::abs(lean) < std::numbers::pi / 2))
    throw NoTurn("lean must be finite and below 90 degrees in magnitude");
}

Turn make_turn(const Whipple& m, const Pass& p, double lean_mb, double steer_mb, double spin, bool linearise) {
  Turn t;
  const double rR = m.rear_wheel.r;
  t.spin = spin;
  t.speed = rR * spin;
  t.lean = lean_mb;
  t.steer = -steer_mb;
  t.pitch = p.pitch;
  t.steer_torque = -p.F(1);
  t.lean_residual = std::abs(p.F(0));
  t.front_spin = p.front_spin;
  t.yaw_rate = -p.yaw_rate;  // benchmark yaw about the downward z
  if (std::abs(p.yaw_rate) > 0) {
    // Centre of the rigid rotation about the vertical: c = p + (z x v) / w (multibody axes).
    const Eigen::Vector2d v = p.rear_velocity;
    const Eigen::Vector2d c(-v(1) / p.yaw_rate, v(0) / p.yaw_rate);
    const double R = c.norm();
    t.radius = p.yaw_rate < 0 ? R : -R;  // positive turning right (benchmark)
    t.front_radius = (p.front_contact - c).norm();
    t.rear_centre_radius = (p.rear_centre - c).norm();
    t.centre = {c(0), -c(1)};
    t.lateral_acceleration = t.speed * t.speed / t.radius / m.g;
  } else {
    t.radius = std::numeric_limits<double>::infinity();
    t.front_radius = t.rear_centre_radius = t.radius;
    t.centre = {0.0, t.radius};
  }
  t.front_contact = {p.front_contact(0), -p.front_contact(1)};
  if (linearise) linearise_turn(p, t);
  return t;
}

double upright_pitch(const Whipple& m) {
  return equilibrium_pitch(m);
}

}  // namespace

long evaluation_count() { return g_evaluations.load(); }
void reset_evaluation_count() { g_evaluations = 0; }

Turn turn_at(const Whipple& m, double speed, double lean, double steer_guess, double pitch_guess, bool linearise) {
  check_inputs(speed, lean);
  ++g_evaluations;
  const double spin = speed / m.rear_wheel.r;
  double steer = -steer_guess, pitch = pitch_guess;
  Pass p;
  bool converged = false;
  for (int it = 0; it < 40; ++it) {
    p = pass(m, lean, steer, spin, pitch);
    pitch = p.pitch;
    const double slope = p.J(0, 1);
    if (!(std::abs(slope) > 0) || !std::isfinite(slope)) break;
    double step = p.F(0) / slope;
    if (std::abs(step) > 0.3) step = std::copysign(0.3, step);  // damped far from the root
    steer -= step;
    if (std::abs(step) <= 1e-14 * (1 + std::abs(steer))) {
      converged = true;
      break;
    }
  }
  if (!converged) throw NoTurn("no steer holds a steady turn at this speed and lean");
  p = pass(m, lean, steer, spin, pitch);
  return make_turn(m, p, lean, steer, spin, linearise);
}

Turn solve_turn(const Whipple& m, double speed, double lean) {
  check_inputs(speed, lean);
  // Upright linear estimate: K(v) [phi; steer] = [0; T] gives steer = -K00 / K01 phi.
  const Linearisation up = linearise_at(m, speed);
  const double k01 = up.K(0, 1);
  const double ratio = std::abs(k01) > 1e-12 ? -up.K(0, 0) / k01 : 0.0;
  constexpr double kStep = 0.05;  // rad of lean per continuation step
  const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(lean) / kStep)));
  double pitch = upright_pitch(m);
  double prev_lean = 0, prev_steer = 0;  // benchmark delta
  double cur_lean = 0, cur_steer = 0;
  for (int k = 1; k <= steps; ++k) {
    const double l = lean * k / steps;
    double guess;
    if (k == 1)
      guess = -ratio * l;  // benchmark delta = -steer_mb
    else
      guess = cur_steer + (cur_steer - prev_steer) / (cur_lean - prev_lean) * (l - cur_lean);
    Turn t = turn_at(m, speed, l, guess, pitch, k == steps);
    if (k == steps) return t;
    prev_lean = cur_lean;
    prev_steer = cur_steer;
    cur_lean = l;
    cur_steer = t.steer;
    pitch = t.pitch;
  }
  return turn_at(m, speed, lean, -ratio * lean, pitch);
}

Turn solve_turn_radius(const Whipple& m, double speed, double radius) {
  if (!(std::abs(radius) > 0) || !std::isfinite(radius)) throw NoTurn("radius must be a finite non-zero number");
  // Secant on the curvature 1/R(lean) from the point-mass estimate tan(lean) = v^2 / (g R).
  double l0 = std::atan(speed * speed / (m.g * radius));
  Turn t0 = solve_turn(m, speed, l0);
  double f0 = 1 / t0.radius - 1 / radius;
  double l1 = l0 * 1.02;
  Turn t1 = turn_at(m, speed, l1, t0.steer * 1.02, t0.pitch);
  double f1 = 1 / t1.radius - 1 / radius;
  for (int it = 0; it < 50 && std::abs(f1) > 1e-14 / std::abs(radius) * 1e-0; ++it) {
    if (f1 == f0) break;
    const double l2 = l1 - f1 * (l1 - l0) / (f1 - f0);
    const double guess = t1.steer + (t1.steer - t0.steer) / (l1 - l0) * (l2 - l1);
    l0 = l1;
    f0 = f1;
    t0 = t1;
    l1 = l2;
    t1 = turn_at(m, speed, l1, guess, t0.pitch);
    f1 = 1 / t1.radius - 1 / radius;
    if (std::abs(l1 - l0) < 1e-15) break;
  }
  if (!(std::abs(f1) * std::abs(radius) < 1e-9)) throw NoTurn("no steady turn of that radius at this speed");
  return t1;
}

Turn hands_free_at(const Whipple& m, double lean, double steer_guess, double speed_guess, double pitch_guess) {
  check_inputs(speed_guess, lean);
  ++g_evaluations;
  const double rR = m.rear_wheel.r;
  double steer = -steer_guess, spin = speed_guess / rR, pitch = pitch_guess;
  Pass p;
  bool converged = false;
  for (int it = 0; it < 50; ++it) {
    p = pass(m, lean, steer, spin, pitch);
    pitch = p.pitch;
    Eigen::Matrix2d J;
    J << p.J(0, 1), p.J(0, 6), p.J(1, 1), p.J(1, 6);
    Eigen::Vector2d step = J.fullPivLu().solve(p.F.head<2>());
    if (!step.allFinite()) break;
    const double scale = std::max(std::abs(step(0)) / 0.3, std::abs(step(1)) / (0.3 * spin + 1e-9));
    if (scale > 1) step /= scale;
    steer -= step(0);
    spin -= step(1);
    if (std::abs(step(0)) <= 1e-14 * (1 + std::abs(steer)) && std::abs(step(1)) <= 1e-14 * (1 + std::abs(spin))) {
      converged = true;
      break;
    }
  }
  if (!converged || !(spin > 0)) throw NoTurn("no hands-free steady turn found at this lean");
  p = pass(m, lean, steer, spin, pitch);
  return make_turn(m, p, lean, steer, spin, true);
}

RawLinearisation raw_free_rolling(const Whipple& m, double lean, double steer, double spin, double pitch_guess) {
  const Pass p = pass(m, lean, -steer, spin, pitch_guess);
  const Jacobians j = state_matrices(p);
  const Eigen::Matrix<double, 5, 5> A = to_benchmark(j.free, {1, 3});
  RawLinearisation r;
  r.F = {p.F(0), -p.F(1), p.F(2)};
  for (int i = 0; i < 5; ++i)
    for (int k = 0; k < 5; ++k) r.A[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = A(i, k);
  const Eigen::EigenSolver<Eigen::Matrix<double, 5, 5>> es(A, false);
  for (int i = 0; i < 5; ++i) r.eigenvalues[static_cast<std::size_t>(i)] = es.eigenvalues()(i);
  return r;
}

}  // namespace bikestab::turns
