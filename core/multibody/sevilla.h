// The sevilla parametrisation of the Whipple bicycle (../shared/reference/sevilla-model.md,
// docs/MULTIBODY.md): z up, frame 3 pitched by the equilibrium pitch beta, steer axis = z of
// frame 3 through the front frame's mass centre G4; steer gamma about it (gamma turns the
// opposite way to the benchmark's delta). 25 numbers, SI units.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "core/multibody/whipple.h"
#include "core/parameters.h"

namespace bikestab::multibody {

struct SevillaParams {
  double Rt{}, Rd{};                   // rear and front wheel radii
  double x3{}, z3{};                   // rear frame mass centre G3 from the rear wheel centre G2, frame 3
  double x4{}, z4{};                   // front frame mass centre G4 (on the steer axis) from G2, frame 3
  double x5{}, z5{};                   // front wheel centre G5 from G4, frame 4
  double m2{}, m3{}, m4{}, m5{};       // masses: rear wheel, rear frame + rider, front frame, front wheel
  double I2x{}, I2y{};                 // rear wheel inertia diag(I2x, I2y, I2x), y the axle
  double I3x{}, I3y{}, I3z{}, I3zx{};  // rear frame [[I3x,0,I3zx],[0,I3y,0],[I3zx,0,I3z]], frame 3
  double I4x{}, I4y{}, I4z{}, I4xz{};  // front frame [[I4x,0,I4xz],[0,I4y,0],[I4xz,0,I4z]], frame 4
  double I5x{}, I5y{};                 // front wheel inertia diag(I5x, I5y, I5x)
  double g{};                          // gravity, along -z

  static constexpr std::size_t kCount = 25;
  double& operator[](std::size_t i);
  double operator[](std::size_t i) const { return const_cast<SevillaParams&>(*this)[i]; }
};

// JSON names, in the order of SevillaParams.
inline constexpr std::array<std::string_view, SevillaParams::kCount> kSevillaNames = {
    "Rt",  "Rd",  "x3",  "z3",  "x4",   "z4",  "x5",  "z5",  "m2",   "m3",  "m4",  "m5", "I2x",
    "I2y", "I3x", "I3y", "I3z", "I3zx", "I4x", "I4y", "I4z", "I4xz", "I5x", "I5y", "g"};


// Every rule a realisable sevilla bicycle must satisfy; empty when valid. Rules, mirroring the
// benchmark's (core/parameters.h): finite numbers; g > 0; Rt, Rd > 0 (rolling wheels); m3, m4 > 0,
// m2, m5 >= 0; frame inertia tensors positive definite with principal moments obeying the
// triangle inequality; wheel inertias >= 0 with I2y <= 2 I2x, I5y <= 2 I5x; the front contact
// possible (|Rd - Rt| < |G5 - G2| in the upright state, field "Rd"); at the equilibrium pitch
// the steer axis points up (field "x4") and both frame mass centres are above the ground
// (fields "z3", "z4"); and the converted benchmark parameters pass bikestab::check (fields
// "benchmark.<name>", a safety net that the rules above should make unreachable).
std::vector<FieldError> check(const SevillaParams& s);
void validate(const SevillaParams& s);

// The bodies (whipple.h): frame 3 is the sevilla frame 3, so the equilibrium pitch comes out
// near -18 degrees for sevilla-thesis. Expects validated parameters.
Whipple model_from_sevilla(const SevillaParams& s);

// The converter: sevilla -> the 26 benchmark parameters (convert.h, benchmark_from_model).
Params benchmark_from_sevilla(const SevillaParams& s);

}  // namespace bikestab::multibody
