#include "core/parameters.h"

#include "core/json_writer.h"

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

// The index of a parameter, found at compile time (an unknown name does not compile).
consteval std::size_t P(std::string_view name) {
  for (std::size_t i = 0; i < kParamNames.size(); ++i)
    if (kParamNames[i] == name) return i;
  throw "unknown parameter name";
}

// The rules, by parameter index: check() runs once per design a study evaluates, so the happy
// path does no lookups by name and builds no strings.
class Checker {
 public:
  explicit Checker(const Params& p) : p_(p) {}

  void fail(std::size_t i, std::string message) { fail(i, p_[i], std::move(message)); }
  void fail(std::size_t i, double value, std::string message) {
    errors_.push_back({std::string(kParamNames[i]), format_number(value), std::move(message)});
  }
  double get(std::size_t i) const { return p_[i]; }
  static std::string name(std::size_t i) { return std::string(kParamNames[i]); }

  void positive(std::size_t f) {
    if (!(get(f) > 0)) fail(f, "must be > 0");
  }
  void non_negative(std::size_t f) {
    if (!(get(f) >= 0)) fail(f, "must be >= 0");
  }
  void above_ground(std::size_t f) {
    if (!(get(f) < 0)) fail(f, "mass centre must be above the ground: z < 0 (z points down)");
  }

  NamedValue named(std::size_t i) const { return {kParamNames[i], p_[i]}; }

  void rigid_body(std::string_view body, std::size_t xx, std::size_t yy, std::size_t zz, std::size_t xz) {
    check_rigid_body(body, named(xx), named(yy), named(zz), named(xz), errors_);
  }

  void wheel(std::string_view wheel_name, std::size_t r, std::size_t xx, std::size_t yy) {
    non_negative(r);
    check_wheel_inertia(wheel_name, named(xx), named(yy), errors_);
    if (get(r) == 0 && get(yy) != 0)
      fail(yy, std::string(wheel_name) + " of zero radius must have zero spin inertia (" + name(r) + " = 0 needs " +
                   name(yy) + " = 0)");
  }

  std::vector<FieldError> run() {
    bool finite = true;
    for (std::size_t i = 0; i < Params::kCount; ++i) {
      if (!std::isfinite(p_[i])) {
        fail(i, "must be a finite number");
        finite = false;
      }
    }
    if (!finite) return errors_;

    positive(P("w"));
    if (!(std::abs(p_.lam) < std::numbers::pi / 2)) fail(P("lam"), "steer axis tilt must satisfy |lam| < pi/2");
    positive(P("g"));
    positive(P("mB"));
    positive(P("mH"));
    non_negative(P("mR"));
    non_negative(P("mF"));
    above_ground(P("zB"));
    above_ground(P("zH"));
    rigid_body("rear frame", P("IBxx"), P("IByy"), P("IBzz"), P("IBxz"));
    rigid_body("front frame", P("IHxx"), P("IHyy"), P("IHzz"), P("IHxz"));
    wheel("rear wheel", P("rR"), P("IRxx"), P("IRyy"));
    wheel("front wheel", P("rF"), P("IFxx"), P("IFyy"));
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

void fail(std::vector<FieldError>& errors, NamedValue f, std::string message) {
  errors.push_back({std::string(f.name), format_number(f.value), std::move(message)});
}

}  // namespace

void check_rigid_body(std::string_view body, NamedValue xx, NamedValue yy, NamedValue zz, NamedValue xz,
                      std::vector<FieldError>& errors) {
  const double Ixx = xx.value, Iyy = yy.value, Izz = zz.value, Ixz = xz.value;
  auto tensor = [&] { return std::string(body) + " inertia tensor"; };
  for (const NamedValue& f : {xx, yy, zz})
    if (!(f.value > 0)) fail(errors, f, tensor() + " must be positive definite: " + std::string(f.name) + " > 0");
  if (!(Ixx > 0 && Iyy > 0 && Izz > 0)) return;
  const double det_xz = Ixx * Izz - Ixz * Ixz;
  if (!(det_xz > 0)) {
    fail(errors, xz,
         tensor() + " must be positive definite: " + std::string(xx.name) + "*" + std::string(zz.name) + " - " +
             std::string(xz.name) + "^2 > 0 (it is " + format_number(det_xz) + ")");
    return;
  }
  // Principal moments: Iyy and the eigenvalues of the x-z block (mean -+ radius of Mohr's circle).
  const double mean = 0.5 * (Ixx + Izz), radius = std::hypot(0.5 * (Ixx - Izz), Ixz);
  const std::array<double, 3> I = {mean - radius, Iyy, mean + radius};
  const double largest = *std::max_element(I.begin(), I.end());
  if (largest > (I[0] + I[1] + I[2] - largest) * (1 + kEqualitySlack)) {
    const NamedValue& field = (largest == Iyy) ? yy : (Ixx >= Izz ? xx : zz);
    fail(errors, field,
         "principal moments of the " + tensor() + " (" + format_number(I[0]) + ", " + format_number(I[1]) + ", " +
             format_number(I[2]) +
             ") break the triangle inequality: the largest must not exceed the sum of the other two");
  }
}

void check_wheel_inertia(std::string_view wheel, NamedValue xx, NamedValue yy, std::vector<FieldError>& errors) {
  for (const NamedValue& f : {xx, yy})
    if (!(f.value >= 0)) fail(errors, f, "must be >= 0");
  if (xx.value >= 0 && yy.value >= 0 && yy.value > 2 * xx.value * (1 + kEqualitySlack))
    fail(errors, yy,
         std::string(wheel) + " spin inertia must not exceed twice its diametral inertia: " + std::string(yy.name) +
             " <= 2*" + std::string(xx.name) + " = " + format_number(2 * xx.value));
}

std::optional<std::size_t> param_index(std::string_view name) {
  if (name == "lambda") name = "lam";
  for (std::size_t i = 0; i < kParamNames.size(); ++i)
    if (kParamNames[i] == name) return i;
  return std::nullopt;
}

std::string_view param_unit(std::size_t i) {
  return kMeta.at(i).unit;
}
std::string_view param_meaning(std::size_t i) {
  return kMeta.at(i).meaning;
}

ValidationError::ValidationError(std::vector<FieldError> errors)
    : std::runtime_error(join(errors)), errors_(std::move(errors)) {}

std::vector<FieldError> check(const Params& p) {
  return Checker(p).run();
}

void validate(const Params& p) {
  auto errors = check(p);
  if (!errors.empty()) throw ValidationError(std::move(errors));
}

std::string format_number(double x) {
  if (std::isnan(x)) return "NaN";
  if (std::isinf(x)) return x > 0 ? "Infinity" : "-Infinity";
  std::string out;
  append_shortest(out, x);
  return out;
}

}  // namespace bikestab
