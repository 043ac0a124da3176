// A rigid body's mass properties in the benchmark frame (x forward, y right, z down, origin at
// the rear-wheel contact): mass, mass centre and inertia tensor about the mass centre. The one
// arithmetic of combining bodies exactly (parallel-axis theorem, rotations), used by the added
// loads (core/loads/loads.h) and by the rider lumped into the rear frame (core/rider/).
#pragma once

#include <Eigen/Dense>

namespace bikestab::loads {

struct RigidBody {
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about com, in the frame of com
};

// m ([d]^T [d]) = m (|d|^2 1 - d d^T): the inertia of a point mass m at offset d.
inline Eigen::Matrix3d point_inertia(double m, const Eigen::Vector3d& d) {
  return m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
}

// The body as seen from a frame in which its own axes have orientation R (v_frame = R v_body):
// R I R^T.
inline Eigen::Matrix3d rotate_inertia(const Eigen::Matrix3d& R, const Eigen::Matrix3d& I) {
  return R * I * R.transpose();
}

// The two bodies as one rigid body (each inertia moved to the common mass centre).
inline RigidBody combine(const RigidBody& a, const RigidBody& b) {
  RigidBody out;
  out.mass = a.mass + b.mass;
  out.com = (a.mass * a.com + b.mass * b.com) / out.mass;
  out.inertia = a.inertia + point_inertia(a.mass, a.com - out.com) + b.inertia + point_inertia(b.mass, b.com - out.com);
  return out;
}

// The body that, combined with `part`, gives `total`: combine's inverse (exact up to round-off;
// the caller checks that what remains has a positive mass).
inline RigidBody remove(const RigidBody& total, const RigidBody& part) {
  RigidBody out;
  out.mass = total.mass - part.mass;
  out.com = (total.mass * total.com - part.mass * part.com) / out.mass;
  out.inertia =
      total.inertia - part.inertia - point_inertia(part.mass, part.com - total.com) - point_inertia(out.mass, out.com - total.com);
  return out;
}

}  // namespace bikestab::loads
