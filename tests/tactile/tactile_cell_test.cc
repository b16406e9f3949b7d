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

namespace liftgym::tactile {
namespace {

TEST(TactileCellStatics, LinearSlipThresholdIsCoulomb) {
  // Lifting at the CoM, finger A pressing with N and B, C with N / 2 each: friction holds the
  // bar only when 2 mu N >= m g (paper Sec. III-B-1). The simulated threshold must lie within
  // 10% of N* = m g / (2 mu): the bar stays down at 0.9 N* and rises at 1.1 N*.
  for (double mass : {0.2, 0.3, 0.5}) {
    for (double mu : {0.5, 0.8}) {
      const Bar bar{.mass = mass, .friction = mu};
      const double threshold = mass * kG / (2 * mu);
      const LiftOutcome weak = LiftBar(bar, 0.0, 0.9 * threshold);
      const LiftOutcome strong = LiftBar(bar, 0.0, 1.1 * threshold);
      SCOPED_TRACE("m = " + std::to_string(mass) + " kg, mu = " + std::to_string(mu));
      ASSERT_TRUE(weak.result.contact && strong.result.contact);
      EXPECT_FALSE(weak.result.reached_height) << "rose " << weak.result.object_rise << " held N " << weak.result.normal_force[0] << " " << weak.result.normal_force[1] << " " << weak.result.normal_force[2] << " requested " << 0.9 * threshold;
      EXPECT_TRUE(strong.result.reached_height) << "rose " << strong.result.object_rise;
    }
  }
}

TEST(TactileCellStatics, RhoBcIsHighAtTheComAndFallsAway) {
  // Fig. 3: the lifting forces of B and C rise together (rho_BC near 1) while both carry load,
  // and part ways once the CoM is beyond B or C (|r| > d / 2 ~ 18 mm).
  const Bar bar{.mass = 0.3, .friction = 0.8};
  const LiftOutcome at_com = LiftBar(bar, 0.0, 4.0);
  // 60 mm off, B must carry (m g / 2 + m g r / d) / 2 = 3.2 N alone: grip harder (mu N_B > 3.2).
  const LiftOutcome away = LiftBar(bar, 0.06, 12.0);
  ASSERT_TRUE(at_com.result.reached_height && away.result.reached_height);
  EXPECT_GE(at_com.rho_bc, 0.9);
  EXPECT_LT(away.rho_bc, 0.9);
}

TEST(TactileCellStatics, LiftIsDeterministic) {
  const Bar bar{.mass = 0.3, .friction = 0.8, .com_offset = 0.01};
  const LiftOutcome a = LiftBar(bar, 0.0, 4.0), b = LiftBar(bar, 0.0, 4.0);
  ASSERT_EQ(a.result.lift_samples.size(), b.result.lift_samples.size());
  for (std::size_t i = 0; i < a.result.lift_samples.size(); ++i) {
    for (std::size_t k = 0; k < 3; ++k) {
      ASSERT_EQ(a.result.lift_samples[i].on_object_world[k], b.result.lift_samples[i].on_object_world[k]);
    }
  }
}

}  // namespace
}  // namespace liftgym::tactile
