#include "core/parameters.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>

namespace bikestab {

namespace {

struct Meta {
  std::string_view unit;
  std::string_view meaning;
};

constexpr std::array<Meta, Params::kCount> kMeta = {{
    {"m", "wheelbase"},
    {"m", "trail"},
    {"rad", "steer axis tilt (pi/2 - head angle)"},
    {"m/s^2", "gravity"},
    {"m", "rear wheel radius"},
    {"kg", "rear wheel mass"},
    {"kg m^2", "rear wheel Ixx (= Izz)"},
    {"kg m^2", "rear wheel spin inertia Iyy"},
    {"m", "rear frame mass centre x"},
    {"m", "rear frame mass centre z (down positive)"},
    {"kg", "rear frame mass (with rider)"},
    {"kg m^2", "rear frame Ixx"},
    {"kg m^2", "rear frame Iyy"},
    {"kg m^2", "rear frame Izz"},
    {"kg m^2", "rear frame Ixz"},
    {"m", "front frame mass centre x"},
    {"m", "front frame mass centre z (down positive)"},
    {"kg", "front frame mass"},
    {"kg m^2", "front frame Ixx"},
    {"kg m^2", "front frame Iyy"},
    {"kg m^2", "front frame Izz"},
    {"kg m^2", "front frame Ixz"},
    {"m", "front wheel radius"},
    {"kg", "front wheel mass"},
    {"kg m^2", "front wheel Ixx (= Izz)"},
    {"kg m^2", "front wheel spin inertia Iyy"},
}};

// Relative slack for the equalities that thin shapes reach exactly (a disc: Iyy = 2 Ixx).
constexpr double kEqualitySlack = 1e-12;

class Checker {
 public:
  explicit Checker(const Params& p) : p_(p) {}

  void fail(std::string_view field, double value, std::string message) {
    errors_.push_back({std::string(field), format_number(value), std::move(message)});
  }
  double get(std::string_view name) const { return p_[*param_index(name)]; }

  void positive(std::string_view f) {
    if (!(get(f) > 0)) fail(f, get(f), "must be > 0");
  }
  void non_negative(std::string_view f) {
    if (!(get(f) >= 0)) fail(f, get(f), "must be >= 0");
  }
  void above_ground(std::string_view f) {
    if (!(get(f) < 0)) fail(f, get(f), "mass centre must be above the ground: z < 0 (z points down)");
  }

  // A rigid body's inertia [[Ixx,0,Ixz],[0,Iyy,0],[Ixz,0,Izz]] about its mass centre.
  void rigid_body(std::string_view body, std::string_view xx, std::string_view yy, std::string_view zz,
                  std::string_view xz) {
    const double Ixx = get(xx), Iyy = get(yy), Izz = get(zz), Ixz = get(xz);
    // Principal moments: Iyy and the eigenvalues of the x-z block.
    const double mean = 0.5 * (Ixx + Izz);
    const double radius = std::hypot(0.5 * (Ixx - Izz), Ixz);
    const double I1 = mean - radius, I3 = mean + radius;
    const double det_xz = Ixx * Izz - Ixz * Ixz;
    std::string tensor = std::string(body) + " inertia tensor";
    if (!(Ixx > 0)) fail(xx, Ixx, tensor + " must be positive definite: " + std::string(xx) + " > 0");
    if (!(Iyy > 0)) fail(yy, Iyy, tensor + " must be positive definite: " + std::string(yy) + " > 0");
    if (!(Izz > 0)) fail(zz, Izz, tensor + " must be positive definite: " + std::string(zz) + " > 0");
    if (!(Ixx > 0 && Iyy > 0 && Izz > 0)) return;
    if (!(det_xz > 0)) {
      fail(xz, Ixz,
           tensor + " must be positive definite: " + std::string(xx) + "*" + std::string(zz) + " - " +
               std::string(xz) + "^2 > 0 (it is " + format_number(det_xz) + ")");
      return;
    }
    const std::array<double, 3> I = {I1, Iyy, I3};
    const double sum = I[0] + I[1] + I[2];
    const double largest = *std::max_element(I.begin(), I.end());
    if (largest > (sum - largest) * (1 + kEqualitySlack)) {
      std::string_view field = (largest == Iyy) ? yy : (Ixx >= Izz ? xx : zz);
      fail(field, get(field),
           "principal moments of the " + tensor + " (" + format_number(I1) + ", " + format_number(Iyy) + ", " +
               format_number(I3) + ") break the triangle inequality: the largest must not exceed the sum of "
               "the other two");
    }
  }

  void wheel(std::string_view name, std::string_view r, std::string_view xx, std::string_view yy) {
    non_negative(r);
    non_negative(xx);
    non_negative(yy);
    const double Ixx = get(xx), Iyy = get(yy);
    if (Ixx >= 0 && Iyy >= 0 && Iyy > 2 * Ixx * (1 + kEqualitySlack))
      fail(yy, Iyy,
           std::string(name) + " spin inertia must not exceed twice its diametral inertia: " + std::string(yy) +
               " <= 2*" + std::string(xx) + " = " + format_number(2 * Ixx));
    if (get(r) == 0 && Iyy != 0)
      fail(yy, Iyy,
           std::string(name) + " of zero radius must have zero spin inertia (" + std::string(r) + " = 0 needs " +
               std::string(yy) + " = 0)");
  }

  std::vector<FieldError> run() {
    bool finite = true;
    for (std::size_t i = 0; i < Params::kCount; ++i) {
      if (!std::isfinite(p_[i])) {
        fail(kParamNames[i], p_[i], "must be a finite number");
        finite = false;
      }
    }
    if (!finite) return errors_;

    positive("w");
    if (!(std::abs(p_.lam) < std::numbers::pi / 2))
      fail("lam", p_.lam, "steer axis tilt must satisfy |lam| < pi/2");
    positive("g");
    positive("mB");
    positive("mH");
    non_negative("mR");
    non_negative("mF");
    above_ground("zB");
    above_ground("zH");
    rigid_body("rear frame", "IBxx", "IByy", "IBzz", "IBxz");
    rigid_body("front frame", "IHxx", "IHyy", "IHzz", "IHxz");
    wheel("rear wheel", "rR", "IRxx", "IRyy");
    wheel("front wheel", "rF", "IFxx", "IFyy");
    return errors_;
  }

 private:
  const Params& p_;
  std::vector<FieldError> errors_;
};

std::string join(const std::vector<FieldError>& errors) {
  std::string out;
  for (const auto& e : errors) {
    if (!out.empty()) out += "; ";
    out += e.field + " = " + e.value + ": " + e.message;
  }
  return out;
}

}  // namespace

std::optional<std::size_t> param_index(std::string_view name) {
  if (name == "lambda") name = "lam";
  for (std::size_t i = 0; i < kParamNames.size(); ++i)
    if (kParamNames[i] == name) return i;
  return std::nullopt;
}

std::string_view param_unit(std::size_t i) { return kMeta.at(i).unit; }
std::string_view param_meaning(std::size_t i) { return kMeta.at(i).meaning; }

ValidationError::ValidationError(std::vector<FieldError> errors)
    : std::runtime_error(join(errors)), errors_(std::move(errors)) {}

std::vector<FieldError> check(const Params& p) { return Checker(p).run(); }

void validate(const Params& p) {
  auto errors = check(p);
  if (!errors.empty()) throw ValidationError(std::move(errors));
}

std::string format_number(double x) {
  if (std::isnan(x)) return "NaN";
  if (std::isinf(x)) return x > 0 ? "Infinity" : "-Infinity";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

}  // namespace bikestab
