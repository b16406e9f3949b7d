// EstimateCuboid against hand-made point sets: a box of known pose and size, touched where the
// exploration touches it.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tactile/geometry.h"

namespace liftgym::agents {
namespace {

// A box lying on the table: centre (cx, cy), main axis at theta, size L x W x H.
struct Box {
  double cx, cy, theta, length, width, height;
  // World point at (s along the axis, t along the left normal, z).
  Point3 At(double s, double t, double z) const {
    const double c = std::cos(theta), sn = std::sin(theta);
    return {cx + s * c - t * sn, cy + s * sn + t * c, z};
  }
};

// The points the exploration collects: two contacts per side face, one separate point per
// end on each face, one top point per face.
TouchPoints Touch(const Box& b) {
  TouchPoints p;
  const double hw = b.width / 2, hl = b.length / 2;
  p.side_a_contacts = {b.At(-0.04, hw, 0.02), b.At(0.04, hw, 0.02)};
  p.side_b_contacts = {b.At(-0.03, -hw, 0.02), b.At(0.05, -hw, 0.02), b.At(0.01, -hw, 0.02)};
  p.end_separate_points = {b.At(hl, hw, 0.02), b.At(-hl, hw, 0.02), b.At(-hl, -hw, 0.02), b.At(hl, -hw, 0.02)};
  p.top_separate_points = {b.At(0.04, hw, b.height), b.At(0.01, -hw, b.height)};
  return p;
}

TEST(EstimateCuboid, RecoversPoseAndSizeOfAnExactBox) {
  const Box b{0.75, -0.03, 0.3, 0.400, 0.038, 0.060};
  const CuboidEstimate e = EstimateCuboid(Touch(b));
  ASSERT_TRUE(e.valid) << e.failure;
  EXPECT_NEAR(e.x_o, 0.75, 1e-9);
  EXPECT_NEAR(e.y_o, -0.03, 1e-9);
  EXPECT_NEAR(e.theta, 0.3, 1e-9);
  EXPECT_NEAR(e.length, 0.400, 1e-9);
  EXPECT_NEAR(e.width, 0.038, 1e-9);
  EXPECT_NEAR(e.height, 0.060, 1e-9);
  EXPECT_NEAR(e.centroid.z, 0.030, 1e-9);
  EXPECT_NEAR(e.max_face_residual, 0.0, 1e-9);
  // Vertices: mean is the centroid; the first bottom corner is at (-L/2, -W/2) in the axis frame.
  Point3 mean;
  for (const Point3& v : e.vertices) mean = mean + (1.0 / 8) * v;
  EXPECT_NEAR(mean.x, e.centroid.x, 1e-12);
  EXPECT_NEAR(mean.y, e.centroid.y, 1e-12);
  EXPECT_NEAR(mean.z, e.centroid.z, 1e-12);
  const Point3 v0 = b.At(-0.2, -0.019, 0.0);
  EXPECT_NEAR(e.vertices[0].x, v0.x, 1e-9);
  EXPECT_NEAR(e.vertices[0].y, v0.y, 1e-9);
  EXPECT_NEAR(e.vertices[6].z, 0.060, 1e-12);
  // AlongAxis / AxisCoordinate round trip.
  EXPECT_NEAR(e.AxisCoordinate(e.AlongAxis(0.0123)), 0.0123, 1e-12);
}

TEST(EstimateCuboid, ThetaIsInHalfOpenRangeWhateverTheFaceOrder) {
  // A box whose axis points "backwards" (theta + pi) is the same box: theta comes back in
  // [-pi/2, pi/2].
  const Box b{0.7, 0.05, -0.25 + std::numbers::pi, 0.3, 0.04, 0.05};
  const CuboidEstimate e = EstimateCuboid(Touch(b));
  ASSERT_TRUE(e.valid) << e.failure;
  EXPECT_NEAR(e.theta, -0.25, 1e-9);
  EXPECT_NEAR(e.axis_x, std::cos(-0.25), 1e-12);
  EXPECT_NEAR(e.length, 0.3, 1e-9);
  EXPECT_EQ(NormalizeAxisAngle(std::numbers::pi / 2 + 0.1), -std::numbers::pi / 2 + 0.1);
  EXPECT_NEAR(NormalizeAxisAngle(-3.0), -3.0 + std::numbers::pi, 1e-12);
}

TEST(EstimateCuboid, NoisyPointsGiveSubMillimetreErrors) {
  const Box b{0.78, 0.02, -0.2, 0.35, 0.045, 0.05};
  TouchPoints p = Touch(b);
  // +-0.3 mm off the faces, as the probes deliver them.
  p.side_a_contacts[0] = p.side_a_contacts[0] + Point3{0.0003 * -std::sin(-0.2), 0.0003 * std::cos(-0.2), 0};
  p.side_b_contacts[1] = p.side_b_contacts[1] + Point3{-0.0002 * -std::sin(-0.2), -0.0002 * std::cos(-0.2), 0};
  p.top_separate_points[0].z -= 0.0005;
  const CuboidEstimate e = EstimateCuboid(p);
  ASSERT_TRUE(e.valid) << e.failure;
  EXPECT_NEAR(e.length, 0.35, 1e-3);
  EXPECT_NEAR(e.width, 0.045, 1e-3);
  EXPECT_NEAR(e.height, 0.05, 1e-3);
  EXPECT_NEAR(e.theta, -0.2, 0.01);
}

TEST(EstimateCuboid, DropsAContactFarOffItsFace) {
  const Box b{0.75, 0.0, 0.1, 0.3, 0.04, 0.05};
  TouchPoints p = Touch(b);
  p.side_b_contacts.push_back(b.At(0.02, -0.02 - 0.006, 0.02));  // 6 mm outside: not on the face
  const CuboidEstimate e = EstimateCuboid(p);
  ASSERT_TRUE(e.valid) << e.failure;
  EXPECT_EQ(e.rejected_contacts, 1);
  EXPECT_NEAR(e.width, 0.04, 1e-6);
  EXPECT_NEAR(e.theta, 0.1, 1e-6);
}

TEST(EstimateCuboid, MainAxisIsTheLongestExtent) {
  // Faces touched are the short ends: the extent along them is the longer one... here the
  // "side" faces are 0.2 apart and the "ends" 0.05 apart, so the main axis is across them.
  TouchPoints p;
  p.side_a_contacts = {{0.70, 0.10, 0.02}, {0.72, 0.10, 0.02}};
  p.side_b_contacts = {{0.71, -0.10, 0.02}};
  p.end_separate_points = {{0.685, 0.10, 0.02}, {0.735, -0.10, 0.02}};
  p.top_separate_points = {{0.71, 0.10, 0.04}};
  const CuboidEstimate e = EstimateCuboid(p);
  ASSERT_TRUE(e.valid) << e.failure;
  EXPECT_NEAR(e.length, 0.2, 1e-9);
  EXPECT_NEAR(e.width, 0.05, 1e-9);
  EXPECT_NEAR(std::abs(e.theta), std::numbers::pi / 2, 1e-9);
  EXPECT_NEAR(e.x_o, 0.71, 1e-9);
  EXPECT_NEAR(e.y_o, 0.0, 1e-9);
}

TEST(EstimateCuboid, SaysWhatIsMissing) {
  const Box b{0.75, 0.0, 0.0, 0.3, 0.04, 0.05};
  TouchPoints p = Touch(b);
  p.side_b_contacts.clear();
  EXPECT_FALSE(EstimateCuboid(p).valid);
  p = Touch(b);
  p.end_separate_points = {b.At(0.15, 0.02, 0.02), b.At(0.15, -0.02, 0.02)};  // one end only
  const CuboidEstimate one_end = EstimateCuboid(p);
  EXPECT_FALSE(one_end.valid);
  EXPECT_NE(one_end.failure.find("one end"), std::string::npos) << one_end.failure;
  p = Touch(b);
  p.top_separate_points.clear();
  EXPECT_FALSE(EstimateCuboid(p).valid);
  p = Touch(b);
  p.side_a_contacts = {p.side_a_contacts[0]};
  p.side_b_contacts = {p.side_b_contacts[0]};  // one point per face: no direction
  EXPECT_FALSE(EstimateCuboid(p).valid);
}

TEST(PriorFromMetadata, ReadsTheProbeEnvsKeys) {
  Value m = Value::Dict();
  m.Set("object_x_range_m", Value::Of(Tensor::FromValues<double>({2}, {0.6, 0.9})));
  m.Set("object_theta_range_rad", Value::Of(Tensor::FromValues<double>({2}, {-0.2, 0.3})));
  m.Set("table_height_m", Value::Number(0.01));
  const WorkspacePrior p = PriorFromMetadata(m);
  EXPECT_EQ(p.object_x_min, 0.6);
  EXPECT_EQ(p.object_x_max, 0.9);
  EXPECT_EQ(p.object_theta_max, 0.3);
  EXPECT_EQ(p.object_y_min, -0.08);  // default kept
  EXPECT_EQ(p.table_z, 0.01);
}

}  // namespace
}  // namespace liftgym::agents
