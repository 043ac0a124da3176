#include "core/loads/loads.h"

#include <cmath>

namespace bikestab::loads {

namespace {

Eigen::Matrix3d rotation_of(const Eigen::Vector3d& a) {
  return (Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

}  // namespace

RigidBody body_of(const Load& load) {
  RigidBody b;
  b.mass = load.mass;
  b.com = load.position;
  Eigen::Vector3d moments = Eigen::Vector3d::Zero();
  const double m = load.mass;
  switch (load.shape) {
    case Shape::point:
      break;
    case Shape::cuboid: {
      const Eigen::Vector3d s2 = load.sides.cwiseProduct(load.sides);
      moments = m / 12 * Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y());
      break;
    }
    case Shape::cylinder: {
      const double along = m * load.radius * load.radius / 2;
      const double across = m * (3 * load.radius * load.radius + load.length * load.length) / 12;
      moments = Eigen::Vector3d::Constant(across);
      moments[load.axis] = along;
      break;
    }
  }
  const Eigen::Matrix3d I = moments.asDiagonal();
  b.inertia = load.rotation.isZero() ? I : rotate_inertia(rotation_of(load.rotation), I);
  return b;
}

RigidBody frame_body(const Params& p, Frame f) {
  RigidBody b;
  const bool rear = f == Frame::rear;
  b.mass = rear ? p.mB : p.mH;
  b.com = rear ? Eigen::Vector3d(p.xB, 0, p.zB) : Eigen::Vector3d(p.xH, 0, p.zH);
  const double xx = rear ? p.IBxx : p.IHxx, yy = rear ? p.IByy : p.IHyy, zz = rear ? p.IBzz : p.IHzz,
               xz = rear ? p.IBxz : p.IHxz;
  b.inertia << xx, 0, xz, 0, yy, 0, xz, 0, zz;
  return b;
}

Params with_body(Params p, Frame f, const RigidBody& b) {
  const Eigen::Matrix3d& I = b.inertia;
  if (f == Frame::rear) {
    p.mB = b.mass;
    p.xB = b.com.x();
    p.zB = b.com.z();
    p.IBxx = I(0, 0);
    p.IByy = I(1, 1);
    p.IBzz = I(2, 2);
    p.IBxz = I(0, 2);
  } else {
    p.mH = b.mass;
    p.xH = b.com.x();
    p.zH = b.com.z();
    p.IHxx = I(0, 0);
    p.IHyy = I(1, 1);
    p.IHzz = I(2, 2);
    p.IHxz = I(0, 2);
  }
  return p;
}

Params add_loads(const Params& p, const std::vector<Load>& loads, const std::string& path) {
  Params out = p;
  for (const Frame f : {Frame::rear, Frame::front}) {
    RigidBody total;
    bool any = false;
    for (const auto& l : loads) {
      if (l.frame != f || l.mass == 0) continue;
      total = any ? combine(total, body_of(l)) : body_of(l);
      any = true;
    }
    if (!any) continue;
    // symmetric about the x-z plane: y of the mass centre, Ixy and Iyz (relative to the size of
    // the loads' own inertia about the frame's origin)
    const double scale = total.inertia.trace() + total.mass * total.com.squaredNorm();
    const double y = total.mass * std::abs(total.com.y()) * total.com.norm();
    const double off = std::max(std::abs(total.inertia(0, 1)), std::abs(total.inertia(1, 2)));
    if (y > 1e-9 * scale || off > 1e-9 * scale)
      throw ValidationError({{path, std::string(frame_name(f)) + " frame",
                              "the loads of the " + std::string(frame_name(f)) +
                                  " frame together must be symmetric about the bicycle's x-z plane (the benchmark "
                                  "model has no yB, Ixy or Iyz): their mass centre at y = " +
                                  format_number(total.com.y()) + " m, Ixy = " + format_number(total.inertia(0, 1)) +
                                  ", Iyz = " + format_number(total.inertia(1, 2)) + " kg m^2"}});
    out = with_body(out, f, combine(frame_body(out, f), total));
  }
  return out;
}

Params remove_loads(const Params& p, const std::vector<Load>& loads) {
  Params out = p;
  for (const Frame f : {Frame::rear, Frame::front}) {
    RigidBody total;
    bool any = false;
    for (const auto& l : loads) {
      if (l.frame != f || l.mass == 0) continue;
      total = any ? combine(total, body_of(l)) : body_of(l);
      any = true;
    }
    if (any) out = with_body(out, f, remove(frame_body(out, f), total));
  }
  return out;
}

std::string_view frame_name(Frame f) { return f == Frame::rear ? "rear" : "front"; }

std::string_view shape_name(Shape s) {
  switch (s) {
    case Shape::point:
      return "point";
    case Shape::cuboid:
      return "cuboid";
    case Shape::cylinder:
      return "cylinder";
  }
  return "point";
}

}  // namespace bikestab::loads
