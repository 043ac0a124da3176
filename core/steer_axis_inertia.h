// The front frame's inertia given as JBike6 and BicycleParameters issues #39 and #65 ask for it:
// in axes aligned with the steer axis, and about the steer axis itself (the inertia a user can
// measure by swinging the front assembly about its bearings, or read from CAD in those axes).
//
// Axes (docs/BICYCLEPARAMETERS.md, "Steer-axis inertia"): at the front frame's mass centre,
// z_s along the steer axis pointing down, (sin lam, 0, cos lam) in the benchmark axes; x_s
// perpendicular to it in the symmetry plane, pointing forward, (cos lam, 0, -sin lam); y as the
// benchmark's. Given
//   I_steer_axis  the moment about the steer axis itself (the line through the front contact's
//                 trail point (w + c, 0) with the tilt lam), which by the parallel-axis theorem is
//                 I_zs + mH d^2, d the distance of the mass centre (xH, zH) from the axis;
//   I_perp        the moment about x_s through the mass centre;
//   I_product     the product of inertia I_xs_zs (with the tensor's sign convention of IHxz:
//                 the off-diagonal element of the inertia matrix) about the mass centre;
// the benchmark's IHxx, IHxz, IHzz are the exact rotation of [[I_perp, I_product],[I_product, I_zs]]
// by lam; w, c, lam, xH, zH, mH are the bicycle's. IHyy is unchanged (y is shared).
#pragma once

#include "core/parameters.h"

namespace bikestab {

struct SteerAxisInertia {
  double I_steer_axis = 0, I_perp = 0, I_product = 0;
};

// Sets p.IHxx, p.IHxz, p.IHzz from `s` and the rest of p.
void apply_steer_axis_inertia(Params& p, const SteerAxisInertia& s);
// The inverse: p's front frame in those terms.
SteerAxisInertia steer_axis_inertia(const Params& p);
// The distance of the front frame's mass centre from the steer axis.
double steer_axis_distance(const Params& p);

}  // namespace bikestab
