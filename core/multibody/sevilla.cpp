#include "core/multibody/sevilla.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/multibody/convert.h"
#include "core/multibody/equilibrium.h"

namespace bikestab::multibody {

double& SevillaParams::operator[](std::size_t i) {
  double* const table[kCount] = {&Rt,  &Rd,  &x3,  &z3,  &x4,   &z4,  &x5,  &z5,  &m2,   &m3,  &m4,  &m5, &I2x,
                                 &I2y, &I3x, &I3y, &I3z, &I3zx, &I4x, &I4y, &I4z, &I4xz, &I5x, &I5y, &g};
  if (i >= kCount) throw std::out_of_range("sevilla parameter index " + std::to_string(i));
  return *table[i];
}

namespace {

class Checker {
 public:
  explicit Checker(const SevillaParams& s) : s_(s) {}

  double get(std::string_view name) const {
    const auto it = std::find(kSevillaNames.begin(), kSevillaNames.end(), name);
    return s_[static_cast<std::size_t>(it - kSevillaNames.begin())];
  }
  void fail(std::string_view field, double value, std::string message) {
    errors_.push_back({std::string(field), format_number(value), std::move(message)});
  }
  void positive(std::string_view f) {
    if (!(get(f) > 0)) fail(f, get(f), "must be > 0");
  }
  void non_negative(std::string_view f) {
    if (!(get(f) >= 0)) fail(f, get(f), "must be >= 0");
  }

  NamedValue named(std::string_view name) const { return {name, get(name)}; }

  // The rules every parametrisation shares (core/parameters.h).
  void rigid_body(std::string_view body, std::string_view xx, std::string_view yy, std::string_view zz,
                  std::string_view xz) {
    check_rigid_body(body, named(xx), named(yy), named(zz), named(xz), errors_);
  }
  void wheel(std::string_view name, std::string_view xx, std::string_view yy) {
    check_wheel_inertia(name, named(xx), named(yy), errors_);
  }

  // Rules that need the equilibrium pitch; only run when every field rule holds.
  void geometry() {
    const double rho = std::hypot(s_.x4 + s_.x5, s_.z4 + s_.z5);
    if (!(std::abs(s_.Rd - s_.Rt) < rho)) {
      fail("Rd", s_.Rd,
           "front contact impossible: the front wheel centre is " + format_number(rho) +
               " m from the rear wheel centre (|(x4 + x5, z4 + z5)|), which must exceed |Rd - Rt| = " +
               format_number(std::abs(s_.Rd - s_.Rt)));
      return;
    }
    double beta = 0;
    try {
      beta = equilibrium_pitch(model_from_sevilla(s_));
    } catch (const std::domain_error&) {
      // Newton on the front contact height found no root: named on the largest of the
      // lengths that place the front wheel (1e4 m and more leave no digits for a 0.3 m wheel).
      std::string_view field = "x4";
      for (std::string_view f : {"z4", "x5", "z5"})
        if (std::abs(get(f)) > std::abs(get(field))) field = f;
      fail(field, get(field),
           "no pitch puts the front wheel on the ground with x4 = " + format_number(s_.x4) +
               ", z4 = " + format_number(s_.z4) + ", x5 = " + format_number(s_.x5) + ", z5 = " + format_number(s_.z5) +
               " m (Newton on the contact height converges to no root within 1e-12 of the wheel radii)");
      return;
    }
    const double sb = std::sin(beta), cb = std::cos(beta);
    const std::string at = " at the equilibrium pitch beta = " + format_number(beta) + " rad";
    if (!(cb > 0)) {
      fail("x4", s_.x4,
           "the steer axis (z of frame 3) must point upwards" + at +
               "; x4, z4, x5, z5 put the front wheel where the frame must be upside down");
      return;
    }
    const double h3 = s_.Rt - sb * s_.x3 + cb * s_.z3, h4 = s_.Rt - sb * s_.x4 + cb * s_.z4;
    if (!(h3 > 0))
      fail("z3", s_.z3,
           "rear frame mass centre must be above the ground" + at + " (its height is " + format_number(h3) + " m)");
    if (!(h4 > 0))
      fail("z4", s_.z4,
           "front frame mass centre must be above the ground" + at + " (its height is " + format_number(h4) + " m)");
    if (!errors_.empty()) return;
    for (auto e : bikestab::check(benchmark_from_sevilla(s_))) {
      e.field = "benchmark." + e.field;
      e.message = "converted benchmark parameter: " + e.message;
      errors_.push_back(std::move(e));
    }
  }

  std::vector<FieldError> run() {
    bool finite = true;
    for (std::size_t i = 0; i < SevillaParams::kCount; ++i) {
      if (!std::isfinite(s_[i])) {
        fail(kSevillaNames[i], s_[i], "must be a finite number");
        finite = false;
      }
    }
    if (!finite) return errors_;
    positive("g");
    positive("Rt");
    positive("Rd");
    positive("m3");
    positive("m4");
    non_negative("m2");
    non_negative("m5");
    rigid_body("rear frame", "I3x", "I3y", "I3z", "I3zx");
    rigid_body("front frame", "I4x", "I4y", "I4z", "I4xz");
    wheel("rear wheel", "I2x", "I2y");
    wheel("front wheel", "I5x", "I5y");
    if (errors_.empty()) geometry();
    return errors_;
  }

 private:
  const SevillaParams& s_;
  std::vector<FieldError> errors_;
};

}  // namespace

std::vector<FieldError> check(const SevillaParams& s) {
  return Checker(s).run();
}

void validate(const SevillaParams& s) {
  auto errors = check(s);
  if (!errors.empty()) throw ValidationError(std::move(errors));
}

Whipple model_from_sevilla(const SevillaParams& s) {
  Whipple m;
  m.g = s.g;
  m.rear_wheel = {s.Rt, s.m2, s.I2x, s.I2y};
  m.front_wheel = {s.Rd, s.m5, s.I5x, s.I5y};
  m.rear_frame.m = s.m3;
  m.rear_frame.com = Vec3d(s.x3, 0, s.z3);
  m.rear_frame.I << s.I3x, 0, s.I3zx, 0, s.I3y, 0, s.I3zx, 0, s.I3z;
  m.steer_point = Vec3d(s.x4, 0, s.z4);
  m.steer_axis = Vec3d::UnitZ();
  m.front_frame.m = s.m4;
  m.front_frame.com = Vec3d::Zero();  // G4 lies on the steer axis
  m.front_frame.I << s.I4x, 0, s.I4xz, 0, s.I4y, 0, s.I4xz, 0, s.I4z;
  m.front_wheel_centre = Vec3d(s.x5, 0, s.z5);
  return m;
}

Params benchmark_from_sevilla(const SevillaParams& s) {
  return benchmark_from_model(model_from_sevilla(s));
}

}  // namespace bikestab::multibody
