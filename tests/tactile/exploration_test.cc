// Exploration by touch (Sec. III-A of the paper) on the simulated cell, against the true
// geometry of a placed object 1 (400 x 38 x 60 mm): contact points on the true face plane,
// separate points on the true edges, no contact where there is nothing to touch. The truth is
// the object's description (its size) and its Bullet pose, never what the exploration code
// computes. Each measurement prints its error (mm).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "tactile/exploration.h"
#include "tactile/object_body.h"
#include "tactile/object_description.h"
#include "tactile/primitives.h"
#include "tactile/tactile_cell.h"

namespace liftgym::tactile {
namespace {

constexpr double kMm = 1e-3;
constexpr double kBound = 1.0 * kMm;  // the task's accuracy bound for contact and separate points
// The touches must not shove the object: far below the accuracy bound. Measured: < 0.01 mm for
// the probes; the slide toward the bar's end turns it by 0.05 mm (solver at 50 iterations) to
// 0.15 mm (at 20).
constexpr double kDriftBound = 0.3 * kMm;

Eigen::Vector3d Eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

// The true geometry of the cuboid now, from its description and its Bullet pose.
struct TrueBox {
  Eigen::Vector3d centre;
  Eigen::Matrix3d axes;  // columns: object x (length), y (width), z (height) in the world
  Eigen::Vector3d half;

  static TrueBox Of(const ObjectBody& object) {
    const btTransform pose = object.ObjectPose();
    TrueBox box;
    box.centre = Eig(pose.getOrigin());
    for (int c = 0; c < 3; ++c) box.axes.col(c) = Eig(pose.getBasis().getColumn(c));
    box.half = object.description.size / 2;
    return box;
  }
  // The long side face whose outward normal is closest to world +x (the probed face).
  int PlusXWidthSign() const { return axes.col(1).x() > 0 ? 1 : -1; }
  Eigen::Vector3d FaceNormal() const { return PlusXWidthSign() * axes.col(1); }
  double DistanceToFace(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d on_face = centre + PlusXWidthSign() * half.y() * axes.col(1);
    return (p - on_face).dot(FaceNormal());
  }
  // A point of the vertical edge between the probed face and the end face toward world +y.
  Eigen::Vector3d PlusYEdgePoint() const {
    const int end = axes.col(0).y() > 0 ? 1 : -1;
    return centre + PlusXWidthSign() * half.y() * axes.col(1) + end * half.x() * axes.col(0);
  }
  double TopHeight() const { return centre.z() + half.z(); }
};

double HorizontalDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::hypot(a.x() - b.x(), a.y() - b.y());
}

constexpr double kObjectX = 0.7;
// Starting plane: 25 mm outside the nominal face (x = 0.719), enough for the angled placement.
constexpr double kStartX = kObjectX + 0.019 + 0.025;
const Eigen::Vector3d kProbeDirection = -Eigen::Vector3d::UnitX();

// Object 1 on the table, centre at (kObjectX, 0), main axis `axis_from_y` rad from world y; the
// arm in exploratory mode with finger A's vertex at `first_start`, dome facing -x.
struct Scene {
  TactileCell cell;
  Primitives primitives{cell};
  ObjectBody object;
  TrueBox placed;  // after settling on the table

  Scene(double axis_from_y, const Eigen::Vector3d& first_start) {
    const ObjectDescription description = LoadBuiltinObject("object01");
    object = AddObjectBody(cell.world(), description,
                           PoseOnSurface(description, 0.0, kObjectX, 0.0,
                                         std::numbers::pi / 2 + axis_from_y));
    JointVector home;
    home << 0, -1.2, 1.6, -1.97, -1.57, 0;
    // Arm high above the start while the fingers curl and the object settles on the table,
    // then teleported so that the vertex is at the start.
    const auto above = cell.kinematics().SolveIkClosestToSeed(
        Primitives::PalmDown(first_start.head<2>(), -std::numbers::pi / 2, 0.3), home);
    EXPECT_TRUE(above.ok());
    cell.SetArmJointsNow(*above.q);
    const Eigen::Isometry3d palm_from_sensor = SettleExploratoryFinger(cell, primitives, 0.5);
    primitives.Wait(0.3);
    const auto at_start = cell.kinematics().SolveIkClosestToSeed(
        PalmPoseForVertex(palm_from_sensor, first_start, kProbeDirection), *above.q);
    EXPECT_TRUE(at_start.ok());
    cell.SetArmJointsNow(*at_start.q);
    primitives.Wait(0.05);
    placed = TrueBox::Of(object);
  }

