// The linearised Whipple bicycle in canonical form (Meijaard et al. 2007, eq. 5.3):
//   M q'' + v C1 q' + (g K0 + v^2 K2) q = f,   q = [phi (lean), delta (steer)].
// Closed form of Appendix A, templated on the scalar so that the same code gives derivatives
// with respect to every parameter by forward-mode automatic differentiation.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "core/parameters.h"

namespace bikestab {

template <class T>
using Mat2 = Eigen::Matrix<T, 2, 2>;

template <class T>
struct BasicCanonical {
  Mat2<T> M, C1, K0, K2;
  T g;  // kept with the matrices: K = g K0 + v^2 K2
};
using Canonical = BasicCanonical<double>;

// Spin angular momentum per unit speed of a wheel, Iyy / r; a zero-radius wheel with zero
// spin inertia (a skate, validated) contributes nothing instead of 0/0.
template <class T>
T spin_per_speed(const T& Iyy, const T& r) {
  if (r == T(0)) return T(0);
  return Iyy / r;
}

// Appendix A of Meijaard et al. (2007). T = total, A = front assembly (H + F).
template <class T>
BasicCanonical<T> canonical_matrices(const BasicParams<T>& p) {
  using std::cos;
  using std::sin;
  const T sl = sin(p.lam), cl = cos(p.lam);

  const T mT = p.mR + p.mB + p.mH + p.mF;
  const T xT = (p.xB * p.mB + p.xH * p.mH + p.w * p.mF) / mT;
  const T zT = (-p.rR * p.mR + p.zB * p.mB + p.zH * p.mH - p.rF * p.mF) / mT;
  const T ITxx = p.IRxx + p.IBxx + p.IHxx + p.IFxx + p.mR * p.rR * p.rR + p.mB * p.zB * p.zB +
                 p.mH * p.zH * p.zH + p.mF * p.rF * p.rF;
  const T ITxz = p.IBxz + p.IHxz - p.mB * p.xB * p.zB - p.mH * p.xH * p.zH + p.mF * p.w * p.rF;
  const T IRzz = p.IRxx, IFzz = p.IFxx;
  const T ITzz = IRzz + p.IBzz + p.IHzz + IFzz + p.mB * p.xB * p.xB + p.mH * p.xH * p.xH + p.mF * p.w * p.w;

  const T mA = p.mH + p.mF;
  const T xA = (p.xH * p.mH + p.w * p.mF) / mA;
  const T zA = (p.zH * p.mH - p.rF * p.mF) / mA;
  const T IAxx = p.IHxx + p.IFxx + p.mH * (p.zH - zA) * (p.zH - zA) + p.mF * (p.rF + zA) * (p.rF + zA);
  const T IAxz = p.IHxz - p.mH * (p.xH - xA) * (p.zH - zA) + p.mF * (p.w - xA) * (p.rF + zA);
  const T IAzz = p.IHzz + IFzz + p.mH * (p.xH - xA) * (p.xH - xA) + p.mF * (p.w - xA) * (p.w - xA);
  const T uA = (xA - p.w - p.c) * cl - zA * sl;
  const T IAll = mA * uA * uA + IAxx * sl * sl + T(2) * IAxz * sl * cl + IAzz * cl * cl;
  const T IAlx = -mA * uA * zA + IAxx * sl + IAxz * cl;
  const T IAlz = mA * uA * xA + IAxz * sl + IAzz * cl;

  const T mu = p.c / p.w * cl;
  const T SR = spin_per_speed(p.IRyy, p.rR);
  const T SF = spin_per_speed(p.IFyy, p.rF);
  const T ST = SR + SF;
  const T SA = mA * uA + mu * mT * xT;

  BasicCanonical<T> out;
  out.g = p.g;
  out.M << ITxx, IAlx + mu * ITxz, IAlx + mu * ITxz, IAll + T(2) * mu * IAlz + mu * mu * ITzz;
  out.K0 << mT * zT, -SA, -SA, -SA * sl;
  out.K2 << T(0), (ST - mT * zT) / p.w * cl, T(0), (SA + SF * sl) / p.w * cl;
  out.C1 << T(0), mu * ST + SF * cl + ITxz / p.w * cl - mu * mT * zT, -(mu * ST + SF * cl),
      IAlz / p.w * cl + mu * (SA + ITzz / p.w * cl);
  return out;
}

}  // namespace bikestab
