// Linearisation of the reduced nonlinear equations (dynamics.h) about upright straight
// running at forward speed v, by forward-mode automatic differentiation
// (Eigen::AutoDiffScalar with a fixed 6-vector of derivatives: q, q', q'').
//
//   F(q, q', q''; v) ~ M dq'' + C(v) dq' + K(v) dq,   M = dF/dq'', C = dF/dq', K = dF/dq
// at q = q' = q'' = 0, pitch = equilibrium_pitch, rear spin = v / rR.
// For a Whipple bicycle C(v) = v C1 and K(v) = g K0 + v^2 K2 (checked in the tests). F is
// linear in g (gravity is the only applied force): F = F_inertial + g F_gravity, so a single
// AD evaluation at v = 1 gives M, C1 = C(1), K2 = dF_inertial/dq and K0 = dF_gravity/dq.
#pragma once

#include "core/canonical.h"
#include "core/multibody/dynamics.h"
#include "core/multibody/whipple.h"

namespace bikestab::multibody {

// Matrices in the multibody convention: q = [lean, steer about the upward steer axis].
struct Linearisation {
  double speed = 0;  // m/s
  double pitch = 0;  // equilibrium pitch, rad
  Mat2<double> M, C, K;
};

// dF/dq, dF/dq', dF/dq'' of the reduced equations at any state (multibody convention), by the
// same AD pass; pitch_guess starts the pitch Newton (dynamics.h, solve_pitch).
struct ReducedJacobians {
  Mat2<double> dq, dqd, dqdd;
};
ReducedJacobians reduced_jacobians(const Whipple& m, const State<double>& x, double pitch_guess);

// The full linearisation at one speed (v >= 0), with the model's g.
Linearisation linearise_at(const Whipple& m, double v);

// q_benchmark = S q_multibody with S = diag(1, -1) (benchmark delta steers about the downward
// axis): A -> S A S, so only the off-diagonal entries change sign.
Mat2<double> to_benchmark_convention(const Mat2<double>& A);

// Entries below kZeroSnap times the largest entry of their matrix are round-off of entries that
// vanish analytically (C1(0,0), K2(0,0), K2(1,0)); they are set to exactly 0 so that the
// characteristic polynomial in v keeps its true degree (core/stability.h).
inline constexpr double kZeroSnap = 1e-13;

// The canonical matrices M, C1, K0, K2 and g, in the benchmark convention (Meijaard 2007:
// q = [phi, delta]), equilibrium pitch included. `raw` skips the zero snapping (tests).
Canonical linearise(const Whipple& m, bool raw = false);

}  // namespace bikestab::multibody
