// The 26 benchmark parameters of a Whipple-Carvallo bicycle (Meijaard et al. 2007, Table 1)
// and the one validation function every entry point uses.
//
// Frame: origin at the rear-wheel contact, x forward, y right, z down (docs/notation.md).
// Units: SI; angles in radians. Wheels are axisymmetric (Izz = Ixx).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace bikestab {

// Plain data; templated on the scalar so that the closed form can be differentiated (AD).
template <class T>
struct BasicParams {
  T w{}, c{}, lam{}, g{};                            // wheelbase, trail, steer-axis tilt, gravity
  T rR{}, mR{}, IRxx{}, IRyy{};                      // rear wheel R
  T xB{}, zB{}, mB{}, IBxx{}, IByy{}, IBzz{}, IBxz{};  // rear frame + rider B
  T xH{}, zH{}, mH{}, IHxx{}, IHyy{}, IHzz{}, IHxz{};  // front frame H (fork, handlebar)
  T rF{}, mF{}, IFxx{}, IFyy{};                      // front wheel F

  static constexpr std::size_t kCount = 26;
  T& operator[](std::size_t i) { return *member(this, i); }
  const T& operator[](std::size_t i) const { return *member(const_cast<BasicParams*>(this), i); }

  template <class U>
  BasicParams<U> cast() const {
    BasicParams<U> out;
    for (std::size_t i = 0; i < kCount; ++i) out[i] = U((*this)[i]);
    return out;
  }

 private:
  static T* member(BasicParams* p, std::size_t i) {
    T* const table[kCount] = {&p->w,    &p->c,    &p->lam,  &p->g,    &p->rR,   &p->mR,  &p->IRxx,
                              &p->IRyy, &p->xB,   &p->zB,   &p->mB,   &p->IBxx, &p->IByy, &p->IBzz,
                              &p->IBxz, &p->xH,   &p->zH,   &p->mH,   &p->IHxx, &p->IHyy, &p->IHzz,
                              &p->IHxz, &p->rF,   &p->mF,   &p->IFxx, &p->IFyy};
    if (i >= kCount) throw std::out_of_range("parameter index " + std::to_string(i));
    return table[i];
  }
};

using Params = BasicParams<double>;

// JSON names, in the order of BasicParams (the BicycleParameters names).
inline constexpr std::array<std::string_view, Params::kCount> kParamNames = {
    "w",    "c",    "lam",  "g",    "rR",   "mR",   "IRxx", "IRyy", "xB",   "zB",   "mB",   "IBxx", "IByy",
    "IBzz", "IBxz", "xH",   "zH",   "mH",   "IHxx", "IHyy", "IHzz", "IHxz", "rF",   "mF",   "IFxx", "IFyy"};

// Index of a parameter name ("lambda" is accepted for "lam"); nullopt when unknown.
std::optional<std::size_t> param_index(std::string_view name);

// Unit and meaning of each parameter, for help texts and the API.
std::string_view param_unit(std::size_t i);
std::string_view param_meaning(std::size_t i);

// One broken rule: the field, its value as text ("missing" when absent) and the rule.
struct FieldError {
  std::string field;
  std::string value;
  std::string message;
};

// Bad user input. what() joins the errors; errors() lists them for the API.
class ValidationError : public std::runtime_error {
 public:
  explicit ValidationError(std::vector<FieldError> errors);
  const std::vector<FieldError>& errors() const { return errors_; }

 private:
  std::vector<FieldError> errors_;
};

// The broken rules of several fields, collected so that they are reported together (one
// ValidationError for all of them).
class FieldErrors {
 public:
  void add(std::string field, std::string value, std::string message) {
    list_.push_back({std::move(field), std::move(value), std::move(message)});
  }
  // The errors of `e`, each field name prefixed.
  void add(const ValidationError& e, const std::string& prefix = "") {
    for (FieldError err : e.errors()) {
      err.field = prefix + err.field;
      list_.push_back(std::move(err));
    }
  }
  // f(), or nullopt with the errors of the ValidationError it threw.
  template <class F>
  auto attempt(F&& f) -> std::optional<decltype(f())> {
    try {
      return f();
    } catch (const ValidationError& e) {
      add(e);
      return std::nullopt;
    }
  }
  bool empty() const { return list_.empty(); }
  std::size_t size() const { return list_.size(); }
  void throw_if_any() {
    if (!list_.empty()) throw ValidationError(std::move(list_));
  }

 private:
  std::vector<FieldError> list_;
};

// Every rule a realisable Whipple bicycle must satisfy; empty when the design is valid.
// Rules: finite numbers; mB, mH > 0; mR, mF >= 0; w > 0; |lam| < pi/2; g > 0; zB, zH < 0
// (mass centres above the ground, z down); B and H inertia tensors positive definite with
// principal moments obeying the triangle inequality; wheel inertias >= 0 with
// IRyy <= 2 IRxx, IFyy <= 2 IFxx; radii >= 0, and a wheel of zero radius has zero spin
// inertia (a skate: no gyroscopic term, no division by zero).
std::vector<FieldError> check(const Params& p);

// The rules every parametrisation shares, appended to `errors` (messages built only on failure).
struct NamedValue {
  std::string_view name;
  double value;
};
// A rigid body's inertia [[Ixx,0,Ixz],[0,Iyy,0],[Ixz,0,Izz]] about its mass centre: positive
// definite, principal moments obeying the triangle inequality. `body` names it in messages.
void check_rigid_body(std::string_view body, NamedValue xx, NamedValue yy, NamedValue zz, NamedValue xz,
                      std::vector<FieldError>& errors);
// An axisymmetric wheel: diametral and spin inertia >= 0, spin <= 2 diametral.
void check_wheel_inertia(std::string_view wheel, NamedValue xx, NamedValue yy, std::vector<FieldError>& errors);

// check(), throwing ValidationError when anything is broken.
void validate(const Params& p);

// Number formatting shared by error messages: shortest text that round-trips.
std::string format_number(double x);

}  // namespace bikestab
