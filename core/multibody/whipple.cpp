#include "core/multibody/whipple.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace bikestab::multibody {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::logic_error("multibody description: " + what);
}

bool finite(const Vec3d& x) {
  return x.allFinite();
}

void check_symmetric_body(const Frame& f, const std::string& name) {
  require(std::isfinite(f.m) && f.m >= 0, name + " mass must be finite and >= 0");
  require(finite(f.com) && f.com.y() == 0, name + " mass centre must be finite with y = 0");
  require(
      f.I.allFinite() && f.I(0, 1) == 0 && f.I(1, 0) == 0 && f.I(1, 2) == 0 && f.I(2, 1) == 0 && f.I(0, 2) == f.I(2, 0),
      name + " inertia must be symmetric with zero xy and yz products");
}

void check_wheel(const Wheel& w, const std::string& name) {
  require(std::isfinite(w.r) && w.r > 0, name + " radius must be > 0");
  require(std::isfinite(w.m) && w.m >= 0 && std::isfinite(w.Ixx) && std::isfinite(w.Iyy),
          name + " mass and inertia must be finite");
}

}  // namespace

void check_model(const Whipple& m) {
  check_wheel(m.rear_wheel, "rear wheel");
  check_wheel(m.front_wheel, "front wheel");
  check_symmetric_body(m.rear_frame, "rear frame");
  check_symmetric_body(m.front_frame, "front frame");
  require(finite(m.steer_point) && m.steer_point.y() == 0, "steer point must be finite with y = 0");
  require(finite(m.steer_axis) && m.steer_axis.y() == 0 && std::abs(m.steer_axis.norm() - 1) < 1e-12,
          "steer axis must be a unit vector with y = 0");
  require(finite(m.front_wheel_centre) && m.front_wheel_centre.y() == 0,
          "front wheel centre must be finite with y = 0");
  require(std::isfinite(m.g), "g must be finite");
}

}  // namespace bikestab::multibody
