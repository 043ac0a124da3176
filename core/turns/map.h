// The stability map of steady turns in (speed, lean) (docs/TURNS.md).
//
// The free-rolling stability of a turn is the Routh-Hurwitz test of its deflated quartic
// s^4 + a1 s^3 + a2 s^2 + a3 s + a4 (turn.h). Stability can change only where
//   fold:  a4 = 0            (a real eigenvalue through 0: the turn family folds), or
//   Hopf:  Delta3 = a1 a2 a3 - a3^2 - a1^2 a4 = 0 with a3 > 0  (the weave pair through +-i w).
// Both are even in the lean, so at lean 0 they reduce to the upright conditions: the fold meets
// lean 0 at the capsize speed and the Hopf curve at the weave speed of core's exact band. Each
// boundary is traced from its upright end by pseudo-arclength continuation of G(v, lean) = 0 in
// the plane (v in m/s, lean in degrees), predictor along the tangent, chord-Newton corrector:
// every point on a curve is a root of its condition to 1e-10, not a grid cell. The two curves
// end where a3 = 0 on them: the Bogdanov-Takens point (a double zero eigenvalue), solved by
// Newton on a3 = a4 = 0. The largest stable lean is the maximum of the lean over the fold curve
// (lean_fold(v) by a secant at fixed speed, maximised by parabolic interpolation), likewise the
// largest lateral acceleration. The hands-free curve (T_delta = 0) is continued in lean from the
// capsize speed by Newton in (steer, speed).
#pragma once

#include <optional>
#include <vector>

#include "core/canonical.h"
#include "core/multibody/whipple.h"
#include "core/turns/turn.h"

namespace bikestab::turns {

struct MapPoint {
  double speed = 0;  // m/s
  double lean = 0;   // rad (benchmark phi, >= 0)
};

struct MapRequest {
  double speed_min = 0.5, speed_max = 10;  // m/s
  double lean_max = 0.35;                  // rad
  double step = 0.25;                      // continuation step in (m/s, degrees)
};

struct Extremum {
  double value = 0;  // lean (rad) or lateral acceleration (g)
  double speed = 0;  // m/s
  double lean = 0;   // rad
};

struct TurnMap {
  MapRequest request;
  std::optional<double> weave_speed, capsize_speed;  // core's upright band (the map's lower edge)
  std::vector<MapPoint> hopf, fold, hands_free;
  std::optional<Turn> bogdanov_takens;
  std::optional<Extremum> largest_stable_lean, largest_lateral_acceleration;
  long evaluations = 0;  // turn solve-and-linearise evaluations (all parts)
  long evaluations_hopf = 0, evaluations_fold = 0, evaluations_hands_free = 0;
};

enum class Boundary { fold, hopf };

// The condition's value at (v, lean): a4 (fold) or Delta3 (Hopf) of the free-rolling quartic.
double boundary_condition(const Turn& t, Boundary b);

// The speed where condition `b` vanishes at lean `lean` (secant from `speed_guess`). Throws NoTurn.
double boundary_speed(const multibody::Whipple& m, Boundary b, double lean, double speed_guess);

// The map; `upright` is the design's canonical linearisation (for the band).
TurnMap turn_map(const multibody::Whipple& m, const Canonical& upright, const MapRequest& request);

}  // namespace bikestab::turns
