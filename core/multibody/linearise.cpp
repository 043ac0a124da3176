#include "core/multibody/linearise.h"

#include <unsupported/Eigen/AutoDiff>

#include "core/multibody/dynamics.h"
#include "core/multibody/equilibrium.h"

namespace bikestab::multibody {

namespace {

// Derivative directions: q (0, 1), q' (2, 3), q'' (4, 5).
constexpr int kDirections = 6;
using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, kDirections, 1>>;

struct Derivatives {
  Mat2<double> dq_inertial, dqd_inertial, dqdd_inertial, dq_gravity;
};

// One forward-mode pass through the reduced equations, F = inertial + g gravity kept apart.
Derivatives differentiate(const Whipple& m, const State<double>& at, double pitch_guess) {
  State<AD> x;
  for (int i = 0; i < 2; ++i) {
    x.q(i) = AD(at.q(i), kDirections, i);
    x.qd(i) = AD(at.qd(i), kDirections, 2 + i);
    x.qdd(i) = AD(at.qdd(i), kDirections, 4 + i);
  }
  x.spin = AD(at.spin);
  const GeneralisedForces<AD> Q = generalised_forces(m, motion(m, x, pitch_guess));
  Derivatives d;
  for (int i = 0; i < 2; ++i) {
    const auto& di = Q.inertial(i).derivatives();
    const auto& gi = Q.gravity(i).derivatives();
    for (int j = 0; j < 2; ++j) {
      d.dq_inertial(i, j) = di(j);
      d.dqd_inertial(i, j) = di(2 + j);
      d.dqdd_inertial(i, j) = di(4 + j);
      d.dq_gravity(i, j) = gi(j);
    }
  }
  return d;
}

Mat2<double> snap_zeros(Mat2<double> A) {
  const double scale = A.cwiseAbs().maxCoeff();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      if (std::abs(A(i, j)) < kZeroSnap * scale) A(i, j) = 0;
  return A;
}

// Upright straight running at rear spin rate `spin`.
State<double> upright(double spin) {
  State<double> x;
  x.spin = spin;
  return x;
}

}  // namespace

ReducedJacobians reduced_jacobians(const Whipple& m, const State<double>& x, double pitch_guess) {
  check_model(m);
  const Derivatives d = differentiate(m, x, pitch_guess);
  return {d.dq_inertial + m.g * d.dq_gravity, d.dqd_inertial, d.dqdd_inertial};
}

Mat2<double> to_benchmark_convention(const Mat2<double>& A) {
  Mat2<double> B = A;
  B(0, 1) = -A(0, 1);
  B(1, 0) = -A(1, 0);
  return B;
}

Linearisation linearise_at(const Whipple& m, double v) {
  check_model(m);
  Linearisation out;
  out.speed = v;
  out.pitch = equilibrium_pitch(m);
  const Derivatives d = differentiate(m, upright(v / m.rear_wheel.r), out.pitch);
  out.M = d.dqdd_inertial;
  out.C = d.dqd_inertial;
  out.K = d.dq_inertial + m.g * d.dq_gravity;
  return out;
}

Canonical linearise(const Whipple& m, bool raw) {
  check_model(m);
  const double pitch = equilibrium_pitch(m);
  const Derivatives d = differentiate(m, upright(1.0 / m.rear_wheel.r), pitch);  // v = 1 m/s
  Canonical c;
  c.g = m.g;
  c.M = to_benchmark_convention(d.dqdd_inertial);
  c.C1 = to_benchmark_convention(d.dqd_inertial);
  c.K0 = to_benchmark_convention(d.dq_gravity);
  c.K2 = to_benchmark_convention(d.dq_inertial);
  if (!raw) {
    c.M = snap_zeros(c.M);
    c.C1 = snap_zeros(c.C1);
    c.K0 = snap_zeros(c.K0);
    c.K2 = snap_zeros(c.K2);
  }
  return c;
}

}  // namespace bikestab::multibody
