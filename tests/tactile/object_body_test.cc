// The tactile objects as Bullet rigid bodies, against closed-form mechanics: mass, CoM and
// inertia (two-body reduced-mass form, worked out here independently of the description code),
// the table's normal force on a resting object (m g), and static equilibrium on a narrow
// support (an object stays iff its CoM is above the support, leaning by the spring tilt of its
// soft contacts, and otherwise tips toward the side of the CoM).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "liftgym/env/physics_world.h"
#include "tactile/object_body.h"
#include "tactile/object_description.h"

namespace liftgym::tactile {
namespace {

constexpr double kG = 9.81;
constexpr double kDt = 1.0 / 1000.0;

PhysicsSettings Settings() {
  PhysicsSettings s;
  s.time_step_s = kDt;
  s.gravity = kG;
  return s;
}

// A static box with its top face at top_z, centred on (x, 0) with the given x and y extents.
btRigidBody* AddStaticBox(PhysicsWorld& world, double x, double top_z, double size_x,
                          double size_y, double size_z) {
  auto shape = std::make_unique<btBoxShape>(ToBt(size_x / 2, size_y / 2, size_z / 2));
  shape->setMargin(0.001f);
  btTransform pose;
  pose.setIdentity();
  pose.setOrigin(ToBt(x, 0, top_z - size_z / 2));
  return world.AddRigidBody(std::move(shape), 0.0, pose, 1.0);
}

// 0.3 kg shell 300 x 60 x 50 mm and a 0.1 kg cube of 10 mm off every axis: a full inertia tensor.
ObjectDescription OffAxisObject() {
  ObjectDescription d;
  d.name = "off_axis";
  d.size = {0.3, 0.06, 0.05};
  d.shell_mass = 0.3;
  d.inserts.push_back({"w", {0.1, 0.01, 0.02}, {0.01, 0.01, 0.01}, 0.1, ""});
  d.friction = 0.6;
  d.contact_stiffness = 2e4;
  d.contact_damping = 50;
  return d;
}

// The same object worked out by hand: CoM = m2 / (m1 + m2) of the way to the insert; about it,
// each box's own (m/12)(b^2 + c^2) terms plus mu (|D|^2 I - D D^T), mu = m1 m2 / (m1 + m2),
// D = the insert's centre relative to the shell's.
const Eigen::Vector3d kHandCom = Eigen::Vector3d(0.1, 0.01, 0.02) * (0.1 / 0.4);
Eigen::Matrix3d HandInertia() {
  const Eigen::Vector3d shell_own =
      0.3 / 12 * Eigen::Vector3d(0.06 * 0.06 + 0.05 * 0.05, 0.3 * 0.3 + 0.05 * 0.05,
                                 0.3 * 0.3 + 0.06 * 0.06);
  const double cube_own = 0.1 / 12 * 2 * 0.01 * 0.01;
  const Eigen::Vector3d D(0.1, 0.01, 0.02);
  const double mu = 0.3 * 0.1 / 0.4;
  Eigen::Matrix3d inertia = shell_own.asDiagonal();
  inertia += cube_own * Eigen::Matrix3d::Identity();
  inertia += mu * (D.squaredNorm() * Eigen::Matrix3d::Identity() - D * D.transpose());
  return inertia;
}

btTransform SomePose() {
  btTransform pose;
  pose.setIdentity();
  pose.setRotation(btQuaternion(0.5f, 0.2f, -0.3f));  // yaw, pitch, roll (rad)
  pose.setOrigin(ToBt(0.3, -0.2, 0.5));
  return pose;
}

Eigen::Matrix3d ToEigen(const btMatrix3x3& m) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m[r][c];
  return e;
}
Eigen::Vector3d ToEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

TEST(ObjectBody, MassAndInertiaMatchTheClosedForm) {
  PhysicsWorld world(Settings());
  world.world().setGravity(btVector3(0, 0, 0));
  const btTransform pose = SomePose();
  const ObjectBody object = AddObjectBody(world, OffAxisObject(), pose);

  EXPECT_NEAR(object.body->getInvMass(), 1.0 / 0.4, 1e-5);
  // The principal moments are the eigenvalues of the hand tensor.
  const Eigen::Matrix3d hand = HandInertia();
  Eigen::Vector3d expected_moments = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(hand).eigenvalues();
  Eigen::Vector3d moments = ToEigen(object.body->getLocalInertia());
  std::sort(moments.begin(), moments.end());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(moments[i], expected_moments[i], 1e-6 * hand.trace()) << i;
  // In the world: I_world = R I_object R^T, R the object's orientation.
  const Eigen::Matrix3d r = ToEigen(pose.getBasis());
  const Eigen::Matrix3d expected_world = r * hand * r.transpose();
  const Eigen::Matrix3d world_inertia = ToEigen(object.body->getInvInertiaTensorWorld()).inverse();
  EXPECT_LT((world_inertia - expected_world).norm(), 1e-5 * hand.norm())
      << "bullet:\n" << world_inertia << "\nexpected:\n" << expected_world;
  // Unchanged after a step without forces: the body spins about nothing.
  world.Step();
  EXPECT_LT(object.body->getAngularVelocity().length(), 1e-6);
}

TEST(ObjectBody, BodyOriginIsTheCentreOfMass) {
  PhysicsWorld world(Settings());
  const btTransform pose = SomePose();
  const ObjectBody object = AddObjectBody(world, OffAxisObject(), pose);
  const Eigen::Matrix3d r = ToEigen(pose.getBasis());
  const Eigen::Vector3d expected = ToEigen(pose.getOrigin()) + r * kHandCom;
  EXPECT_LT((ToEigen(object.CentreOfMassWorld()) - expected).norm(), 1e-6);
  EXPECT_LT((ToEigen(object.body->getCenterOfMassPosition()) - expected).norm(), 1e-6);
  // Frames: the object pose comes back, the CoM reads as the hand CoM in the object frame.
  EXPECT_LT((object.ObjectPose().getOrigin() - pose.getOrigin()).length(), 1e-6);
  EXPECT_LT((ToEigen(object.ObjectPose().getBasis()) - r).norm(), 1e-6);
  EXPECT_LT((ToEigen(object.WorldToObject(object.CentreOfMassWorld())) - kHandCom).norm(), 1e-6);
  const btVector3 corner = ToBt(0.15, 0.03, -0.025);
  EXPECT_LT((object.ObjectToWorld(corner) - pose * corner).length(), 1e-6);
  EXPECT_LT((object.WorldToObject(object.ObjectToWorld(corner)) - corner).length(), 1e-6);
}

TEST(ObjectBody, DiagonalInertiaKeepsTheObjectAxes) {
  PhysicsWorld world(Settings());
  const ObjectDescription d = LoadBuiltinObject("object01");
  const ObjectBody object = AddObjectBody(world, d, PoseOnSurface(d, 0.0, 0.0, 0.0));
  EXPECT_EQ(object.object_from_body.getBasis(), btMatrix3x3::getIdentity());
  // Body x along the bar: the smallest moment (a bar spins most easily about its length).
  const btVector3 moments = object.body->getLocalInertia();
  EXPECT_LT(moments.x(), moments.y());
  EXPECT_LT(moments.x(), moments.z());
}

TEST(ObjectBody, CollisionGeometryIsTheOuterBoxOnly) {
  PhysicsWorld world(Settings());
  const btTransform pose = SomePose();
  const ObjectDescription d = OffAxisObject();
  const ObjectBody object = AddObjectBody(world, d, pose);
  const auto* compound = dynamic_cast<const btCompoundShape*>(object.body->getCollisionShape());
  ASSERT_NE(compound, nullptr);
  ASSERT_EQ(compound->getNumChildShapes(), 1);  // no insert geometry
  const auto* box = dynamic_cast<const btBoxShape*>(compound->getChildShape(0));
  ASSERT_NE(box, nullptr);
  const btVector3 half = box->getHalfExtentsWithMargin();
  EXPECT_NEAR(half.x(), 0.15, 1e-6);
  EXPECT_NEAR(half.y(), 0.03, 1e-6);
  EXPECT_NEAR(half.z(), 0.025, 1e-6);
  // The box sits on the geometric centre: body pose times child offset is the object pose.
  const btTransform box_in_world = object.body->getWorldTransform() * compound->getChildTransform(0);
  EXPECT_LT((box_in_world.getOrigin() - pose.getOrigin()).length(), 1e-6);
  EXPECT_LT((ToEigen(box_in_world.getBasis()) - ToEigen(pose.getBasis())).norm(), 1e-6);
  // Surface and contact parameters.
  EXPECT_FLOAT_EQ(object.body->getFriction(), 0.6f);
  EXPECT_FLOAT_EQ(object.body->getContactStiffness(), 2e4f);
  EXPECT_FLOAT_EQ(object.body->getContactDamping(), 50.0f);
  EXPECT_TRUE(object.body->getCollisionFlags() & btCollisionObject::CF_HAS_CONTACT_STIFFNESS_DAMPING);
}

TEST(ObjectBody, TeleportPlacesTheObjectFrameAtRest) {
  PhysicsWorld world(Settings());
  const ObjectDescription d = LoadBuiltinObject("tableII_c");
  const ObjectBody object = AddObjectBody(world, d, PoseOnSurface(d, 0.5, 0, 0));
  for (int i = 0; i < 50; ++i) world.Step();  // falling
  const btTransform target = SomePose();
  object.Teleport(target);
  EXPECT_LT((object.ObjectPose().getOrigin() - target.getOrigin()).length(), 1e-6);
  EXPECT_EQ(object.body->getLinearVelocity(), btVector3(0, 0, 0));
}

TEST(ObjectBody, RefusesAnInvalidDescription) {
  PhysicsWorld world(Settings());
  ObjectDescription d = OffAxisObject();
  d.friction = -1;
  EXPECT_THROW(AddObjectBody(world, d, SomePose()), Error);
}

// --- the table carries the weight ------------------------------------------------------------

TEST(ObjectBody, RestingObjectIsCarriedByTheTableWithMG) {
  // Soft (S -) and very hard (S ++) contacts, CoM near and far from the centre.
  for (const char* name : {"object01", "object05", "object07", "object08", "object11", "tableII_c"}) {
    const ObjectDescription d = LoadBuiltinObject(name);
    PhysicsWorld world(Settings());
    const btRigidBody* table = AddStaticBox(world, 0, 0, 1.0, 1.0, 0.05);
    const ObjectBody object = AddObjectBody(world, d, PoseOnSurface(d, 0.0005, 0.05, -0.02, 0.4));
    for (int i = 0; i < 1000; ++i) world.Step();  // drop 0.5 mm and settle
    btVector3 sum(0, 0, 0);
    constexpr int kSamples = 200;
    for (int i = 0; i < kSamples; ++i) {
      world.Step();
      sum += world.ContactForce(object.body, table);
    }
    const btVector3 force = sum / kSamples;
    const double weight = d.TotalMass() * kG;
    EXPECT_NEAR(force.z(), weight, 0.02 * weight) << name;
    EXPECT_NEAR(force.x(), 0.0, 0.01 * weight) << name;
    EXPECT_NEAR(force.y(), 0.0, 0.01 * weight) << name;
    // At rest, level, on its bottom face.
    EXPECT_LT(object.body->getLinearVelocity().length(), 1e-3) << name;
    const btVector3 up = object.ObjectPose().getBasis().getColumn(2);
    EXPECT_GT(up.z(), std::cos(0.5 * std::numbers::pi / 180)) << name;
    EXPECT_NEAR(object.ObjectPose().getOrigin().z(), d.size.z() / 2, 0.002) << name;
  }
}

// --- static equilibrium on a narrow support ------------------------------------------------

struct TipResult {
  double final_tilt_deg = 0;  // signed: > 0 when the +x end went down
  double peak_tilt_deg = 0;   // the largest |tilt| seen, with its sign
  bool tipped = false;        // |tilt| passed kTippedDeg
};
constexpr double kTippedDeg = 10.0;

// The object lies level with its centre at x = 0 on a static support of the given width (along
// x) centred at support_x; nothing else is below it. Runs until it tips or time runs out.
TipResult Balance(const ObjectDescription& d, double support_x, double support_width,
                  double seconds = 2.0) {
  PhysicsWorld world(Settings());
  AddStaticBox(world, support_x, 0, support_width, 0.2, 0.05);
  const ObjectBody object = AddObjectBody(world, d, PoseOnSurface(d, 0.0002, 0, 0));
  TipResult result;
  const int steps = static_cast<int>(seconds / kDt);
  for (int i = 0; i < steps; ++i) {
    world.Step();
    const btVector3 along = object.ObjectPose().getBasis().getColumn(0);
    const double tilt = std::asin(std::clamp(-static_cast<double>(along.z()), -1.0, 1.0)) * 180 /
                        std::numbers::pi;
    result.final_tilt_deg = tilt;
    if (std::abs(tilt) > std::abs(result.peak_tilt_deg)) result.peak_tilt_deg = tilt;
    if (std::abs(tilt) > kTippedDeg) {
      result.tipped = true;
      break;
    }
  }
  return result;
}

// Static tilt of a bar resting on soft contacts: the support's top face touches the bar along
// its two edges, x = +-w/2 from the support centre, two contact points of stiffness k each.
// With the CoM a horizontally from the support centre and h above the contact plane, moments
// about the support centre balance when k w^2 theta = m g (a + h theta):
//   theta = m g a / (k w^2 - m g h).
double SpringTiltDeg(const ObjectDescription& d, double a, double w) {
  const double weight = d.TotalMass() * kG, h = d.size.z() / 2;
  return weight * a / (d.contact_stiffness * w * w - weight * h) * 180 / std::numbers::pi;
}

// tableII_c has its CoM 72.9 mm on +x (stiffness +), object08 76.9 mm on -x (stiffness -; see
// CATALOGUE.md); the tests read the CoM from the description.
const char* const kOffCentreObjects[] = {"tableII_c", "object08"};

TEST(ObjectBody, StaysOnANarrowSupportUnderItsCentreOfMass) {
  for (const char* name : kOffCentreObjects) {
    const ObjectDescription d = LoadBuiltinObject(name);
    const TipResult r = Balance(d, d.CentreOfMass().x(), 0.010);
    EXPECT_FALSE(r.tipped) << name;
    EXPECT_LT(std::abs(r.peak_tilt_deg), 0.5) << name;
    EXPECT_LT(std::abs(r.final_tilt_deg), 0.05) << name;
  }
}

TEST(ObjectBody, TipsTowardTheCentreOfMassFromASupportUnderTheGeometricCentre) {
  for (const char* name : kOffCentreObjects) {
    const ObjectDescription d = LoadBuiltinObject(name);
    const TipResult r = Balance(d, 0.0, 0.010);
    EXPECT_TRUE(r.tipped) << name;
    EXPECT_EQ(r.peak_tilt_deg > 0, d.CentreOfMass().x() > 0) << name << " tilt " << r.peak_tilt_deg;
  }
}

// The boundary of static equilibrium, with the support placed BETWEEN the geometric centre and
// the CoM: a CoM 4 mm inside the support's edge stays (leaning by the spring tilt of its soft
// contacts), 4 mm beyond it tips toward the CoM side, away from the geometric centre.
TEST(ObjectBody, EquilibriumHoldsExactlyWhileTheCentreOfMassIsAboveTheSupport) {
  constexpr double kWidth = 0.020, kMargin = 0.004;
  for (const char* name : kOffCentreObjects) {
    const ObjectDescription d = LoadBuiltinObject(name);
    const double com = d.CentreOfMass().x();
    const double side = com > 0 ? 1.0 : -1.0;
    const TipResult inside = Balance(d, com - side * (kWidth / 2 - kMargin), kWidth);
    EXPECT_FALSE(inside.tipped) << name << " tilt " << inside.peak_tilt_deg;
    // It leans toward the CoM side by the closed-form spring tilt (this also checks that the
    // contact stiffness acts per contact point in N/m, as object_description.h says).
    const double expected = SpringTiltDeg(d, side * (kWidth / 2 - kMargin), kWidth);
    EXPECT_NEAR(inside.final_tilt_deg, expected, 0.05 * std::abs(expected)) << name;
    const TipResult beyond = Balance(d, com - side * (kWidth / 2 + kMargin), kWidth);
    EXPECT_TRUE(beyond.tipped) << name << " tilt " << beyond.peak_tilt_deg;
    EXPECT_EQ(beyond.peak_tilt_deg > 0, side > 0) << name << " tilt " << beyond.peak_tilt_deg;
  }
}

}  // namespace
}  // namespace liftgym::tactile
