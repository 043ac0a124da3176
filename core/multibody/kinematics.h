// Nonlinear kinematics of the Whipple bicycle (whipple.h), templated on the scalar so that
// the same code runs in double, in forward-mode AD (linearise.h) and in TimeDual (the time
// derivatives that give accelerations, dynamics.h).
//
// Coordinates (z up, x forward, y left; docs/MULTIBODY.md):
//   c = [x, y, yaw, lean, rear spin, pitch, steer, front spin]
// x, y: rear contact point on the ground. Orientations, world <- body:
//   yaw-lean frame  Ai = Rz(yaw) Rx(lean)       (the rear wheel's non-spinning frame)
//   rear frame      A3 = Ai Ry(pitch)
//   front frame     A4 = A3 R(e, steer)         (e: steer axis, fixed in frame 3)
// The rear wheel spins about Ai y, the front wheel about A4 y; both are axisymmetric, so
// x, y and the two spin angles never enter the geometry: a Pose holds the other four.
//
// Every velocity is linear in the coordinate rates c': v = Jv(pose) c', w = Jw(pose) c'.
// Constraints, at the velocity level (Jslip c' = 0):
//   rows 0, 1: the rear contact point of the rear wheel has no horizontal velocity (its
//              vertical velocity is zero by the choice of coordinates);
//   rows 2-4:  the front contact point of the front wheel has zero velocity; row 4 is the
//              time derivative of the holonomic front-contact constraint h(lean, pitch, steer) = 0.
// The front contact is the rim point lowest along the ground normal z:
//   n = A4 y (axle), u = z - (z.n) n, contact = G5 - rF u / |u|   (|u| > 0 unless the wheel lies flat).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "core/multibody/whipple.h"

