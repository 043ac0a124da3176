// Mappings between the benchmark parametrisation (core/parameters.h: z down, y right) and the
// multibody description (whipple.h: z up, y left). A vector (x, y, z) in benchmark axes is
// (x, -y, -z) in multibody axes; an inertia tensor keeps its diagonal and Ixz changes sign.
#pragma once

#include "core/multibody/whipple.h"
#include "core/parameters.h"

namespace bikestab::multibody {

// The 26 benchmark numbers as bodies. Frame 3 is chosen level at the benchmark's upright
// state (equilibrium pitch 0): rear wheel centre at (0, 0, rR) above the rear contact; rear
// frame mass centre (xB, 0, -zB - rR) from it; the steer point where the steer axis meets the
// ground, (w + c, 0, -rR), steer axis (-sin lam, 0, cos lam) (up and back); the front frame
// mass centre (xH - w - c, 0, -zH) and the front wheel centre (-c, 0, rF) from the steer point.
// Expects validated parameters (bikestab::validate). The multibody model needs rolling wheels:
// throws ValidationError when rR or rF is 0 (a skate; the closed form handles it).
Whipple model_from_benchmark(const Params& p);

// The benchmark parameters of any multibody description, read off at its upright equilibrium
// (pitch from equilibrium_pitch): wheelbase w = front wheel centre x; steer axis tilt lam from
// vertical; trail c = where the steer axis meets the ground minus w; mass centres; frame
// inertia tensors rotated by the pitch into the level axes and flipped to z down.
// Requires the steer axis to point up at the equilibrium (ValidationError otherwise).
Params benchmark_from_model(const Whipple& m);

}  // namespace bikestab::multibody