  ProbeResult ProbeFrom(const Eigen::Vector3d& start) {
    ProbeRequest request;
    request.start = start;
    request.direction = kProbeDirection;
    request.max_travel = 0.06;
    return Probe(cell, primitives, request);
  }
  // Back along the probe line, to where it started (the paper retreats to P_S).
  void RetreatTo(const Eigen::Vector3d& start) {
    ASSERT_TRUE(MoveVertexTo(cell, primitives, start, kProbeDirection, 0.1));
  }
  // How far the object has moved since it settled (it should not: the touches are light).
  double ObjectDrift() const {
    const TrueBox now = TrueBox::Of(object);
    return (now.centre - placed.centre).norm() +
           0.2 * (now.axes - placed.axes).norm();  // 0.2 m: the bar's half length
  }
};

class ExplorationOnPlacedObject : public ::testing::TestWithParam<double> {};

TEST_P(ExplorationOnPlacedObject, ContactPointsLieOnTheTrueFace) {
  const double axis_from_y = GetParam();
  Scene scene(axis_from_y, Eigen::Vector3d(kStartX, -0.06, 0.02));
  for (double height : {0.02, 0.04}) {
    for (double y : {-0.06, 0.08}) {
      const Eigen::Vector3d start(kStartX, y, height);
      const ProbeResult probe = scene.ProbeFrom(start);
      ASSERT_TRUE(probe.reachable) << probe.failure;
      ASSERT_TRUE(probe.contact) << "y " << y << " height " << height;
      const TrueBox truth = TrueBox::Of(scene.object);
      const double error = truth.DistanceToFace(probe.contact_point);
      std::printf("axis %+.3f rad, y %+.3f, z %.3f: contact point %+.4f mm from the true face "
                  "(raw vertex %+.4f mm, first force %.2f N)\n",
                  axis_from_y, y, height, error / kMm,
                  truth.DistanceToFace(probe.contact_vertex) / kMm,
                  probe.samples.back().force.norm());
      EXPECT_LT(std::abs(error), kBound) << "y " << y << " height " << height;
      EXPECT_NEAR(probe.contact_point.z(), height, 0.1 * kMm) << "the probe moves horizontally";
      scene.RetreatTo(start);
    }
  }
  std::printf("axis %+.3f rad: object moved %.4f mm\n", axis_from_y, scene.ObjectDrift() / kMm);
  EXPECT_LT(scene.ObjectDrift(), kDriftBound);
}

TEST_P(ExplorationOnPlacedObject, SlidesSeparateAtTheTrueEdgesAndGiveTheCorner) {
  const double axis_from_y = GetParam();
  const Eigen::Vector3d first(kStartX, 0.05, 0.02), second(kStartX, 0.1, 0.02);
  Scene scene(axis_from_y, first);

  // Two contact points on the face: the face plane, which also gives the slide direction.
  const ProbeResult p1 = scene.ProbeFrom(first);
  ASSERT_TRUE(p1.contact);
  scene.RetreatTo(first);
  const ProbeResult p2 = scene.ProbeFrom(second);
  ASSERT_TRUE(p2.contact);
  const auto face = FaceFromContacts(p1.contact_point, p2.contact_point, kProbeDirection);
  ASSERT_TRUE(face.has_value());
  {
    const TrueBox truth = TrueBox::Of(scene.object);
    const double angle = std::acos(std::clamp(face->normal.dot(truth.FaceNormal()), -1.0, 1.0));
    std::printf("axis %+.3f rad: face normal %.4f deg from the true one\n", axis_from_y,
                angle * 180 / std::numbers::pi);
    EXPECT_LT(angle, 0.2 * std::numbers::pi / 180);  // 0.05 mm over the 50 mm between the points
    EXPECT_LT(std::abs(truth.DistanceToFace(face->point)), kBound);
  }

  // Horizontally along the face toward the +y end, from the second contact.
  SlideRequest along;
  along.direction = face->Along().y() > 0 ? face->Along() : Eigen::Vector3d(-face->Along());
  along.press_direction = -face->normal;
  along.max_travel = 0.15;  // the end is about 100 mm away
  const SlideResult horizontal = Slide(scene.cell, scene.primitives, along);
  ASSERT_TRUE(horizontal.started) << horizontal.failure;
  ASSERT_TRUE(horizontal.separated) << horizontal.failure;
  {
    const TrueBox truth = TrueBox::Of(scene.object);
    const double error = HorizontalDistance(horizontal.separate_point, truth.PlusYEdgePoint());
    const double signed_along =
        (horizontal.separate_point - truth.PlusYEdgePoint()).dot(along.direction);
    std::printf("axis %+.3f rad: separate point %.3f mm from the true vertical edge (%+.3f mm "
                "along the slide)\n",
                axis_from_y, error / kMm, signed_along / kMm);
    EXPECT_LT(error, kBound);
  }
  const Edge vertical_edge = VerticalEdgeAt(*face, horizontal.separate_point);
  // Leave the face straight outward, then go back to the first start.
  ASSERT_TRUE(MoveVertexTo(scene.cell, scene.primitives,
                           scene.cell.SensorFrame(Finger::kA).translation() + 0.02 * face->normal,
                           kProbeDirection, 0.1));
  scene.RetreatTo(first);

  // Up the face from a contact at mid height.
  const Eigen::Vector3d mid(kStartX, 0.0, 0.03);
  scene.RetreatTo(mid);
  const ProbeResult p3 = scene.ProbeFrom(mid);
  ASSERT_TRUE(p3.contact);
  SlideRequest up;
  up.direction = Eigen::Vector3d::UnitZ();
  up.press_direction = -face->normal;
  up.max_travel = 0.06;
  const SlideResult vertical = Slide(scene.cell, scene.primitives, up);
  ASSERT_TRUE(vertical.separated) << vertical.failure;
  {
    const TrueBox truth = TrueBox::Of(scene.object);
    const double error = vertical.separate_point.z() - truth.TopHeight();
    std::printf("axis %+.3f rad: separate point %+.3f mm from the true top edge height\n",
                axis_from_y, error / kMm);
    EXPECT_LT(std::abs(error), kBound);
  }
  const Edge top_edge = HorizontalEdgeAt(*face, vertical.separate_point);

  // The face's top corner at the +y end, from the two edges.
  const Eigen::Vector3d corner = EdgeCorner(vertical_edge, top_edge);
  const TrueBox truth = TrueBox::Of(scene.object);
  Eigen::Vector3d true_corner = truth.PlusYEdgePoint();
  true_corner.z() = truth.TopHeight();
  std::printf("axis %+.3f rad: corner %.3f mm from the true vertex\n", axis_from_y,
              (corner - true_corner).norm() / kMm);
  EXPECT_LT(HorizontalDistance(corner, true_corner), kBound);
  EXPECT_LT(std::abs(corner.z() - true_corner.z()), kBound);
  std::printf("axis %+.3f rad: object moved %.4f mm\n", axis_from_y, scene.ObjectDrift() / kMm);
  EXPECT_LT(scene.ObjectDrift(), kDriftBound);
}

// Axis along world y, and turned by 3.4 degrees (the face then runs 6 mm off y over 100 mm).
INSTANTIATE_TEST_SUITE_P(AxisAngles, ExplorationOnPlacedObject, ::testing::Values(0.0, 0.06));

TEST(Exploration, ProbeWhereThereIsNoObjectEndsAtTheTargetPlane) {
  // Beyond the bar's end (y = 0.2, the finger is 16 mm wide) and above its top (z = 0.06).
  const Eigen::Vector3d beyond_end(kStartX, 0.26, 0.03), above_top(kStartX, 0.0, 0.085);
  Scene scene(0.0, beyond_end);
  for (const Eigen::Vector3d& start : {beyond_end, above_top}) {
    const ProbeResult probe = scene.ProbeFrom(start);
    ASSERT_TRUE(probe.reachable) << probe.failure;
    EXPECT_FALSE(probe.contact);
    EXPECT_NEAR(probe.travel, 0.06, 0.5 * kMm) << "moved to the target plane";
    double largest = 0;
    for (const auto& s : probe.samples) largest = std::max(largest, s.force.norm());
    EXPECT_LT(largest, 1e-6) << "touched nothing on the way";
    scene.RetreatTo(start);
  }
}

TEST(ExplorationGeometry, FaceFromTwoContactsFacesTheProbe) {
  // A face through (1, 0, 0) and (1 - 0.1 sin a, 0.1 cos a, 0.03): its normal is (cos a, sin a).
  const double a = 0.1;
  const Eigen::Vector3d p(1, 0, 0), q(1 - 0.1 * std::sin(a), 0.1 * std::cos(a), 0.03);
  for (const auto& [first, second] : {std::pair{p, q}, std::pair{q, p}}) {
    const auto face = FaceFromContacts(first, second, -Eigen::Vector3d::UnitX());
    ASSERT_TRUE(face.has_value());
    EXPECT_NEAR(face->normal.x(), std::cos(a), 1e-12);
    EXPECT_NEAR(face->normal.y(), std::sin(a), 1e-12);
    EXPECT_NEAR(face->normal.z(), 0, 1e-12);
    EXPECT_NEAR(face->Distance(p), 0, 1e-12);
    EXPECT_NEAR(face->Distance(q), 0, 1e-12);
    EXPECT_NEAR(face->Distance(p + 0.01 * face->normal), 0.01, 1e-12);
  }
  // Probing along +x sees the other side: the normal flips.
  EXPECT_LT(FaceFromContacts(p, q, Eigen::Vector3d::UnitX())->normal.x(), 0);
  // Points above each other do not define a vertical face.
  EXPECT_FALSE(FaceFromContacts(p, p + Eigen::Vector3d(0, 0.0005, 0.05), -Eigen::Vector3d::UnitX()));
}

TEST(ExplorationGeometry, EdgesOfAFaceMeetAtItsCorner) {
  VerticalFace face;
  face.point = Eigen::Vector3d(0.7, 0.0, 0.0);
  face.normal = Eigen::Vector3d(std::cos(0.2), std::sin(0.2), 0);
  // Separate points a little off the face (the dome presses in) at the end and at the top.
  const Eigen::Vector3d end_point = face.point + 0.15 * face.Along() +
                                    Eigen::Vector3d(0, 0, 0.02) - 0.0002 * face.normal;
  const Eigen::Vector3d top_point = face.point - 0.05 * face.Along() +
                                    Eigen::Vector3d(0, 0, 0.06) - 0.0002 * face.normal;
  const Edge vertical = VerticalEdgeAt(face, end_point);
  const Edge horizontal = HorizontalEdgeAt(face, top_point);
  EXPECT_NEAR(face.Distance(vertical.point), 0, 1e-12);
  EXPECT_NEAR(horizontal.direction.z(), 0, 1e-12);
  const Eigen::Vector3d corner = EdgeCorner(vertical, horizontal);
  const Eigen::Vector3d expected = face.point + 0.15 * face.Along() + Eigen::Vector3d(0, 0, 0.06);
  EXPECT_LT((corner - expected).norm(), 1e-12);
}

}  // namespace
}  // namespace liftgym::tactile
