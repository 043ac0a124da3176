// Eigenvalues, eigenvectors and mode labels of the linearised bicycle at a forward speed.
//
// The eigenvalues s solve det(M s^2 + v C1 s + g K0 + v^2 K2) = 0; they are the roots of the
// characteristic quartic (core/charpoly.h), found in closed form and polished (core/roots.h).
// The eigenvector q = [lean, steer] spans the null space of M s^2 + v C1 s + K; it is scaled so
// that its larger component is 1 (phase 0).
//
// Labelling rule (docs/ENGINE.md, "Mode labels"), independent of the solver's order. Speeds split into
// segments at the speeds where two roots meet (double roots); inside a segment the number of
// complex pairs is constant and real roots keep their order. The anchor is the highest segment
// with exactly one pair: there the pair is `weave`, the more negative real root `castor`, the
// other `capsize` (Meijaard et al. 2007). Every other segment inherits the labels by
// continuity across each meeting: the two roots that meet keep their labels as they turn from
// two real roots into a pair or back. So a label follows one continuous eigenvalue curve over
// all speeds: below the weave birth speed the two real roots that will form the weave are
// `weave`, and where capsize and castor join into an oscillatory pair they keep their names.
// Inside a segment with two pairs the pairs are told apart by continuation from its edge.
// A design with no segment of one pair has no anchor: `stable-real` / `unstable-real` for real
// roots (by sign), `oscillatory` for complex ones.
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
// Newton on p = dp/ds = 0 in (s, v)), what lies between them, and the labels there.
struct ModeStructure {
  struct Segment {
    double from, to;  // to = +inf for the last segment
    int pairs;        // complex pairs inside
    double meet_root;  // the real double root at `to`; NaN if none was found
    // Labels in the solver's canonical order (pairs first, +im then -im; reals ascending).
    // For two pairs: valid at ref_speed, where the pairs' upper roots are ref_upper.
    bool known = false;
    std::array<Mode, 4> order{};
    double ref_speed = 0;
    std::array<std::complex<double>, 2> ref_upper{};
  };
  std::vector<Segment> segments;
  BasicCharPoly<long double> poly;  // the quartic the structure was computed from
  // Speed and double root where the weave pair is born from two real roots (lowest such).
  std::optional<double> weave_birth_speed;
  std::optional<double> weave_birth_root;
};

ModeStructure mode_structure(const Canonical& m);

// The labelling rule applied to four roots given in any order (conjugate pairs exact, real
// roots with im == 0); out[i] is the label of s[i].
std::array<Mode, 4> label_roots(std::array<std::complex<double>, 4> s, const ModeStructure* structure, double v);

// Eigenvalues and labels only (no eigenvectors), in the solver's canonical order.
struct LabelledRoots {
  std::array<std::complex<double>, 4> s;
  std::array<Mode, 4> mode;
};
LabelledRoots labelled_roots(const CharPoly& p, double v, const ModeStructure& structure);

// Eigen-analysis at one speed v >= 0; the labels need the design's structure, computed on
// demand when null (pass it when analysing several speeds of one design).
EigenResult eigen_at(const Canonical& m, double v, const ModeStructure* structure = nullptr);

// The same from a precomputed characteristic polynomial (sweeps).
EigenResult eigen_at(const Canonical& m, const CharPoly& p, double v, const ModeStructure* structure);

}  // namespace bikestab
