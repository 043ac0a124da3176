// Added loads (core/loads/): exact combination and removal, a point mass at the rear frame's mass
// centre changes only its mass, two combinations computed by hand, and the JSON form's errors.
#include <gtest/gtest.h>

#include <cmath>

#include "core/input.h"
#include "core/loads/loads.h"
#include "core/loads/loads_input.h"
#include "core/presets.h"

using namespace bikestab;
using namespace bikestab::loads;

namespace {

const Params& benchmark() { return *find_preset("benchmark")->bicycle.benchmark(); }

std::vector<FieldError> errors_of(const nlohmann::json& j) {
  FieldErrors e;
  read_bicycle(j, "bicycle", e);
  try {
    e.throw_if_any();
  } catch (const ValidationError& v) {
    return v.errors();
  }
  return {};
}

}  // namespace

// Round-off tolerance of add-then-remove: 1e-13 relative to each parameter (or 1e-13 of the
// frame's largest inertia for a product of inertia).
TEST(Loads, AddingThenRemovingIsExact) {
  Load a;
  a.frame = Frame::rear;
  a.shape = Shape::cuboid;
  a.mass = 7.5;
  a.sides = {0.4, 0.3, 0.25};
  a.position = {-0.2, 0, -0.75};
  a.rotation = {0, 0.3, 0};
  Load c;
  c.frame = Frame::front;
  c.shape = Shape::cylinder;
  c.mass = 2.5;
  c.radius = 0.12;
  c.length = 0.3;
  c.axis = 1;
  c.position = {1.05, 0, -0.8};
  Load p1, p2;  // panniers either side
  p1.mass = p2.mass = 4;
  p1.position = {-0.15, 0.2, -0.4};
  p2.position = {-0.15, -0.2, -0.4};
  const std::vector<Load> all = {a, c, p1, p2};
  const Params with = add_loads(benchmark(), all);
  EXPECT_NEAR(with.mB, benchmark().mB + 15.5, 1e-12);
  const Params back = remove_loads(with, all);
  for (std::size_t i = 0; i < Params::kCount; ++i)
    EXPECT_NEAR(back[i], benchmark()[i], 1e-13 * std::max({std::abs(benchmark()[i]), benchmark().IBxx, 1.0}))
        << kParamNames[i];
}

TEST(Loads, PointMassAtTheMassCentreChangesOnlyTheMass) {
  const Params& p = benchmark();
  Load l;
  l.mass = 20;
  l.position = {p.xB, 0, p.zB};
  const Params q = add_loads(p, {l});
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    if (kParamNames[i] == "mB")
      EXPECT_DOUBLE_EQ(q.mB, p.mB + 20);
    else
      EXPECT_NEAR(q[i], p[i], 1e-15 * std::max(1.0, std::abs(p[i]))) << kParamNames[i];
  }
}

// By hand: the benchmark's rear frame (mB 85, (0.3, -0.9), IBxx 9.2, IByy 11, IBzz 2.8, IBxz 2.4)
// and a 15 kg point at (-0.1, -0.7): m = 100, x = (85*0.3 - 15*0.1)/100 = 0.24,
// z = (85*(-0.9) + 15*(-0.7))/100 = -0.87; the offsets from the new centre are B (0.06, -0.03),
// point (-0.34, 0.17):
//   IBxx = 9.2 + 85*0.03^2 + 15*0.17^2 = 9.2 + 0.0765 + 0.4335 = 9.71
//   IByy = 11 + 85*(0.06^2+0.03^2) + 15*(0.34^2+0.17^2) = 11 + 0.3825 + 2.1675 = 13.55
//   IBzz = 2.8 + 85*0.06^2 + 15*0.34^2 = 2.8 + 0.306 + 1.734 = 4.84
//   IBxz = 2.4 - 85*0.06*(-0.03) - 15*(-0.34)*0.17 = 2.4 + 0.153 + 0.867 = 3.42
TEST(Loads, PointMassByHand) {
  Load l;
  l.mass = 15;
  l.position = {-0.1, 0, -0.7};
  const Params q = add_loads(benchmark(), {l});
  EXPECT_NEAR(q.mB, 100, 1e-12);
  EXPECT_NEAR(q.xB, 0.24, 1e-14);
  EXPECT_NEAR(q.zB, -0.87, 1e-14);
  EXPECT_NEAR(q.IBxx, 9.71, 1e-13);
  EXPECT_NEAR(q.IByy, 13.55, 1e-13);
  EXPECT_NEAR(q.IBzz, 4.84, 1e-13);
  EXPECT_NEAR(q.IBxz, 3.42, 1e-13);
}

