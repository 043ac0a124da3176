// Eigenvalues over a list of speeds, as one continuous curve per mode.
//
// Labels come from core/modes.h, with the mode structure computed once for the design, so a
// curve keeps its identity through the speed where the weave pair is born from two real
// roots. A mode has one branch per eigenvalue carrying its label (weave: 2, branch 0 the one
// with the larger imaginary part, or the larger real root below the birth speed). A mode that
// does not exist at a speed (for example `oscillatory`) has NaN there.
#pragma once

#include <vector>

#include "core/modes.h"

namespace bikestab {

struct ModeCurve {
  Mode mode;
  int branch;
  std::vector<double> re, im;
};

struct Sweep {
  std::vector<double> speeds;
  std::vector<ModeCurve> curves;  // ordered by mode, then branch
  std::vector<bool> stable;
};

// Speeds must be finite and >= 0.
Sweep sweep(const Canonical& m, const std::vector<double>& speeds, const ModeStructure* structure = nullptr);

// from, from + step, ..., up to and including `to` (within step/1e9).
std::vector<double> speed_range(double from, double to, double step);

}  // namespace bikestab
