// The uncertainty of a bicycle with a rider (or added loads): as BicycleParameters does it
// (Bicycle.add_rider with its `uncertainties` ufloats), the rider is placed at the bicycle's
// nominal geometry and has no uncertainty of its own; the bicycle's parameter uncertainties
// propagate through the lumping of the rider into the rear frame (docs/RIDERS.md, "How sure a
// bicycle with a rider is"):
//
//   Sigma_combined = J Sigma J^T,   J = d combination / d bicycle parameters (26 x 26, exact)
//
// The combination of a fixed rigid body X (mass m_X, centre r) into a frame (mass m, centre
// b = (x, 0, z), inertia I) is m + m_X, (m b + m_X r)/(m + m_X) and I + I_X + mu P(b - r) with
// mu = m m_X/(m + m_X) and P(d) = |d|^2 1 - d d^T; J is its analytic derivative (identity on the
// parameters the combination does not touch). tests/rider_uncertainty_test.cpp checks J against
// finite differences and the standard deviations against BicycleParameters' own.
#pragma once

#include <Eigen/Core>

#include "core/loads/loads.h"
#include "core/param_uncertainty.h"

namespace bikestab::rider {

using ParamJacobian = Eigen::Matrix<double, 26, 26>;

// d with_body(p, f, combine(frame_body(p, f), added)) / dp, `added` held fixed.
ParamJacobian fixed_body_jacobian(const Params& p, loads::Frame f, const loads::RigidBody& added);

// The bicycle `p` with the fixed bodies combined into its frames (rear first, then front), as
// with_body(combine(...)) does.
Params with_fixed_bodies(const Params& p, const FixedBodies& bodies);

// The uncertainty of `combined`, which is `bicycle` with exact rigid bodies combined into its
// frames (what combined's frames hold beyond bicycle's: a rider, loads), from the bicycle's
// uncertainty `u`. When `u` is already that of a combination (u.fixed_bodies), the bodies compose
// and the uncertain numbers stay those of the bicycle below.
ParamUncertainty combined_uncertainty(const Params& bicycle, const Params& combined, const ParamUncertainty& u);

}  // namespace bikestab::rider
