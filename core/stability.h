// Exact self-stable speed bands by the Routh-Hurwitz conditions.
//
// With a0 = det M > 0, the quartic p(s, v) (core/charpoly.h) has every root in the open left
// half-plane iff alpha > 0, gamma(u) > 0, beta(u) > 0, epsilon(u) > 0 and R(u) > 0 (u = v^2,
// v > 0). Each is a polynomial of degree <= 2 in u, so the speeds where stability can change
// are their positive roots, found exactly (core/roots.h, in long double); stability between two
// consecutive roots is constant and is read at one point inside. No grid is scanned.
//
// An eigenvalue can only cross the imaginary axis where epsilon = det(g K0 + v^2 K2) = 0 (a real
// root through 0) or where R = 0 (a pair through +-i w). Those speeds are the crossings; which
// mode crosses, and which way, is read from the labelled eigenvalues just either side.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "core/modes.h"

namespace bikestab {

enum class Condition { hurwitz, det_K };  // R(u) = 0, epsilon(u) = 0

struct Crossing {
  double speed;
  Mode mode;            // the mode whose eigenvalue crosses
  bool becomes_stable;  // with increasing speed
  Condition condition;
};

struct StableInterval {
  double lo;
  std::optional<double> hi;  // nullopt: stable for every higher speed
};

struct Band {
  std::vector<StableInterval> stable_intervals;  // on (0, inf), ascending
  std::vector<Crossing> crossings;               // ascending in speed
  std::optional<double> weave_speed;        // lowest speed where the weave mode becomes stable
  std::optional<double> capsize_speed;      // lowest speed where the capsize mode becomes unstable
  std::optional<double> weave_birth_speed;  // where the weave pair is born from two real roots
  ModeStructure structure;
};

Band stability_band(const Canonical& m);

// d(speed)/dp for each of the 26 parameters, by implicit differentiation of the condition
// that vanishes at the crossing, F(v, p) = 0: dv/dp = -(dF/dp) / (dF/dv), with dF/dp and dF/dv
// by forward-mode automatic differentiation of the closed form.
using Gradient = std::array<double, Params::kCount>;
Gradient crossing_sensitivity(const Params& p, const Crossing& c);

struct Sensitivities {
  std::optional<Gradient> weave_speed;
  std::optional<Gradient> capsize_speed;
};
Sensitivities band_sensitivities(const Params& p, const Band& band);

}  // namespace bikestab
