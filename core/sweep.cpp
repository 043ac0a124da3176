#include "core/sweep.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace bikestab {

Sweep sweep(const Canonical& m, const std::vector<double>& speeds, const ModeStructure* structure) {
  ModeStructure own;
  if (!structure) {
    own = mode_structure(m);
    structure = &own;
  }
  const CharPoly p = char_poly(m);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Sweep out;
  out.speeds = speeds;
  out.stable.reserve(speeds.size());
  // The curves in the order they appear, found by (mode, branch) in a table: a sweep needs the
  // labelled eigenvalues only (labelled_roots, no eigenvectors), ~0.1 us a speed.
  constexpr int kModes = static_cast<int>(Mode::unstable_real) + 1;
  std::array<int, kModes * 4> slot;
  slot.fill(-1);
  std::vector<ModeCurve> curves;
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    const LabelledRoots r = labelled_roots(p, speeds[k], *structure);
    // Ordered as eigen_at orders them: by mode, then imaginary part, then real part, descending.
    std::array<int, 4> order{0, 1, 2, 3};
    std::sort(order.begin(), order.end(), [&r](int x, int y) {
      if (r.mode[x] != r.mode[y]) return r.mode[x] < r.mode[y];
      if (r.s[x].imag() != r.s[y].imag()) return r.s[x].imag() > r.s[y].imag();
      return r.s[x].real() > r.s[y].real();
    });
    bool stable = true;
    int branch = 0;
    for (int i = 0; i < 4; ++i) {
      const int j = order[i];
      const Mode mode = r.mode[j];
      branch = (i > 0 && r.mode[order[i - 1]] == mode) ? branch + 1 : 0;
      int& at = slot[static_cast<std::size_t>(mode) * 4 + static_cast<std::size_t>(branch)];
      if (at < 0) {
        at = static_cast<int>(curves.size());
        ModeCurve& c = curves.emplace_back();
        c.mode = mode;
        c.branch = branch;
        c.re.assign(speeds.size(), nan);
        c.im.assign(speeds.size(), nan);
      }
      ModeCurve& c = curves[static_cast<std::size_t>(at)];
      c.re[k] = r.s[j].real();
      c.im[k] = r.s[j].imag();
      if (!(r.s[j].real() < 0)) stable = false;
    }
    out.stable.push_back(stable);
  }
  std::sort(curves.begin(), curves.end(), [](const ModeCurve& x, const ModeCurve& y) {
    return x.mode != y.mode ? x.mode < y.mode : x.branch < y.branch;
  });
  out.curves = std::move(curves);
  return out;
}

std::vector<double> speed_range(double from, double to, double step) {
  if (!(step > 0)) throw std::invalid_argument("step must be > 0");
  std::vector<double> v;
  const double n = std::floor((to - from) / step + 1e-9);
  for (long i = 0; i <= static_cast<long>(n); ++i) v.push_back(from + static_cast<double>(i) * step);
  return v;
}

}  // namespace bikestab
