#include "core/multibody/equilibrium.h"

#include <cmath>

#include "core/multibody/dynamics.h"
#include "core/parameters.h"

namespace bikestab::multibody {

double equilibrium_pitch(const Whipple& m) {
  const Vec3d p = m.steer_point + m.front_wheel_centre;
  const double rho = std::hypot(p.x(), p.z());
  const double rise = m.front_wheel.r - m.rear_wheel.r;
  if (!(std::abs(rise) < rho))
    throw ValidationError({{"front contact", format_number(rho),
                            "the front wheel centre is " + format_number(rho) +
                                " m from the rear wheel centre, not more than the difference of the wheel radii (" +
                                format_number(std::abs(rise)) + " m): no pitch puts both wheels on the ground"}});
  const double guess = std::atan2(p.z(), p.x()) - std::asin(rise / rho);
  return solve_pitch<double>(m, 0.0, 0.0, guess);
}

}  // namespace bikestab::multibody
