// The Yeadon human-body model: M. R. Yeadon (1990), "The simulation of aerial movement II: a
// mathematical inertia model of the human body", J. Biomech. 23:67-74.
//
// The body is 11 segments (pelvis P, thorax T, chest-head C, upper arms A1 B1, forearm-hands A2
// B2, thighs J1 K1, shank-feet J2 K2) of 40 solids: 39 stadium solids (a solid between two
// stadia, a stadium being a rectangle with semicircular ends, of radius r and half straight
// length t) and a semi-ellipsoid for the top of the head. Their shapes come from 95
// measurements (lengths from the joint at the segment's base, perimeters, widths, depths), their
// masses from segment densities (Dempster's table by default, as the yeadon package), scaled
// uniformly so that the body has the measured total mass when one is given. 21 angles place the
// segments (somersault, tilt, twist of the pelvis, and the joints); each joint rotation is a
// body-fixed x-y-z (1-2-3) sequence.
//
// Frame (the yeadon package's "global frame"): origin at the centre of the Ls0 stadium (bottom
// of the pelvis, the hip-joint level), x to the body's left, y backward, z up from pelvis to head
// in the zero configuration.
//
// Conventions kept from the yeadon package (chrisdembia/yeadon 1.x), the reference the tests
// compare with and the model BicycleParameters places on its bicycles:
//  - the limbs are averaged left and right before the solids are built (its `symmetric=True`);
//  - the levels it derives: La1L = La2L/2, Lj2L = (Lj1L + Lj3L)/2, Lj7L = (Lj6L + Lj8L)/2, the
//    acromion stadium from the shoulder stadium (r5 = 0.57 r4, t5 = w4/2 - r5), the hip stadium
//    Lj0 a circle of radius sqrt(r0 w0)/2, a stadium whose perimeter and width give a negative r
//    or t is made a circle;
//  - YeadonVariant::package also keeps two slips of the package, so that the numbers equal those
//    of the package and of BicycleParameters' data set: each segment's inertia (about its mass
//    centre, in its own axes: L) is rotated into the global frame as R^T L R, where R maps the
//    segment's axes to the global ones (v_global = R v_segment; the consistent rotation is
//    R L R^T), and the mass centre of a solid between two
//    circles (a truncated cone) is measured from the wrong end (h - z instead of z).
//    YeadonVariant::corrected computes both as the paper does (docs/RIDERS.md, "Where the yeadon
//    package differs from the paper").
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "core/loads/rigid_body.h"
#include "core/parameters.h"

