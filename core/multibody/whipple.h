// The multibody description of a Whipple bicycle: four rigid bodies (rear wheel, rear frame,
// front frame, front wheel), two revolute wheel axles and a revolute steer axis, two
// knife-edge wheels rolling without slip on flat ground, gravity. Plain data; every algorithm
// is a free function (kinematics.h, dynamics.h, equilibrium.h, linearise.h).
//
// Frames (docs/MULTIBODY.md): the multibody model uses the sevilla convention, z up, x
// forward, y left, gravity along -z.
//  - Frame 3 (rear frame): origin at the rear wheel centre, orientation
//    Rz(yaw) Rx(lean) Ry(pitch); pitch is fixed by the front contact.
//  - Frame 4 (front frame): frame 3 turned by the steer angle about the steer axis `e`.
//  - The rear wheel spins about the y axis of Rz(yaw) Rx(lean); the front wheel about the y
//    axis of frame 4. Wheels are axisymmetric: inertia diag(Ixx, Iyy, Ixx).
// Lengths in m, masses in kg, inertias in kg m^2 about the body's own mass centre.
// A Whipple bicycle is left-right symmetric: every vector below has y = 0 and every tensor
// has zero xy and yz products (enforced by check_model).
#pragma once

#include <Eigen/Core>

namespace bikestab::multibody {

using Vec3d = Eigen::Vector3d;
using Mat3d = Eigen::Matrix3d;

struct Wheel {
  double r = 0;    // radius
  double m = 0;    // mass (at the wheel centre)
  double Ixx = 0;  // diametral inertia (= Izz)
  double Iyy = 0;  // spin inertia
};

struct Frame {
  double m = 0;
  Vec3d com = Vec3d::Zero();  // mass centre: rear frame from the rear wheel centre (frame 3),
                              // front frame from the steer point (frame 4)
  Mat3d I = Mat3d::Zero();    // inertia tensor about the mass centre, in the frame's own axes
};

struct Whipple {
  Wheel rear_wheel;
  Frame rear_frame;
  Vec3d steer_point = Vec3d::Zero();  // a point of the steer axis, from the rear wheel centre, frame 3
  Vec3d steer_axis = Vec3d::UnitZ();  // unit direction, frame 3; points up at the equilibrium
  Frame front_frame;
  Vec3d front_wheel_centre = Vec3d::Zero();  // from the steer point, frame 4
  Wheel front_wheel;
  double g = 9.81;  // gravity, m/s^2, along -z
};

// Internal invariants of a description built by the mappings (convert.h): finite numbers,
// left-right symmetry, unit steer axis, positive radii. Throws std::logic_error: bad user
// input is caught earlier by bikestab::validate or multibody::validate.
void check_model(const Whipple& m);

}  // namespace bikestab::multibody
