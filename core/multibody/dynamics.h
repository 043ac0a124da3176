// Nonlinear dynamics of the Whipple bicycle, reduced to the independent coordinates lean and
// steer, valid at any state (not only upright). Templated on the scalar (double or AD).
//
// Reduction by coordinate partitioning (docs/MULTIBODY.md):
//  1. configuration: pitch from the holonomic front-contact constraint h(lean, pitch, steer) = 0
//     (Newton, solve_pitch);
//  2. velocities: the five rolling constraints Jslip c' = 0 are solved for the dependent rates
//     [x', y', yaw', pitch', front spin'] given the independent ones u = [lean', steer',
//     rear spin']: c' = P u (P = `partial`, 8 x 3);
//  3. accelerations: the time derivative of the constraints, d/dt (Jslip c') = 0, obtained by
//     evaluating the kinematics in TimeDual at (c + t c'), gives the dependent accelerations;
//     the rear spin acceleration is State::spind (zero at constant speed, rear spin = v / rR);
//  4. Newton-Euler for the four bodies projected on the partial velocities (Kane's equations):
//       Q_k = sum_b V_bk . m_b (a_b + g z) + W_bk . (I_b alpha_b + w_b x I_b w_b),
//     V_bk = Jv_b P_k, W_bk = Jw_b P_k. Constraint forces do no virtual work and drop out.
// Q_0, Q_1 are the lean and steer torques needed for the motion: the reduced equations of the
// free bicycle are F(q, q', q''; v) = Q_{0,1} = 0. Q_2 is the torque that holds the rear wheel
// at constant spin (it is not applied to the lean and steer equations).
// Lean and steer here are the multibody (sevilla) coordinates: lean = benchmark phi, steer =
// -benchmark delta (the steer axis e points up, the benchmark's points down).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/multibody/kinematics.h"
#include "core/multibody/time_dual.h"

