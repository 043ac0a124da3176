#include "core/sweep.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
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
  std::map<std::pair<Mode, int>, ModeCurve> curves;
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    const EigenResult r = eigen_at(m, p, speeds[k], structure);
    out.stable.push_back(r.stable);
    int branch = 0;
    for (int i = 0; i < 4; ++i) {
      const auto& e = r.modes[i];
      branch = (i > 0 && r.modes[i - 1].mode == e.mode) ? branch + 1 : 0;
      auto [it, fresh] = curves.try_emplace({e.mode, branch});
      ModeCurve& c = it->second;
      if (fresh) {
        c.mode = e.mode;
        c.branch = branch;
        c.re.assign(speeds.size(), nan);
        c.im.assign(speeds.size(), nan);
      }
      c.re[k] = e.s.real();
      c.im[k] = e.s.imag();
    }
  }
  for (auto& [key, c] : curves) out.curves.push_back(std::move(c));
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
