#include "core/steer_axis_inertia.h"

#include <cmath>

namespace bikestab {

double steer_axis_distance(const Params& p) {
  // the axis through (w + c, 0) along (sin lam, cos lam); the distance is the 2-D cross product
  return std::abs((p.xH - p.w - p.c) * std::cos(p.lam) - p.zH * std::sin(p.lam));
}

void apply_steer_axis_inertia(Params& p, const SteerAxisInertia& s) {
  const double d = steer_axis_distance(p);
  const double Izs = s.I_steer_axis - p.mH * d * d;
  const double sl = std::sin(p.lam), cl = std::cos(p.lam);
  p.IHxx = cl * cl * s.I_perp + 2 * sl * cl * s.I_product + sl * sl * Izs;
  p.IHzz = sl * sl * s.I_perp - 2 * sl * cl * s.I_product + cl * cl * Izs;
  p.IHxz = -sl * cl * s.I_perp + (cl * cl - sl * sl) * s.I_product + sl * cl * Izs;
}

SteerAxisInertia steer_axis_inertia(const Params& p) {
  const double sl = std::sin(p.lam), cl = std::cos(p.lam);
  // the transposed rotation
  const double Ixs = cl * cl * p.IHxx - 2 * sl * cl * p.IHxz + sl * sl * p.IHzz;
  const double Izs = sl * sl * p.IHxx + 2 * sl * cl * p.IHxz + cl * cl * p.IHzz;
  const double Ixzs = sl * cl * (p.IHxx - p.IHzz) + (cl * cl - sl * sl) * p.IHxz;
  const double d = steer_axis_distance(p);
  return {Izs + p.mH * d * d, Ixs, Ixzs};
}

}  // namespace bikestab
