#include "core/rider/combination_uncertainty.h"

#include <algorithm>
#include <cmath>

namespace bikestab::rider {

namespace {

struct FrameIndex {
  long x, z, m, Ixx, Iyy, Izz, Ixz;
};

FrameIndex frame_index(loads::Frame f) {
  auto at = [](std::string_view name) { return static_cast<long>(*param_index(name)); };
  if (f == loads::Frame::rear) return {at("xB"), at("zB"), at("mB"), at("IBxx"), at("IByy"), at("IBzz"), at("IBxz")};
  return {at("xH"), at("zH"), at("mH"), at("IHxx"), at("IHyy"), at("IHzz"), at("IHxz")};
}

bool same(const loads::RigidBody& a, const loads::RigidBody& b) {
  return a.mass == b.mass && a.com == b.com && a.inertia == b.inertia;
}

}  // namespace

ParamJacobian fixed_body_jacobian(const Params& p, loads::Frame f, const loads::RigidBody& added) {
  ParamJacobian J = ParamJacobian::Identity();
  const loads::RigidBody frame = loads::frame_body(p, f);
  const double m = frame.mass, mx = added.mass, mt = m + mx;
  const double mu = m * mx / mt, k = (mx / mt) * (mx / mt);  // mu and d mu / d m
  const Eigen::Vector3d d = frame.com - added.com;            // b - r
  const double dx = d.x(), dy = d.y(), dz = d.z();
  const FrameIndex i = frame_index(f);
  // mass centre
  J(i.x, i.x) = m / mt;
  J(i.x, i.m) = mx * dx / (mt * mt);
  J(i.z, i.z) = m / mt;
  J(i.z, i.m) = mx * dz / (mt * mt);
  // inertia: I + I_X + mu P(d); the frame's own inertia enters with 1 (the identity's diagonal)
  J(i.Ixx, i.z) = 2 * mu * dz;
  J(i.Ixx, i.m) = k * (dy * dy + dz * dz);
  J(i.Iyy, i.x) = 2 * mu * dx;
  J(i.Iyy, i.z) = 2 * mu * dz;
  J(i.Iyy, i.m) = k * (dx * dx + dz * dz);
  J(i.Izz, i.x) = 2 * mu * dx;
  J(i.Izz, i.m) = k * (dx * dx + dy * dy);
  J(i.Ixz, i.x) = -mu * dz;
  J(i.Ixz, i.z) = -mu * dx;
  J(i.Ixz, i.m) = -k * dx * dz;
  return J;
}

Params with_fixed_bodies(const Params& p, const FixedBodies& bodies) {
  Params out = p;
  if (bodies.rear)
    out = loads::with_body(out, loads::Frame::rear,
                           loads::combine(loads::frame_body(out, loads::Frame::rear), *bodies.rear));
  if (bodies.front)
    out = loads::with_body(out, loads::Frame::front,
                           loads::combine(loads::frame_body(out, loads::Frame::front), *bodies.front));
  return out;
}

ParamUncertainty combined_uncertainty(const Params& bicycle, const Params& combined, const ParamUncertainty& u) {
  auto bodies = std::make_shared<FixedBodies>();
  bodies->bicycle = u.fixed_bodies ? u.fixed_bodies->bicycle : bicycle;
  bodies->covariance = u.fixed_bodies ? u.fixed_bodies->covariance : u.matrix();
  ParamJacobian J = ParamJacobian::Identity();
  bool any = false;
  for (const loads::Frame f : {loads::Frame::rear, loads::Frame::front}) {
    const loads::RigidBody own = loads::frame_body(bodies->bicycle, f), total = loads::frame_body(combined, f);
    if (same(own, total)) continue;
    const loads::RigidBody added = loads::remove(total, own);
    (f == loads::Frame::rear ? bodies->rear : bodies->front) = added;
    // the two frames' entries are disjoint: the order of the factors does not matter
    J = fixed_body_jacobian(bodies->bicycle, f, added) * J;
    any = true;
  }
  if (!any) return u;
  ParamUncertainty out;
  ParamCovariance sigma = J * bodies->covariance * J.transpose();
  sigma = 0.5 * (sigma + sigma.transpose()).eval();
  for (std::size_t i = 0; i < Params::kCount; ++i)
    out.std[i] = std::sqrt(std::max(0.0, sigma(static_cast<long>(i), static_cast<long>(i))));
  out.covariance = sigma;
  out.fixed_bodies = std::move(bodies);
  return out;
}

}  // namespace bikestab::rider
