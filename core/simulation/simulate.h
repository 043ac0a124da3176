// Nonlinear time simulation of the Whipple bicycle (docs/SIMULATION.md).
//
// The reduced equations of core/multibody/dynamics.h (Kane's equations by coordinate
// partitioning) are affine in the independent accelerations u' = [lean'', steer'', rear spin']:
//   Q(q, u, u') = Q(q, u, 0) + M(q) u' = applied,
//   M = sum_b m_b V_b^T V_b + W_b^T I_b W_b   (V_b, W_b the partial velocities of body b),
// so one evaluation of the motion at u' = 0 gives both the mass matrix and the bias. Two settings:
//   free rolling    three rows, the rear spin is a state and varies; no driving torque, so the
//                   energy is conserved (without a push);
//   constant speed  the lean and steer rows, rear spin held (spind = 0) by a driving torque.
// Pitch is solved from the holonomic front-contact constraint at every evaluation (Newton,
// warm-started), never integrated; the nonholonomic constraints are eliminated by the
// reduction, so nothing drifts but the integration error itself. Yaw and the rear contact point
// are integrated from the dependent rates; the front contact point follows from the pose.
//
// Integrator: Boost.Odeint's runge_kutta_dopri5 (Dormand-Prince 5(4), error-controlled, FSAL,
// with dense output for the samples and the fall time).
//
// Everything in and out is in the benchmark convention (Meijaard et al. 2007: x forward, y right,
// z down; roll phi, steer delta, yaw psi), converted at this boundary from the multibody one
// (lean = phi, steer = -delta, yaw = -psi, y = -y_benchmark).
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/canonical.h"
#include "core/multibody/whipple.h"

namespace bikestab::simulation {

enum class Setting { free_rolling, constant_speed };

// A load in time: none, constant, a step at `start`, or a pulse over [start, start + length).
struct Profile {
  enum class Shape { none, constant, step, pulse };
  Shape shape = Shape::none;
  double magnitude = 0;
  double start = 0;
  double length = 0;
  double at(double t) const;
  // The times where the load jumps (integration restarts there).
  std::vector<double> breaks() const;
};

struct Push {
  Profile steer_torque;   // T_delta, N m, about the benchmark's steer axis (delta positive)
  Profile lateral_force;  // N, horizontal, perpendicular to the rear frame's heading, + right
  // The point of the rear frame where the lateral force acts, benchmark axes from the rear
  // contact at the upright equilibrium (x forward, z down); nullopt: the rear frame mass centre.
  std::optional<double> point_x, point_z;
};

// Initial state (benchmark convention) and the run.
struct Initial {
  double roll = 0, steer = 0, roll_rate = 0, steer_rate = 0;  // rad, rad/s
  double speed = 0;                                           // m/s (rear wheel, rR x spin)
};

struct Request {
  Setting setting = Setting::free_rolling;
  Initial initial;
  Push push;
  double duration = 5.0;     // s
  double interval = 0.01;    // s between samples
  double tolerance = 1e-10;  // relative and absolute error per step
  double roll_limit = 1.2;   // rad: |roll| beyond it is a fall
  bool linear = true;        // also the linear model's response
  long max_evaluations = 0;  // stop after this many right-hand sides (0: no limit)
};

struct Sample {
  double t;
  double roll, steer, roll_rate, steer_rate;
  double pitch;     // rear frame pitch relative to the upright equilibrium (benchmark: + nose up)
  double yaw;       // benchmark psi
  double x, y;      // rear contact
  double xf, yf;    // front contact
  double speed;     // rR x rear spin rate, m/s
  double energy;    // kinetic + potential (rear contact height 0), J
};

struct LinearSample {
  double roll, steer, roll_rate, steer_rate;
};

struct Result {
  Setting setting = Setting::free_rolling;
  std::vector<Sample> samples;
  std::vector<LinearSample> linear;  // at the same times, empty unless asked
  bool fell = false;
  std::optional<double> fall_time;  // the first time |roll| reaches the limit or contact is lost
  std::string fall_reason;          // "roll limit" | "front wheel contact lost"
  bool stopped = false;             // the evaluation budget ran out before the duration
  long rhs_evaluations = 0;
  long steps = 0;
};

// Throws std::domain_error when the initial state admits no front contact.
// `linear` (benchmark-convention matrices of the same design) gives the linear response.
Result simulate(const multibody::Whipple& m, const Request& r, const Canonical* linear = nullptr);

// The linear model's generalised forces [T_phi, T_delta] of a unit lateral force at the push's
// point (the partial velocities at the upright equilibrium).
std::array<double, 2> lateral_force_coefficients(const multibody::Whipple& m, const Push& push);

// The accelerations at one state (benchmark convention).
struct Accelerations {
  double roll_acc = 0, steer_acc = 0;  // rad/s^2
  double speed_acc = 0;                // rR x rear spin acceleration (0 at constant speed)
  double spin_acc = 0;                 // rear spin acceleration, rad/s^2
  double pitch = 0;                    // rear frame pitch, benchmark, from the upright equilibrium
  double pitch_rate = 0, yaw_rate = 0;  // benchmark theta', psi'
  double x_rate = 0, y_rate = 0;        // rear contact velocity in the heading frame
  double front_spin_rate = 0;           // front wheel spin rate (forward rolling positive)
  double drive_torque = 0;              // rear wheel torque holding the spin (constant speed)
  double energy = 0;
};
Accelerations accelerations(const multibody::Whipple& m, const Initial& x, Setting s, double steer_torque = 0);

// The integrator's right-hand side itself (benchmarks): y = [lean, steer, lean', steer', rear
// spin, yaw, x, y] in the multibody convention, no load. The closure owns what it needs.
using StateVector = std::array<double, 8>;
std::function<void(const StateVector&, StateVector&)> right_hand_side(const multibody::Whipple& m, Setting s);

// Multibody-convention core (tests): independent accelerations [lean'', steer'', spin'] at
// lean, steer, their rates and the rear spin rate, free rolling, no load.
struct MultibodyAccelerations {
  double lean_acc, steer_acc, spin_acc;
  double pitch;                         // multibody pitch
  double pitch_rate, yaw_rate;          // multibody
  double x_rate, y_rate, front_spin_rate;
};
MultibodyAccelerations multibody_accelerations(const multibody::Whipple& m, double lean, double steer,
                                               double lean_rate, double steer_rate, double spin);

}  // namespace bikestab::simulation
