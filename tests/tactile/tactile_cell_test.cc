// The simulated tactile cell against closed-form mechanics: the arm's Bullet model against the DH
// kinematics, and three-point pinch lifts against the statics of Sec. III of the paper.
#include <gtest/gtest.h>

#include <cmath>

#include "liftgym/env/rng.h"
#include "tactile/primitives.h"
#include "tactile/tactile_cell.h"

namespace liftgym::tactile {
namespace {

constexpr double kG = 9.81;

TEST(TactileCell, BulletLinkFramesMatchDhForwardKinematics) {
  TactileCell cell;
  Rng rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    JointVector q;
    for (int i = 0; i < 6; ++i) q[i] = rng.Uniform(-3.0, 3.0);
    cell.SetArmJointsNow(q);
    const ForwardKinematicsResult fk = cell.kinematics().ForwardKinematics(q);
    // Bullet link k pivots at the origin of DH frame k; the palm sits on the flange.
    for (int k = 1; k < 6; ++k) {
      const auto expected = fk.link_frames[static_cast<std::size_t>(k - 1)].translation();
      EXPECT_LT((cell.LinkPose(k).translation() - expected).norm(), 1e-5) << "link " << k;
    }
    EXPECT_LT((cell.PalmPose().translation() - fk.flange.translation()).norm(), 1e-5);
    EXPECT_LT((cell.PalmPose().linear() - fk.flange.linear()).norm(), 1e-5);
  }
}

TEST(TactileCell, ArmHoldsItsPoseUnderGravity) {
  TactileCell cell;
  JointVector q;
  q << 0.3, -1.2, 1.4, -1.8, -1.57, 0.4;
  cell.SetArmJointsNow(q);
  for (int i = 0; i < 1000; ++i) cell.Step();
  EXPECT_LT((cell.ArmJointPositions() - q).cwiseAbs().maxCoeff(), 2e-3);
}

// A bar like the paper's object 1 (400 x 38 x 60 mm) whose centre of mass sits com_offset
// along its main axis (world x) from its geometric centre.
struct Bar {
  double mass = 0.3, friction = 0.8, com_offset = 0.0;
  double length = 0.4, width = 0.038, height = 0.06;
};

struct LiftOutcome {
  LiftResult result;
  double d = 0;  // half the B-C distance along the axis, measured on the sensors
  double mean_lift[3] = {};  // mean lifting force per finger during the hold (N)
  double rho_bc = 0;
};

double Pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const auto n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i] / n;
    mb += b[i] / n;
  }
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

// Lifts the bar at `lift_at` (m along the axis from its geometric centre).
LiftOutcome LiftBar(const Bar& bar, double lift_at, double grasp_force) {
  TactileCell cell;
  const double x0 = 0.75;
  auto compound = std::make_unique<btCompoundShape>();
  btTransform child;
  child.setIdentity();
  child.setOrigin(ToBt(-bar.com_offset, 0, 0));  // body origin = centre of mass
  compound->addChildShape(child, cell.world().AdoptShape(std::make_unique<btBoxShape>(
                                     ToBt(bar.length / 2, bar.width / 2, bar.height / 2))));
  btTransform pose;
  pose.setIdentity();
  pose.setOrigin(ToBt(x0 + bar.com_offset, 0, bar.height / 2));
  btRigidBody* object = cell.world().AddRigidBody(std::move(compound), bar.mass, pose, bar.friction);

  JointVector home;
  home << 0, -1.2, 1.6, -1.97, -1.57, 0;
  const auto start = cell.kinematics().SolveIkClosestToSeed(
      Primitives::PalmDown(Eigen::Vector2d(x0, 0), 0.0, 0.3), home);
  EXPECT_TRUE(start.ok());
  cell.SetArmJointsNow(*start.q);
  Primitives primitives(cell);
  primitives.set_truth_object(object);
  LiftRequest req;
  req.grasp_xy = Eigen::Vector2d(x0 + lift_at, 0);
  req.axis_theta = 0;
  req.grasp_height = bar.height / 2;
  req.half_width = bar.width / 2;
  req.grasp_force = grasp_force;
  LiftOutcome out;
  // B and C positions while grasped, for d.
  primitives.set_step_observer([&] {
    if (out.d == 0 && cell.DomeForceSensor(Finger::kB).z() > 0.1) {
      out.d = 0.5 * std::abs(cell.SensorFrame(Finger::kB).translation().x() -
                             cell.SensorFrame(Finger::kC).translation().x());
    }
  });
  out.result = primitives.Lift(req);
  const auto& s = out.result.lift_samples;
  const int hold = 400;
  std::vector<double> fb, fc;
  for (std::size_t i = 0; i < s.size(); ++i) {
    fb.push_back(s[i].on_object_world[1].z());
    fc.push_back(s[i].on_object_world[2].z());
    if (i + hold >= s.size()) {
      for (int k = 0; k < 3; ++k) out.mean_lift[k] += s[i].on_object_world[static_cast<std::size_t>(k)].z() / hold;
    }
  }
  out.rho_bc = Pearson(fb, fc);
  return out;
}

TEST(TactileCellStatics, ThreePointPinchLiftSharesTheWeightAsTheStaticsSay) {
  // Lifting at offset r from the CoM with B and C at -d and +d: f_B + f_C = m g / 2 and
  // f_C - f_B = m g r / d (shared/reference/paper-results.md), within 10% of m g / 4.
  for (double r : {0.0, 0.010, -0.012}) {
    const Bar bar{.mass = 0.3, .friction = 0.8, .com_offset = r};
    const LiftOutcome out = LiftBar(bar, 0.0, 4.0);
    ASSERT_TRUE(out.result.contact) << out.result.failure;
    ASSERT_TRUE(out.result.reached_height) << "rose " << out.result.object_rise;
    const double mg = bar.mass * kG, tol = 0.1 * mg / 4;
    ASSERT_NEAR(out.d, 0.036, 0.002);
    const double fb = out.mean_lift[1], fc = out.mean_lift[2];
    // Which finger is C: B sits at +y in the palm, which the palm turns to world +x.
    EXPECT_NEAR(fb + fc, mg / 2, tol) << "r = " << r;
    EXPECT_NEAR(fb - fc, mg * r / out.d, tol) << "r = " << r;
    EXPECT_NEAR(out.mean_lift[0], mg / 2, 2 * tol) << "r = " << r;
    if (r != 0.0) {
      EXPECT_EQ(fb > fc, r > 0) << "the contact nearer the CoM senses more";
    }
  }
}

}  // namespace
}  // namespace liftgym::tactile
