#include "core/multibody/convert.h"

#include <cmath>

#include "core/multibody/equilibrium.h"
#include "core/multibody/kinematics.h"

namespace bikestab::multibody {

namespace {

// Benchmark axes (z down, y right) <-> multibody axes (z up, y left): diag(1, -1, -1).
Mat3d flip_inertia(double Ixx, double Iyy, double Izz, double Ixz) {
  Mat3d I;
  I << Ixx, 0, -Ixz, 0, Iyy, 0, -Ixz, 0, Izz;
  return I;
}

}  // namespace

Whipple model_from_benchmark(const Params& p) {
  std::vector<FieldError> errors;
  if (!(p.rR > 0))
    errors.push_back({"rR", format_number(p.rR),
                      "the multibody model needs a rolling rear wheel: rR > 0 (a zero radius is a skate; use the "
                      "closed-form model)"});
  if (!(p.rF > 0))
    errors.push_back({"rF", format_number(p.rF),
                      "the multibody model needs a rolling front wheel: rF > 0 (a zero radius is a skate; use the "
                      "closed-form model)"});
  if (!errors.empty()) throw ValidationError(std::move(errors));

  Whipple m;
  m.g = p.g;
  m.rear_wheel = {p.rR, p.mR, p.IRxx, p.IRyy};
  m.front_wheel = {p.rF, p.mF, p.IFxx, p.IFyy};
  m.rear_frame.m = p.mB;
  m.rear_frame.com = Vec3d(p.xB, 0, -p.zB - p.rR);
  m.rear_frame.I = flip_inertia(p.IBxx, p.IByy, p.IBzz, p.IBxz);
  m.steer_point = Vec3d(p.w + p.c, 0, -p.rR);
  m.steer_axis = Vec3d(-std::sin(p.lam), 0, std::cos(p.lam));
  m.front_frame.m = p.mH;
  m.front_frame.com = Vec3d(p.xH - p.w - p.c, 0, -p.zH);
  m.front_frame.I = flip_inertia(p.IHxx, p.IHyy, p.IHzz, p.IHxz);
  m.front_wheel_centre = Vec3d(-p.c, 0, p.rF);
  return m;
}

Params benchmark_from_model(const Whipple& m) {
  check_model(m);
  const double pitch = equilibrium_pitch(m);
  const Mat3d R = rot_y(pitch);  // frame 3 (= frame 4 at zero steer) in level axes
  const Vec3d G2(0, 0, m.rear_wheel.r);
  const Vec3d B = G2 + R * m.rear_frame.com;
  const Vec3d S = G2 + R * m.steer_point;
  const Vec3d e = R * m.steer_axis;
  const Vec3d H = S + R * m.front_frame.com;
  const Vec3d F = S + R * m.front_wheel_centre;
  if (!(e.z() > 0))
    throw ValidationError({{"steer axis", format_number(e.z()),
                            "the steer axis must point upwards at the equilibrium pitch " + format_number(pitch) +
                                " rad (its vertical component is " + format_number(e.z()) + ")"}});
  const Mat3d IB = R * m.rear_frame.I * R.transpose();
  const Mat3d IH = R * m.front_frame.I * R.transpose();

  Params p;
  p.g = m.g;
  p.w = F.x();
  p.lam = std::atan2(-e.x(), e.z());
  p.c = (S.x() - S.z() * e.x() / e.z()) - p.w;  // steer axis meets z = 0, minus w
  p.rR = m.rear_wheel.r;
  p.mR = m.rear_wheel.m;
  p.IRxx = m.rear_wheel.Ixx;
  p.IRyy = m.rear_wheel.Iyy;
  p.xB = B.x();
  p.zB = -B.z();
  p.mB = m.rear_frame.m;
  p.IBxx = IB(0, 0);
  p.IByy = IB(1, 1);
  p.IBzz = IB(2, 2);
  p.IBxz = -IB(0, 2);
  p.xH = H.x();
  p.zH = -H.z();
  p.mH = m.front_frame.m;
  p.IHxx = IH(0, 0);
  p.IHyy = IH(1, 1);
  p.IHzz = IH(2, 2);
  p.IHxz = -IH(0, 2);
  p.rF = m.front_wheel.r;
  p.mF = m.front_wheel.m;
  p.IFxx = m.front_wheel.Ixx;
  p.IFyy = m.front_wheel.Iyy;
  return p;
}

}  // namespace bikestab::multibody