// By hand: a cylinder on the front frame (benchmark H: mH 4, (0.9, -0.7), IHxx 0.05892,
// IHyy 0.06, IHzz 0.00708, IHxz -0.00756) of 2 kg, radius 0.1, length 0.4, its axis along z
// rotated by 90 degrees about y (so along x), at the frame's mass centre: own moments along
// 0.01, across (3*0.01 + 0.16)/12*2 = 0.0316667; rotated, xx = 0.01, yy = zz = 0.0316667.
//   mH 6, same centre; IHxx = 0.06892, IHyy = 0.0916667, IHzz = 0.0387467, IHxz unchanged.
TEST(Loads, RotatedCylinderByHand) {
  Load l;
  l.frame = Frame::front;
  l.shape = Shape::cylinder;
  l.mass = 2;
  l.radius = 0.1;
  l.length = 0.4;
  l.axis = 2;
  l.rotation = {0, M_PI / 2, 0};
  l.position = {0.9, 0, -0.7};
  const Params q = add_loads(benchmark(), {l});
  const double across = 2 * (3 * 0.01 + 0.16) / 12;
  EXPECT_NEAR(q.mH, 6, 1e-14);
  EXPECT_NEAR(q.xH, 0.9, 1e-15);
  EXPECT_NEAR(q.zH, -0.7, 1e-15);
  EXPECT_NEAR(q.IHxx, 0.05892 + 0.01, 1e-15);
  EXPECT_NEAR(q.IHyy, 0.06 + across, 1e-15);
  EXPECT_NEAR(q.IHzz, 0.00708 + across, 1e-15);
  EXPECT_NEAR(q.IHxz, -0.00756, 1e-15);
}

TEST(Loads, JsonFormEqualsTheTypedOne) {
  const auto b = parse_bicycle(nlohmann::json::parse(R"({"preset": "benchmark", "loads": [
      {"body": "rear", "shape": "point", "mass": 15, "position": [-0.1, -0.7]}]})"));
  EXPECT_NEAR(b.benchmark()->IBxz, 3.42, 1e-13);
  EXPECT_NEAR(b.benchmark()->mB, 100, 1e-12);
}

TEST(Loads, BadLoadsNameTheirField) {
  auto e = errors_of(nlohmann::json::parse(R"({"preset": "benchmark", "loads": [
      {"body": "rear", "shape": "point", "mass": 1, "position": [0, -1]},
      {"body": "side", "shape": "cuboid", "mass": -2, "position": [0, -1]}]})"));
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].field, "bicycle.loads[1].body");
  EXPECT_EQ(e[1].field, "bicycle.loads[1].mass");
  e = errors_of(nlohmann::json::parse(R"({"preset": "benchmark", "loads": [
      {"body": "rear", "shape": "cuboid", "mass": 1, "position": [0, -1]}]})"));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "bicycle.loads[0].sides");
  // one pannier alone is not symmetric
  e = errors_of(nlohmann::json::parse(R"({"preset": "benchmark", "loads": [
      {"body": "rear", "shape": "point", "mass": 4, "position": [-0.1, 0.2, -0.4]}]})"));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "bicycle.loads");
  EXPECT_NE(e[0].message.find("symmetric"), std::string::npos);
}
