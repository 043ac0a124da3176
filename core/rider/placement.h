// A Yeadon rider seated on a measured bicycle and lumped into its rear frame, as
// BicycleParameters' Bicycle.add_rider does (J. K. Moore, "Human control of a bicycle", PhD
// dissertation, UC Davis 2012, ch. 3; docs/RIDERS.md):
//
//  - the bottom of the pelvis (the Yeadon origin) sits on the seat, at the top of the seat post
//    along the seat tube from the bottom bracket: lst + lsp at angle lamst;
//  - the rider's somersault (and every angle the placement does not solve) comes from the CFG
//    file; the hips, knees, shoulders and elbows are solved so that the heels reach the bottom
//    bracket (the pedals at their mid stroke, in the plane of the bicycle), the hands reach the
//    handlebar grips (at LhbR from the rear hub and LhbF from the front hub, whb apart) and the
//    elbows' hinge axes are horizontal; the right side mirrors the left;
//  - the body's inertia is rotated into the benchmark frame (x forward, y right, z down) and
//    combined with the rear frame B; its out-of-plane terms (yB, IBxy, IByz) are dropped, as
//    the benchmark model is symmetric.
#pragma once

#include <string>

#include "core/files/bp_text.h"
#include "core/loads/rigid_body.h"
#include "core/parameters.h"
#include "core/rider/yeadon.h"

namespace bikestab::rider {

// The bicycle's measured geometry the placement needs (<Name>Measured.txt), metres and radians.
struct SeatGeometry {
  double lcs = 0;    // chain stay: rear hub to bottom bracket
  double hbb = 0;    // bottom bracket height
  double lsp = 0;    // seat post length (top of the seat tube to the seat)
  double lst = 0;    // seat tube length (bottom bracket to its top)
  double lamst = 0;  // seat tube angle from the horizontal
  double whb = 0;    // handlebar width (grip to grip)
  double LhbR = 0;   // rear hub to a grip
  double LhbF = 0;   // front hub to a grip
};
// The eight values of a Measured.txt; errors (missing, not a single number) named as bp_text does.
SeatGeometry read_seat_geometry(const files::TextFile& measured, FieldErrors& errors);

struct PlacedRider {
  Configuration configuration;  // the CFG's angles with the solved joints
  loads::RigidBody body;        // in the benchmark frame, about its mass centre
};

// Places the human. `where` names the input in errors ("<cfg file>" or a field path). Throws
// ValidationError when the rider cannot reach the pedals or the handlebars (no solution, or one
// outside the joints' ranges).
PlacedRider place_rider(const Human& human, const Configuration& cfg, const SeatGeometry& g, const Params& bicycle,
                        const std::string& where);

// The bicycle with the rider lumped into the rear frame (BicycleParameters' combine_bike_rider).
Params add_rider(const Params& bicycle, const PlacedRider& rider);

}  // namespace bikestab::rider
