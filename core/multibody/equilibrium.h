// Upright straight running: lean = steer = 0 and the rear-frame pitch that puts the front
// wheel on the ground.
#pragma once

#include "core/multibody/whipple.h"

namespace bikestab::multibody {

// The pitch beta (rad, about the y axis of the yaw-lean frame, z up) with
// front_contact_height(0, beta, 0) = 0 (kinematics.h). In the upright state the front wheel
// centre, at p = steer_point + front_wheel_centre (frame 3) from the rear wheel centre, is
// |p| sin(a - beta) above it, a = atan2(p_z, p_x); the root with the front wheel ahead,
// beta = a - asin((rF - rR) / |p|), is the starting guess, and Newton on the general contact
// function (the one the reduced equations use) polishes it to round-off.
// Throws ValidationError (field "front contact") when |rF - rR| >= |p|: no pitch lets both
// wheels touch the ground.
double equilibrium_pitch(const Whipple& m);

}  // namespace bikestab::multibody
