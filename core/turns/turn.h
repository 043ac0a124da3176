// Steady turns of the Whipple bicycle (docs/TURNS.md): equilibria of the nonlinear reduced
// equations (core/multibody/dynamics.h) with constant lean and steer, q' = q'' = 0, and a constant
// rear-wheel spin rate v / rR; their linearisation by forward-mode AD and their eigenvalues.
//
// Conventions. Inside, the multibody coordinates (lean = benchmark phi, steer = -benchmark delta).
// Every result below is in the benchmark convention: lean phi (positive to the right), steer
// delta (positive to the right, about the downward steer axis) and the steer torque T_delta about
// that axis. Speed v is the rear contact speed rR * spin (the speed of the rear contact point
// along its path, exactly, at any lean).
//
// Equations. F(q, q', q''; spin, spin') = Q (lean, steer, rear spin) of dynamics.h. A steady turn
// at speed v and lean phi: F_lean = 0 fixes the steer (Newton in steer), T = F_steer is the steer
// torque that holds it, and F_spin = 0 holds by energy (no propulsive torque is needed).
//
// Linearisations about the turn (state x = [lean, steer, lean', steer'] or [..., spin]):
//  - held rate: the rear-wheel spin rate is held constant (a drive torque does it): 4 states,
//    M dq'' + C dq' + K dq = 0 from the lean and steer equations;
//  - free rolling: no torque on the rear wheel, spin is a fifth state and the rear-spin equation
//    joins (M3 [dq''; dspin'] = -N dx). This 5x5 matrix has one zero eigenvalue by structure:
//    the steady turns at one steer torque form a one-parameter family (parametrised by the
//    speed), and the tangent to that family is a null vector. It is deflated exactly: the
//    characteristic polynomial's constant term is dropped and the remaining quartic
//    s^4 + a1 s^3 + a2 s^2 + a3 s + a4 holds the four meaningful eigenvalues. Its
//    coefficients are the elementary symmetric functions of the five eigenvalues (robust when a
//    second eigenvalue approaches zero at a fold). The free-rolling stability (the default, as
//    in Basu-Mandal 2007 and the peers) is the Routh-Hurwitz test of that quartic:
//    a1, a3, a4 > 0 and Delta3 = a1 a2 a3 - a3^2 - a1^2 a4 > 0.
#pragma once

#include <array>
#include <complex>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/multibody/whipple.h"

namespace bikestab::turns {

using Complex = std::complex<double>;

struct LabelledEigenvalue {
  Complex s;
  std::string mode;  // "weave", "capsize", "castor", or "real" (a split weave pair)
};

struct TurnEigen {
  std::vector<LabelledEigenvalue> values;  // 4 meaningful eigenvalues, labelled
  std::array<double, 5> quartic{};         // 1, a1, a2, a3, a4 (free rolling) or det-normalised (held)
  bool stable = false;
};

struct Turn {
  double speed = 0;         // m/s, rear contact speed
  double lean = 0;          // rad, benchmark phi
  double steer = 0;         // rad, benchmark delta
  double pitch = 0;         // rad, rear-frame pitch (multibody frame 3)
  double steer_torque = 0;  // N m, benchmark T_delta
  double spin = 0;          // rear-wheel rate, rad/s (v / rR)
  double front_spin = 0;    // front-wheel rate, rad/s
  double yaw_rate = 0;      // rad/s, positive turning right (with the lean)
  double radius = 0;        // m, rear contact path (signed: positive turning right)
  double front_radius = 0;  // m, front contact path (unsigned)
  double rear_centre_radius = 0;  // m, rear wheel centre path (unsigned)
  double lateral_acceleration = 0;  // v^2 / radius / g, signed like the radius
  double lean_residual = 0;         // |F_lean| at the solution, N m
  TurnEigen free_rolling;           // the stability of the turn (default)
  TurnEigen held_rate;              // rear-wheel rate held
  double structural_zero = 0;       // |eigenvalue| deflated from the free-rolling 5x5
  // Top view in the ground frame with the rear contact at the origin, heading +x, y to the right:
  // the rear and front contact points and the turn centre.
  std::array<double, 2> front_contact{}, centre{};
};

// Thrown when no steady turn exists for the inputs (no steer solves F_lean = 0, no contact).
struct NoTurn : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Statistics: solve-and-linearise evaluations since the last reset (the benchmark count).
long evaluation_count();
void reset_evaluation_count();

// The turn at speed v (> 0) and lean phi (benchmark convention), steer from Newton started at
// `steer_guess` (benchmark delta), pitch Newton from `pitch_guess`. With `linearise` false the
// eigenvalues are left empty. Throws NoTurn.
Turn turn_at(const multibody::Whipple& m, double speed, double lean, double steer_guess, double pitch_guess,
             bool linearise = true);

// The same, with the steer guessed by continuation in lean from upright (the branch of turns
// that meets upright straight running as the lean goes to 0).
Turn solve_turn(const multibody::Whipple& m, double speed, double lean);

// The turn at speed v whose rear contact path has radius R (signed, positive right), by
// continuation in lean from upright and a secant on the lean.
Turn solve_turn_radius(const multibody::Whipple& m, double speed, double radius);

// A hands-free turn (T_delta = 0) at lean phi: Newton in (steer, speed) from the guesses.
Turn hands_free_at(const multibody::Whipple& m, double lean, double steer_guess, double speed_guess,
                   double pitch_guess);

// The raw free-rolling state Jacobian (5x5, rows/cols [lean, steer, lean', steer', spin]) and
// residuals F (lean, steer, spin) at a given state in benchmark convention: for the tests.
struct RawLinearisation {
  std::array<double, 3> F{};
  std::array<std::array<double, 5>, 5> A{};
  std::array<Complex, 5> eigenvalues{};
};
RawLinearisation raw_free_rolling(const multibody::Whipple& m, double lean, double steer, double spin,
                                  double pitch_guess);

}  // namespace bikestab::turns