namespace bikestab::rider {

// The 95 measurements, in the order of the yeadon package's input template.
inline constexpr std::array<std::string_view, 95> kMeasurementNames = {
    "Ls1L", "Ls2L", "Ls3L", "Ls4L", "Ls5L", "Ls6L", "Ls7L", "Ls8L", "Ls0p", "Ls1p", "Ls2p", "Ls3p", "Ls5p", "Ls6p",
    "Ls7p", "Ls0w", "Ls1w", "Ls2w", "Ls3w", "Ls4w", "Ls4d", "La2L", "La3L", "La4L", "La5L", "La6L", "La7L", "La0p",
    "La1p", "La2p", "La3p", "La4p", "La5p", "La6p", "La7p", "La4w", "La5w", "La6w", "La7w", "Lb2L", "Lb3L", "Lb4L",
    "Lb5L", "Lb6L", "Lb7L", "Lb0p", "Lb1p", "Lb2p", "Lb3p", "Lb4p", "Lb5p", "Lb6p", "Lb7p", "Lb4w", "Lb5w", "Lb6w",
    "Lb7w", "Lj1L", "Lj3L", "Lj4L", "Lj5L", "Lj6L", "Lj8L", "Lj9L", "Lj1p", "Lj2p", "Lj3p", "Lj4p", "Lj5p", "Lj6p",
    "Lj7p", "Lj8p", "Lj9p", "Lj8w", "Lj9w", "Lj6d", "Lk1L", "Lk3L", "Lk4L", "Lk5L", "Lk6L", "Lk8L", "Lk9L", "Lk1p",
    "Lk2p", "Lk3p", "Lk4p", "Lk5p", "Lk6p", "Lk7p", "Lk8p", "Lk9p", "Lk8w", "Lk9w", "Lk6d"};

// The 21 configuration angles [rad], in the order of the yeadon package's CFG template.
inline constexpr std::array<std::string_view, 21> kConfigurationNames = {
    "somersault",   "tilt",          "twist",        "PTsagittalFlexion", "PTbending",    "TCspinalTorsion",
    "TCsagittalSpinalFlexion", "CA1extension", "CA1adduction", "CA1rotation", "CB1extension", "CB1abduction",
    "CB1rotation",  "A1A2extension", "B1B2extension", "PJ1extension",    "PJ1adduction", "PK1extension",
    "PK1abduction", "J1J2flexion",   "K1K2flexion"};
// The range of each angle in Yeadon's model [rad] (the yeadon package's CFGbounds).
struct AngleRange {
  double lo, hi;
};
extern const std::array<AngleRange, 21> kConfigurationRanges;

std::optional<std::size_t> measurement_index(std::string_view name);
std::optional<std::size_t> configuration_index(std::string_view name);

struct Measurements {
  std::array<double, 95> values{};  // metres
  double total_mass = -1;           // kg; <= 0: none measured (densities unscaled)
  double operator()(std::string_view name) const;
};

struct Configuration {
  std::array<double, 21> angles{};  // radians
  double& operator[](std::string_view name);
  double operator[](std::string_view name) const;
};

enum class DensitySet { dempster, chandler, clauser };
enum class YeadonVariant { package, corrected };

// `<Rider>YeadonMeas.txt`: `name: value` lines (`#` comments), the 95 measurements, a
// `measurementconversionfactor` (to metres; required, non-zero) and an optional `totalmass`.
// Errors name "<file>:<line>: <name>" (a missing one "<file>: <name>"): malformed line, unknown
// name, a name given twice, a value that is not a positive finite number, a missing measurement.
Measurements read_measurements(std::string_view text, const std::string& file);
// `<Rider><Bike>YeadonCFG.txt`: the 21 angles, each `name: value` (the yeadon package's older
// names, e.g. somersalt, are accepted for the current ones), each within its range.
Configuration read_configuration(std::string_view text, const std::string& file);

// The 40 solids of one person, built once; mass properties for any configuration.
class Human {
 public:
  explicit Human(const Measurements& m, DensitySet densities = DensitySet::dempster, bool symmetric = true,
                 YeadonVariant variant = YeadonVariant::package);

  // The whole body in the global frame (mass centre from the origin, inertia about it).
  loads::RigidBody body(const Configuration& cfg) const;

  // Points and axes used to place the body on a bicycle, in the global frame.
  struct Landmarks {
    Eigen::Vector3d left_heel;        // the distal end of the j5 solid (ankle + Lj6L, on the shank axis)
    Eigen::Vector3d left_hand;        // on the forearm axis, La5L beyond the wrist (base of thumb)
    Eigen::Vector3d left_elbow_axis;  // x axis of the left upper arm (the elbow's hinge axis)
  };
  Landmarks landmarks(const Configuration& cfg) const;

  const Measurements& measurements() const { return meas_; }  // averaged when symmetric, metres
  double density_scale() const { return scale_; }

  // A solid in its own frame: origin at the centre of its base stadium, z along the segment.
  struct Solid {
    double mass = 0, zcom = 0, height = 0;
    Eigen::Vector3d moments = Eigen::Vector3d::Zero();  // principal moments about its mass centre
  };

 private:
  void build(double scale);
  Measurements meas_;
  DensitySet densities_;
  YeadonVariant variant_;
  double scale_ = 1;
  std::array<Solid, 40> solids_{};
  double shoulder_width_ = 0, hip_width_ = 0;
};

}  // namespace bikestab::rider