namespace bikestab::multibody {

template <class T>
using Vec2 = Eigen::Matrix<T, 2, 1>;

// The reduced state. spin = rear wheel spin rate, v / rR for forward speed v (rad/s).
template <class T>
struct State {
  Vec2<T> q = Vec2<T>::Zero();    // [lean, steer], rad
  Vec2<T> qd = Vec2<T>::Zero();   // rad/s
  Vec2<T> qdd = Vec2<T>::Zero();  // rad/s^2
  T spin = T(0.0);
  T spind = T(0.0);  // rear wheel spin acceleration, rad/s^2 (0: constant speed)
};

// The pitch that puts the front wheel on the ground at (lean, steer): Newton in double from
// `guess`, then one Newton step in T, which carries the exact first derivatives of the
// implicit function pitch(lean, steer). Throws std::domain_error when no contact is found.
template <class T>
T solve_pitch(const Whipple& m, const T& lean, const T& steer, double guess) {
  using D = TimeDual<double>;
  const double l = value_of(lean), s = value_of(steer);
  double b = guess, slope = 0;
  bool converged = false;
  for (int it = 0; it < 40; ++it) {
    const D h = front_contact_height<D>(m, D(l), D(b, 1.0), D(s));
    slope = h.b;
    if (!(std::abs(slope) > 0)) break;
    const double step = h.a / slope;
    b -= step;
    if (std::abs(step) <= 1e-15 * (1 + std::abs(b))) {
      converged = true;
      break;
    }
  }
  const double scale = m.rear_wheel.r + m.front_wheel.r;
  if (!converged || !(std::abs(front_contact_height<double>(m, l, b, s)) <= 1e-12 * scale))
    throw std::domain_error("no pitch puts the front wheel on the ground at lean " + std::to_string(l) +
                            " rad, steer " + std::to_string(s) + " rad");
  const T h = front_contact_height<T>(m, lean, T(b), steer);
  return T(T(b) - h / slope);
}

template <class T>
struct Motion {
  Pose<T> pose;
  Kinematics<T> kin;
  Eigen::Matrix<T, kCoords, 1> rates, accels;  // all eight coordinates
  Eigen::Matrix<T, kCoords, 3> partial;        // rates = partial * [lean', steer', rear spin']
  std::array<Jacobian<T>, kBodies> Jv_dot, Jw_dot;
  std::array<Vec3<T>, kBodies> v, w, a, alpha;  // mass-centre velocity, angular velocity, rates
  Eigen::Matrix<T, 5, 1> slip, slip_rate;       // constraint residuals (zero up to round-off)
};

// The dependent coordinates and the independent ones, in the order of the partition.
inline constexpr std::array<int, 5> kDependent = {kX, kY, kYaw, kPitch, kFrontSpin};
inline constexpr std::array<int, 3> kIndependent = {kLean, kSteer, kRearSpin};

template <class T>
Motion<T> motion(const Whipple& m, const State<T>& x, double pitch_guess) {
  Motion<T> mo;
  // 1. configuration (yaw = 0: the equations are invariant under yaw, x and y)
  mo.pose = {T(0.0), x.q(0), solve_pitch<T>(m, x.q(0), x.q(1), pitch_guess), x.q(1)};
  mo.kin = kinematics<T>(m, mo.pose);

  // 2. velocities: Ad c'_dep + Ai u = 0
  Eigen::Matrix<T, 5, 5> Ad;
  Eigen::Matrix<T, 5, 3> Ai;
  for (int j = 0; j < 5; ++j) Ad.col(j) = mo.kin.Jslip.col(kDependent[j]);
  for (int j = 0; j < 3; ++j) Ai.col(j) = mo.kin.Jslip.col(kIndependent[j]);
  const Eigen::PartialPivLU<Eigen::Matrix<T, 5, 5>> lu(Ad);
  const Eigen::Matrix<T, 5, 3> Bd = -lu.solve(Ai);
  mo.partial.setZero();
  for (int j = 0; j < 3; ++j) mo.partial(kIndependent[j], j) = T(1.0);
  for (int i = 0; i < 5; ++i) mo.partial.row(kDependent[i]) = Bd.row(i);
  const Vec3<T> u(x.qd(0), x.qd(1), x.spin);
  const Vec3<T> u_dot(x.qdd(0), x.qdd(1), x.spind);
  mo.rates = mo.partial * u;

  // 3. accelerations: the t-part of the kinematics at (pose + t pose') is dJ/dt
  using D = TimeDual<T>;
  const Pose<D> pose_t{D(mo.pose.yaw, mo.rates(kYaw)), D(mo.pose.lean, mo.rates(kLean)),
                       D(mo.pose.pitch, mo.rates(kPitch)), D(mo.pose.steer, mo.rates(kSteer))};
  const Kinematics<D> kt = kinematics<D>(m, pose_t);
  auto t_part = [](const auto& A) {
    using Out = Eigen::Matrix<T, std::decay_t<decltype(A)>::RowsAtCompileTime, kCoords>;
    Out out;
    for (int i = 0; i < out.rows(); ++i)
      for (int j = 0; j < kCoords; ++j) out(i, j) = A(i, j).b;
    return out;
  };
  const Eigen::Matrix<T, 5, kCoords> Jslip_dot = t_part(kt.Jslip);
  const Eigen::Matrix<T, 5, 1> bias = Jslip_dot * mo.rates;
  const Eigen::Matrix<T, 5, 1> acc_dep = -lu.solve(Eigen::Matrix<T, 5, 1>(Ai * u_dot + bias));
  mo.accels.setZero();
  for (int j = 0; j < 3; ++j) mo.accels(kIndependent[j]) = u_dot(j);
  for (int i = 0; i < 5; ++i) mo.accels(kDependent[i]) = acc_dep(i);
  mo.slip = mo.kin.Jslip * mo.rates;
  mo.slip_rate = mo.kin.Jslip * mo.accels + bias;

  for (int b = 0; b < kBodies; ++b) {
    mo.Jv_dot[b] = t_part(kt.Jv[b]);
    mo.Jw_dot[b] = t_part(kt.Jw[b]);
    mo.v[b] = mo.kin.Jv[b] * mo.rates;
    mo.w[b] = mo.kin.Jw[b] * mo.rates;
    mo.a[b] = mo.kin.Jv[b] * mo.accels + mo.Jv_dot[b] * mo.rates;
    mo.alpha[b] = mo.kin.Jw[b] * mo.accels + mo.Jw_dot[b] * mo.rates;
  }
  return mo;
}

inline double body_mass(const Whipple& m, int b) {
  switch (b) {
    case kRearWheel:
      return m.rear_wheel.m;
    case kRearFrame:
      return m.rear_frame.m;
    case kFrontFrame:
      return m.front_frame.m;
    default:
      return m.front_wheel.m;
  }
}

// Inertia tensor about the mass centre in body axes.
inline Mat3d body_inertia(const Whipple& m, int b) {
  auto wheel = [](const Wheel& w) { return Vec3d(w.Ixx, w.Iyy, w.Ixx).asDiagonal().toDenseMatrix(); };
  switch (b) {
    case kRearWheel:
      return wheel(m.rear_wheel);
    case kRearFrame:
      return m.rear_frame.I;
    case kFrontFrame:
      return m.front_frame.I;
    default:
      return wheel(m.front_wheel);
  }
}

// The same in world axes: R I R^T.
template <class T>
Mat3<T> world_inertia(const Whipple& m, const Motion<T>& mo, int b) {
  const Mat3<T> I = body_inertia(m, b).template cast<T>();
  return mo.kin.R[b] * I * mo.kin.R[b].transpose();
}

template <class T>
struct GeneralisedForces {
  Vec3<T> inertial = Vec3<T>::Zero();  // rows: lean, steer, rear spin
  Vec3<T> gravity = Vec3<T>::Zero();   // per unit g
};

template <class T>
GeneralisedForces<T> generalised_forces(const Whipple& m, const Motion<T>& mo) {
  GeneralisedForces<T> Q;
  for (int b = 0; b < kBodies; ++b) {
    const double mass = body_mass(m, b);
    const Mat3<T> I = world_inertia(m, mo, b);
    const Vec3<T> force = mo.a[b] * T(mass);
    const Vec3<T> Iw = I * mo.w[b];
    const Vec3<T> torque = I * mo.alpha[b] + cross<T>(mo.w[b], Iw);
    const Eigen::Matrix<T, 3, 3> V = mo.kin.Jv[b] * mo.partial;  // partial velocities
    const Eigen::Matrix<T, 3, 3> W = mo.kin.Jw[b] * mo.partial;
    for (int k = 0; k < 3; ++k) {
      Q.inertial(k) += V.col(k).dot(force) + W.col(k).dot(torque);
      Q.gravity(k) += T(mass) * V(2, k);
    }
  }
  return Q;
}

// F(q, q', q''; v): the lean and steer torques needed for the state, zero in free motion.
template <class T>
Vec2<T> reduced_equations(const Whipple& m, const State<T>& x, double pitch_guess) {
  const GeneralisedForces<T> Q = generalised_forces(m, motion(m, x, pitch_guess));
  return Vec2<T>(Q.inertial(0) + T(m.g) * Q.gravity(0), Q.inertial(1) + T(m.g) * Q.gravity(1));
}

// Kinetic plus potential energy of a motion (the power check in the tests).
template <class T>
T energy(const Whipple& m, const Motion<T>& mo) {
  T E = T(0.0);
  for (int b = 0; b < kBodies; ++b) {
    const double mass = body_mass(m, b);
    const Mat3<T> I = world_inertia(m, mo, b);
    E += T(0.5 * mass) * mo.v[b].dot(mo.v[b]) + T(0.5) * mo.w[b].dot(I * mo.w[b]) + T(mass * m.g) * mo.kin.p[b](2);
  }
  return E;
}

}  // namespace bikestab::multibody
