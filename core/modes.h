// Eigenvalues, eigenvectors and mode labels of the linearised bicycle at a forward speed.
//
// The eigenvalues s solve det(M s^2 + v C1 s + g K0 + v^2 K2) = 0; they are the roots of the
// characteristic quartic (core/charpoly.h), found in closed form and polished (core/roots.h).
// The eigenvector q = [lean, steer] spans the null space of M s^2 + v C1 s + K; it is scaled so
// that its larger component is 1 (phase 0).
//
// Labelling rule (documented in docs/modes.md), independent of the solver's order:
//  - one complex pair and two real roots: the pair is `weave`, the more negative real root
//    `castor`, the other real root `capsize` (Meijaard et al. 2007, section 6);
//  - four real roots: by continuity from the neighbouring speed range with a weave pair
//    (the nearest one above, else below). Roots stay ordered on the real line until two of
//    them meet, so the two that meet at that boundary are `weave`, and of the other two the
//    lower is `castor`, the upper `capsize`. A design that never has a pair: `stable-real`
//    (s < 0) or `unstable-real` (s >= 0);
//  - two complex pairs: both `oscillatory`.
#pragma once

#include <array>
#include <complex>
#include <optional>
#include <string_view>
#include <vector>

#include "core/charpoly.h"
#include "core/roots.h"

namespace bikestab {

enum class Mode { weave, capsize, castor, oscillatory, stable_real, unstable_real };
std::string_view mode_name(Mode m);

struct Eigenpair {
  std::complex<double> s;      // eigenvalue, 1/s
  Mode mode;
  std::complex<double> lean;   // eigenvector components, larger one = 1
  std::complex<double> steer;
};

struct EigenResult {
  double speed;
  // Ordered by mode (weave, capsize, castor, ...), then imaginary part descending, then real part.
  std::array<Eigenpair, 4> modes;
  bool stable;  // every eigenvalue has negative real part
};

// Where the number of complex pairs changes along v in (0, inf): the speeds where two roots
// meet (roots of the discriminant of the quartic, a polynomial of degree 6 in v^2, polished by
// Newton on p = dp/ds = 0 in (s, v)), and what lies between them.
struct ModeStructure {
  struct Segment {
    double from, to;  // to = +inf for the last segment
    int pairs;        // complex pairs inside
    // For a segment of four real roots: the rank (0..2) of the lower of the two roots that
    // become the weave pair, by continuity; nullopt where no neighbour has a weave pair.
    std::optional<int> weave_rank;
  };
  std::vector<Segment> segments;
  // Speed and double root where the weave pair is born from two real roots (lowest such).
  std::optional<double> weave_birth_speed;
  std::optional<double> weave_birth_root;
};

ModeStructure mode_structure(const Canonical& m);

// Eigen-analysis at one speed v >= 0. `structure` is only consulted when the four roots are
// real; when null it is computed on demand.
EigenResult eigen_at(const Canonical& m, double v, const ModeStructure* structure = nullptr);

// The same from a precomputed characteristic polynomial (sweeps).
EigenResult eigen_at(const Canonical& m, const CharPoly& p, double v, const ModeStructure* structure);

}  // namespace bikestab