namespace bikestab::multibody {

template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Mat3 = Eigen::Matrix<S, 3, 3>;

enum Coord : int { kX = 0, kY, kYaw, kLean, kRearSpin, kPitch, kSteer, kFrontSpin };
inline constexpr int kCoords = 8;
enum Body : int { kRearWheel = 0, kRearFrame, kFrontFrame, kFrontWheel };
inline constexpr int kBodies = 4;

template <class S>
using Jacobian = Eigen::Matrix<S, 3, kCoords>;

template <class S>
struct Pose {
  S yaw, lean, pitch, steer;
};

template <class S>
Mat3<S> rot_x(const S& a) {
  using std::cos;
  using std::sin;
  const S c = cos(a), s = sin(a);
  Mat3<S> R;
  R << S(1.0), S(0.0), S(0.0), S(0.0), c, -s, S(0.0), s, c;
  return R;
}

template <class S>
Mat3<S> rot_y(const S& a) {
  using std::cos;
  using std::sin;
  const S c = cos(a), s = sin(a);
  Mat3<S> R;
  R << c, S(0.0), s, S(0.0), S(1.0), S(0.0), -s, S(0.0), c;
  return R;
}

template <class S>
Mat3<S> rot_z(const S& a) {
  using std::cos;
  using std::sin;
  const S c = cos(a), s = sin(a);
  Mat3<S> R;
  R << c, -s, S(0.0), s, c, S(0.0), S(0.0), S(0.0), S(1.0);
  return R;
}

// Rotation by angle a about the unit axis e (Rodrigues): c I + s [e]x + (1 - c) e e^T.
template <class S>
Mat3<S> rot_axis(const Vec3d& e, const S& a) {
  using std::cos;
  using std::sin;
  const S c = cos(a), s = sin(a);
  const S k = S(1.0) - c;
  Mat3<S> R;
  R << c + k * (e.x() * e.x()), k * (e.x() * e.y()) - s * e.z(), k * (e.x() * e.z()) + s * e.y(),
      k * (e.y() * e.x()) + s * e.z(), c + k * (e.y() * e.y()), k * (e.y() * e.z()) - s * e.x(),
      k * (e.z() * e.x()) - s * e.y(), k * (e.z() * e.y()) + s * e.x(), c + k * (e.z() * e.z());
  return R;
}

template <class S>
Vec3<S> cross(const Vec3<S>& a, const Vec3<S>& b) {
  return Vec3<S>(a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(), a.x() * b.y() - a.y() * b.x());
}

template <class S>
Vec3<S> lift(const Vec3d& x) {
  return Vec3<S>(S(x.x()), S(x.y()), S(x.z()));
}

// Velocity Jacobian of a point at r from a body point with angular-velocity Jacobian Jw:
// column j is Jw_j x r. Columns x, y of an angular Jacobian are zero and skipped.
template <class S>
void add_cross_columns(Jacobian<S>& out, const Jacobian<S>& Jw, const Vec3<S>& r) {
  for (int j = kYaw; j < kCoords; ++j) {
    const Vec3<S> w = Jw.col(j);
    out.col(j) += cross<S>(w, r);
  }
}

// Positions from the rear contact point, in world axes, and the Jacobians.
template <class S>
struct Kinematics {
  std::array<Mat3<S>, kBodies> R;  // body axes (wheels: without their spin), world <- body
  std::array<Vec3<S>, kBodies> p;  // mass centres
  std::array<Jacobian<S>, kBodies> Jv, Jw;
  Eigen::Matrix<S, 5, kCoords> Jslip;  // rear contact x, y; front contact x, y, z
  Vec3<S> front_contact;
};

template <class S>
Kinematics<S> kinematics(const Whipple& m, const Pose<S>& q) {
  Kinematics<S> k;
  const Mat3<S> Ryaw = rot_z(q.yaw);
  const Mat3<S> Ai = Ryaw * rot_x(q.lean);
  const Mat3<S> A3 = Ai * rot_y(q.pitch);
  const Mat3<S> A4 = A3 * rot_axis(m.steer_axis, q.steer);
  k.R = {Ai, A3, A4, A4};

  // Angular-velocity Jacobians: each body adds its joint axis to its parent's.
  Jacobian<S> Jw_i = Jacobian<S>::Zero();
  Jw_i.col(kYaw) = Vec3<S>(S(0.0), S(0.0), S(1.0));
  Jw_i.col(kLean) = Ryaw.col(0);
  Jacobian<S>& Jw2 = k.Jw[kRearWheel];
  Jacobian<S>& Jw3 = k.Jw[kRearFrame];
  Jacobian<S>& Jw4 = k.Jw[kFrontFrame];
  Jacobian<S>& Jw5 = k.Jw[kFrontWheel];
  Jw2 = Jw_i;
  Jw2.col(kRearSpin) = Ai.col(1);
  Jw3 = Jw_i;
  Jw3.col(kPitch) = Ai.col(1);
  Jw4 = Jw3;
  Jw4.col(kSteer) = A3 * lift<S>(m.steer_axis);
  Jw5 = Jw4;
  Jw5.col(kFrontSpin) = A4.col(1);

  // Points along the chain: rear wheel centre, rear frame mass centre, steer point,
  // front frame mass centre, front wheel centre.
  const Vec3<S> p2 = Ai.col(2) * S(m.rear_wheel.r);
  Jacobian<S> Jv2 = Jacobian<S>::Zero();
  Jv2(0, kX) = S(1.0);
  Jv2(1, kY) = S(1.0);
  add_cross_columns(Jv2, Jw_i, p2);

  const Vec3<S> r3 = A3 * lift<S>(m.rear_frame.com);
  Jacobian<S> Jv3 = Jv2;
  add_cross_columns(Jv3, Jw3, r3);

  const Vec3<S> rs = A3 * lift<S>(m.steer_point);
  Jacobian<S> Jvs = Jv2;
  add_cross_columns(Jvs, Jw3, rs);

  const Vec3<S> r4 = A4 * lift<S>(m.front_frame.com);
  Jacobian<S> Jv4 = Jvs;
  add_cross_columns(Jv4, Jw4, r4);

  const Vec3<S> r5 = A4 * lift<S>(m.front_wheel_centre);
  Jacobian<S> Jv5 = Jvs;
  add_cross_columns(Jv5, Jw4, r5);

  const Vec3<S> ps = p2 + rs;
  k.p = {p2, p2 + r3, ps + r4, ps + r5};
  k.Jv = {Jv2, Jv3, Jv4, Jv5};

  // Rear contact: the wheel point at -p2 from the centre.
  Jacobian<S> slip_rear = Jv2;
  add_cross_columns(slip_rear, Jw2, Vec3<S>(-p2));
  // Front contact: the rim point lowest along z.
  using std::sqrt;
  const Vec3<S> n = A4.col(1);
  const Vec3<S> u = Vec3<S>(S(0.0), S(0.0), S(1.0)) - n * n.z();
  const S u_norm = sqrt(u.x() * u.x() + u.y() * u.y() + u.z() * u.z());
  const S scale = S(S(-m.front_wheel.r) / u_norm);
  const Vec3<S> rc = u * scale;
  Jacobian<S> slip_front = Jv5;
  add_cross_columns(slip_front, Jw5, rc);
  k.front_contact = k.p[kFrontWheel] + rc;

  k.Jslip.row(0) = slip_rear.row(0);
  k.Jslip.row(1) = slip_rear.row(1);
  k.Jslip.row(2) = slip_front.row(0);
  k.Jslip.row(3) = slip_front.row(1);
  k.Jslip.row(4) = slip_front.row(2);
  return k;
}

// Height of the front contact point above the ground (the holonomic constraint, zero when the
// front wheel touches): centre height minus rF sqrt(1 - n_z^2), n the front axle.
template <class S>
S front_contact_height(const Whipple& m, const S& lean, const S& pitch, const S& steer) {
  using std::sqrt;
  const Mat3<S> Ai = rot_x(lean);
  const Mat3<S> A3 = Ai * rot_y(pitch);
  const Mat3<S> A4 = A3 * rot_axis(m.steer_axis, steer);
  const S centre_z = Ai(2, 2) * S(m.rear_wheel.r) + (A3.row(2) * lift<S>(m.steer_point))(0) +
                     (A4.row(2) * lift<S>(m.front_wheel_centre))(0);
  const S& nz = A4(2, 1);
  return centre_z - S(m.front_wheel.r) * sqrt(S(1.0) - nz * nz);
}

}  // namespace bikestab::multibody
