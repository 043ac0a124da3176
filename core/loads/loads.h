// Added loads: rigid bodies fixed to the rear frame B or to the front frame H (a child seat,
// panniers, a battery, a front basket), combined exactly into the benchmark parameters (the
// parallel-axis theorem and rotations, core/loads/rigid_body.h) and removable exactly.
//
// A load is given in the benchmark frame (x forward, y right, z down, origin at the rear
// contact): its shape's mass centre at `position`, its own axes rotated by `rotation` (body-fixed
// x-y-z angles, radians) from the benchmark axes. Shapes: a point mass; a cuboid of sides
// (a, b, c) along its x, y, z axes; a solid cylinder of radius r and length L along its x, y or z
// axis. The benchmark model is symmetric about the x-z plane, so the loads of one frame taken
// together must be too (a pannier on each side): what they add to yB, Ixy and Iyz must vanish.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/loads/rigid_body.h"
#include "core/parameters.h"

namespace bikestab::loads {

enum class Frame { rear, front };  // B (rear frame and rider), H (fork and handlebar)
enum class Shape { point, cuboid, cylinder };

struct Load {
  Frame frame = Frame::rear;
  Shape shape = Shape::point;
  double mass = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();  // body-fixed x-y-z angles [rad]
  Eigen::Vector3d sides = Eigen::Vector3d::Zero();     // cuboid
  double radius = 0, length = 0;                       // cylinder
  int axis = 2;                                        // cylinder: 0 x, 1 y, 2 z (its own axes)
};

// The load as a rigid body in the benchmark frame.
RigidBody body_of(const Load& load);

// Frame B or H of the parameters as a rigid body (y = 0, Ixy = Iyz = 0).
RigidBody frame_body(const Params& p, Frame f);
// The parameters with frame B or H replaced by `body`, its out-of-plane terms (y, Ixy, Iyz)
// dropped.
Params with_body(Params p, Frame f, const RigidBody& body);

// The loads combined into their frames. Throws ValidationError (field "<path>") when the loads of
// a frame together are not symmetric about the x-z plane (relative 1e-9).
Params add_loads(const Params& p, const std::vector<Load>& loads, const std::string& path = "loads");
// The inverse: the loads taken out again (the parameters add_loads was given, to round-off).
Params remove_loads(const Params& p, const std::vector<Load>& loads);

std::string_view frame_name(Frame f);
std::string_view shape_name(Shape s);

}  // namespace bikestab::loads
