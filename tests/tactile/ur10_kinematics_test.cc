// Tests for tactile/ur10_kinematics.h.
//
// Expected values come from hand derivations (written out below) and from the figures in
// /work/shared/reference/hardware.md, typed in here separately from the library's parameter
// table so that a typo on either side fails a test.

#include "tactile/ur10_kinematics.h"

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace liftgym::tactile {
namespace {

constexpr double kPi = std::numbers::pi;

// hardware.md, UR10 (CB3) standard DH, metres.
constexpr double kD1 = 0.1273;
constexpr double kA2 = -0.612;
constexpr double kA3 = -0.5723;
constexpr double kD4 = 0.163941;
constexpr double kD5 = 0.1157;
constexpr double kD6 = 0.0922;

JointVector Joints(double q1, double q2, double q3, double q4, double q5, double q6) {
  JointVector q;
  q << q1, q2, q3, q4, q5, q6;
  return q;
}

void ExpectVectorNear(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected,
                      double tolerance, const char* what) {
  EXPECT_LT((actual - expected).cwiseAbs().maxCoeff(), tolerance)
      << what << ": actual " << actual.transpose() << ", expected " << expected.transpose();
}

double PoseDistance(const Eigen::Isometry3d& x, const Eigen::Isometry3d& y) {
  return std::max((x.translation() - y.translation()).cwiseAbs().maxCoeff(),
                  (x.linear() - y.linear()).cwiseAbs().maxCoeff());
}

bool SameModulo2Pi(const JointVector& x, const JointVector& y, double tolerance) {
  for (int i = 0; i < 6; ++i) {
    if (std::abs(std::remainder(x(i) - y(i), 2 * kPi)) > tolerance) return false;
  }
  return true;
}

// Uniform sample inside the limits, shrunk by `margin` on every side.
JointVector RandomConfiguration(std::mt19937_64& rng, const Ur10Parameters& p,
                                double margin = 0.0) {
  JointVector q;
  for (int i = 0; i < 6; ++i) {
    std::uniform_real_distribution<double> dist(p.position_lower[i] + margin,
                                                p.position_upper[i] - margin);
    q(i) = dist(rng);
  }
  return q;
}

TEST(Ur10Parameters, MatchHardwareSheet) {
  const Ur10Parameters p;
  EXPECT_EQ(p.d[0], kD1);
  EXPECT_EQ(p.d[1], 0.0);
  EXPECT_EQ(p.d[2], 0.0);
  EXPECT_EQ(p.d[3], kD4);
  EXPECT_EQ(p.d[4], kD5);
  EXPECT_EQ(p.d[5], kD6);
  EXPECT_EQ(p.a[1], kA2);
  EXPECT_EQ(p.a[2], kA3);
  EXPECT_DOUBLE_EQ(p.alpha[0], kPi / 2);
  EXPECT_DOUBLE_EQ(p.alpha[3], kPi / 2);
  EXPECT_DOUBLE_EQ(p.alpha[4], -kPi / 2);
  // 120 deg/s = 2 pi / 3 rad/s, 180 deg/s = pi rad/s.
  EXPECT_DOUBLE_EQ(p.velocity_limit[0], 2 * kPi / 3);
  EXPECT_DOUBLE_EQ(p.velocity_limit[1], 2 * kPi / 3);
  for (int i = 2; i < 6; ++i) EXPECT_DOUBLE_EQ(p.velocity_limit[i], kPi);
  const std::array<double, 6> effort{330, 330, 150, 56, 56, 56};
  const std::array<double, 6> mass{7.1, 12.7, 4.27, 2.0, 2.0, 0.365};
  EXPECT_EQ(p.effort_limit, effort);
  EXPECT_EQ(p.link_mass, mass);
  EXPECT_EQ(p.base_mass, 4.0);
  EXPECT_DOUBLE_EQ(p.position_upper[0], 2 * kPi);
  EXPECT_DOUBLE_EQ(p.position_lower[0], -2 * kPi);
  EXPECT_DOUBLE_EQ(p.position_upper[2], kPi);  // ROS elbow limit.
  EXPECT_DOUBLE_EQ(p.position_lower[2], -kPi);
}

TEST(Ur10Parameters, RejectsNonUrStructureAndBadLimits) {
  Ur10Parameters twisted;
  twisted.alpha[1] = 0.1;
  EXPECT_THROW(Ur10Kinematics{twisted}, std::invalid_argument);
  Ur10Parameters offset_d2;
  offset_d2.d[1] = 0.05;
  EXPECT_THROW(Ur10Kinematics{offset_d2}, std::invalid_argument);
  Ur10Parameters inverted;
  inverted.position_lower[4] = 1.0;
  inverted.position_upper[4] = -1.0;
  EXPECT_THROW(Ur10Kinematics{inverted}, std::invalid_argument);
  Ur10Parameters ur5_like;  // Other UR arms share the structure and must be accepted.
  ur5_like.d = {0.089159, 0, 0, 0.10915, 0.09465, 0.0823};
  ur5_like.a = {0, -0.425, -0.39225, 0, 0, 0};
  EXPECT_NO_THROW(Ur10Kinematics{ur5_like});
}

// Hand derivation at q = 0, with A_i = Rz(0) Tz(d_i) Tx(a_i) Rx(alpha_i) = Tz(d_i) Tx(a_i) Rx(alpha_i)
// and Rx(pi/2) mapping (x, y, z) axes to columns (1,0,0), (0,0,1), (0,-1,0):
//   frame 1: R1 = Rx(pi/2),               origin (0, 0, d1)
//   frame 2: R2 = R1, origin + R1 (a2,0,0) = (a2, 0, d1)
//   frame 3: R3 = R1, origin + R1 (a3,0,0) = (a2+a3, 0, d1)
//   frame 4: origin + d4 * z3 = + d4 (0,-1,0) = (a2+a3, -d4, d1); R4 = Rx(pi/2) Rx(pi/2) = Rx(pi)
//   frame 5: origin + d5 * z4 = + d5 (0,0,-1) = (a2+a3, -d4, d1-d5); R5 = Rx(pi) Rx(-pi/2) = Rx(pi/2)
//   frame 6: origin + d6 * z5 = + d6 (0,-1,0) = (a2+a3, -(d4+d6), d1-d5); R6 = R5 = Rx(pi/2)
// Numbers: (-1.1843, -0.256141, 0.0116); flange x = (1,0,0), y = (0,0,1), z = (0,-1,0).
TEST(Ur10ForwardKinematics, ZeroConfigurationMatchesHandDerivation) {
  const Ur10Kinematics kinematics;
  const ForwardKinematicsResult fk = kinematics.ForwardKinematics(JointVector::Zero());
  constexpr double kTol = 1e-12;

  ExpectVectorNear(fk.flange.translation(), {-1.1843, -0.256141, 0.0116}, kTol, "flange");
  ExpectVectorNear(fk.flange.translation(), {kA2 + kA3, -(kD4 + kD6), kD1 - kD5}, kTol,
                   "flange symbolic");
  ExpectVectorNear(fk.flange.linear().col(0), {1, 0, 0}, kTol, "flange x");
  ExpectVectorNear(fk.flange.linear().col(1), {0, 0, 1}, kTol, "flange y");
  ExpectVectorNear(fk.flange.linear().col(2), {0, -1, 0}, kTol, "flange z");

  ExpectVectorNear(fk.link_frames[0].translation(), {0, 0, kD1}, kTol, "frame 1");
  ExpectVectorNear(fk.link_frames[1].translation(), {kA2, 0, kD1}, kTol, "frame 2");
  ExpectVectorNear(fk.link_frames[2].translation(), {kA2 + kA3, 0, kD1}, kTol, "frame 3");
  ExpectVectorNear(fk.link_frames[3].translation(), {kA2 + kA3, -kD4, kD1}, kTol, "frame 4");
  ExpectVectorNear(fk.link_frames[3].linear().col(2), {0, 0, -1}, kTol, "frame 4 z");
  ExpectVectorNear(fk.link_frames[4].translation(), {kA2 + kA3, -kD4, kD1 - kD5}, kTol,
                   "frame 5");
  EXPECT_LT(PoseDistance(fk.link_frames[5], fk.flange), kTol);
  EXPECT_LT(PoseDistance(fk.tool, fk.flange), kTol);  // No tool offset by default.
}

// q = (0, -pi/2, 0, -pi/2, 0, 0): the upper arm and forearm point straight up.
//   frame 1: R1 = Rx(pi/2), origin (0, 0, d1).
//   A2 = Rz(-pi/2) Tx(a2): origin R1 Rz(-pi/2) (a2,0,0) = R1 (0,-a2,0) = (0, 0, -a2) relative,
//        so frame 2 at (0, 0, d1 - a2); x2 = R1 Rz(-pi/2) x = R1 (0,-1,0) = (0,0,-1),
//        z2 = R1 z = (0,-1,0). (a2 < 0, so this is above the shoulder.)
//   frame 3: + a3 x2 -> (0, 0, d1 - a2 - a3); R3 = R2.
//   frame 4: + d4 z3 = + d4 (0,-1,0) -> (0, -d4, d1 - a2 - a3);
//            R4 = Rx(pi/2) Rz(-pi) Rx(pi/2), z4 = (0,0,1): the wrist-2 axis points up.
//   frame 5: + d5 z4 -> (0, -d4, d1 - a2 - a3 + d5); R5 = Rx(pi/2) Rz(pi), z5 = (0,-1,0).
//   frame 6: + d6 z5 -> (0, -(d4+d6), d1 - a2 - a3 + d5);
//            x6 = Rx(pi/2) (-1,0,0) = (-1,0,0), y6 = Rx(pi/2) (0,-1,0) = (0,0,-1), z6 = (0,-1,0).
// Numbers: z = 0.1273 + 0.612 + 0.5723 + 0.1157 = 1.4273, y = -0.256141.
TEST(Ur10ForwardKinematics, ArmStraightUpMatchesHandDerivation) {
  const Ur10Kinematics kinematics;
  const ForwardKinematicsResult fk =
      kinematics.ForwardKinematics(Joints(0, -kPi / 2, 0, -kPi / 2, 0, 0));
  constexpr double kTol = 1e-12;
  ExpectVectorNear(fk.flange.translation(), {0, -0.256141, 1.4273}, kTol, "flange");
  ExpectVectorNear(fk.flange.linear().col(0), {-1, 0, 0}, kTol, "flange x");
  ExpectVectorNear(fk.flange.linear().col(1), {0, 0, -1}, kTol, "flange y");
  ExpectVectorNear(fk.flange.linear().col(2), {0, -1, 0}, kTol, "flange z");
  ExpectVectorNear(fk.link_frames[1].translation(), {0, 0, kD1 - kA2}, kTol, "frame 2");
  ExpectVectorNear(fk.link_frames[2].translation(), {0, 0, kD1 - kA2 - kA3}, kTol, "frame 3");
  ExpectVectorNear(fk.link_frames[3].linear().col(2), {0, 0, 1}, kTol, "frame 4 z");
  ExpectVectorNear(fk.link_frames[4].translation(), {0, -kD4, kD1 - kA2 - kA3 + kD5}, kTol,
                   "frame 5");
}

TEST(Ur10ForwardKinematics, ToolOffsetIsAppliedInFlangeFrame) {
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  tool.translation() = Eigen::Vector3d(0.0, 0.0, 0.1);
  const Ur10Kinematics kinematics(Ur10Parameters{}, tool);
  // At q = 0 the flange z axis is (0,-1,0), so 0.1 m along it lowers y by 0.1.
  ExpectVectorNear(kinematics.ToolPose(JointVector::Zero()).translation(),
                   {-1.1843, -0.356141, 0.0116}, 1e-12, "tool");
  ExpectVectorNear(kinematics.FlangePose(JointVector::Zero()).translation(),
                   {-1.1843, -0.256141, 0.0116}, 1e-12, "flange");
}

// Independent structural facts: joint 1 turns everything about the base z axis, and joint 6
// turns the flange about its own z axis.
TEST(Ur10ForwardKinematics, FirstAndLastJointRotateAboutTheirAxes) {
  const Ur10Kinematics kinematics;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = RandomConfiguration(rng, kinematics.parameters(), 0.5);
    const double delta = angle(rng);
    JointVector q_base_turned = q, q_flange_turned = q;
    q_base_turned(0) += delta;
    q_flange_turned(5) += delta;
    const Eigen::Isometry3d pose = kinematics.FlangePose(q);
    const Eigen::Isometry3d about_base_z =
        Eigen::Isometry3d(Eigen::AngleAxisd(delta, Eigen::Vector3d::UnitZ())) * pose;
    const Eigen::Isometry3d about_flange_z =
        pose * Eigen::Isometry3d(Eigen::AngleAxisd(delta, Eigen::Vector3d::UnitZ()));
    EXPECT_LT(PoseDistance(kinematics.FlangePose(q_base_turned), about_base_z), 1e-12);
    EXPECT_LT(PoseDistance(kinematics.FlangePose(q_flange_turned), about_flange_z), 1e-12);
  }
}

// At q = 0 the joint axes are z0 = (0,0,1), z1 = z2 = z3 = (0,-1,0), z4 = (0,0,-1),
// z5 = (0,-1,0) (see the zero-configuration derivation); joint 1's column is
// z0 x p = (0,0,1) x (-1.1843, -0.256141, 0.0116) = (0.256141, -1.1843, 0).
TEST(Ur10Jacobian, ZeroConfigurationColumnsMatchHandDerivation) {
  const Ur10Kinematics kinematics;
  const Jacobian6 j = kinematics.GeometricJacobian(JointVector::Zero());
  constexpr double kTol = 1e-12;
  ExpectVectorNear(j.block<3, 1>(3, 0), {0, 0, 1}, kTol, "axis 1");
  for (int i : {1, 2, 3, 5}) ExpectVectorNear(j.block<3, 1>(3, i), {0, -1, 0}, kTol, "axis");
  ExpectVectorNear(j.block<3, 1>(3, 4), {0, 0, -1}, kTol, "axis 5");
  ExpectVectorNear(j.block<3, 1>(0, 0), {0.256141, -1.1843, 0}, kTol, "linear 1");
  // Joint 6 axis passes through the flange: no linear velocity at the flange.
  ExpectVectorNear(j.block<3, 1>(0, 5), {0, 0, 0}, kTol, "linear 6");
}

TEST(Ur10Jacobian, MatchesFiniteDifferencesOfForwardKinematics) {
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  tool.translation() = Eigen::Vector3d(0.02, -0.03, 0.15);
  tool.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Ur10Kinematics kinematics(Ur10Parameters{}, tool);
  std::mt19937_64 rng(11);
  constexpr double kStep = 1e-6;
  for (int trial = 0; trial < 30; ++trial) {
    const JointVector q = RandomConfiguration(rng, kinematics.parameters());
    const Jacobian6 jacobian = kinematics.GeometricJacobian(q);
    for (int i = 0; i < 6; ++i) {
      JointVector q_plus = q, q_minus = q;
      q_plus(i) += kStep;
      q_minus(i) -= kStep;
      const Eigen::Isometry3d plus = kinematics.ToolPose(q_plus);
      const Eigen::Isometry3d minus = kinematics.ToolPose(q_minus);
      const Eigen::Vector3d linear = (plus.translation() - minus.translation()) / (2 * kStep);
      // Angular velocity: R(q+h) = exp([w] 2h) R(q-h) to first order.
      const Eigen::AngleAxisd turn(plus.linear() * minus.linear().transpose());
      const Eigen::Vector3d angular = turn.angle() * turn.axis() / (2 * kStep);
      ExpectVectorNear(jacobian.block<3, 1>(0, i), linear, 1e-8, "linear column");
      ExpectVectorNear(jacobian.block<3, 1>(3, i), angular, 1e-8, "angular column");
    }
  }
}

void ExpectRoundTrip(const Ur10Kinematics& kinematics, std::mt19937_64& rng, int trials) {
  int poses_with_all_eight = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const JointVector q = RandomConfiguration(rng, kinematics.parameters());
    const Eigen::Isometry3d target = kinematics.ToolPose(q);
    const IkResult ik = kinematics.SolveIk(target);
    ASSERT_TRUE(ik.ok()) << "trial " << trial << ": " << ik.reason << " q " << q.transpose();
    EXPECT_TRUE(ik.reason.empty());
    EXPECT_LE(ik.solutions.size(), 8u);
    bool found_original = false;
    for (const IkSolution& solution : ik.solutions) {
      // Every returned solution must reach the target, not just one of them.
      EXPECT_LT(PoseDistance(kinematics.ToolPose(solution.q), target), 1e-9)
          << "trial " << trial << " solution " << solution.q.transpose();
      EXPECT_TRUE(kinematics.WithinPositionLimits(solution.q));
      if (SameModulo2Pi(solution.q, q, 1e-7)) found_original = true;
    }
    EXPECT_TRUE(found_original) << "trial " << trial << " q " << q.transpose();
    // Both elbow branches share cos q3, so away from degenerate poses solutions come in pairs.
    EXPECT_EQ(ik.solutions.size() % 2, 0u) << "trial " << trial;
    if (ik.solutions.size() == 8) ++poses_with_all_eight;
  }
  // Sanity bound, not a derived fact: other shoulder/wrist branches are often out of reach,
  // but most random poses of the full workspace keep all eight (about 79% in a 20000 sample).
  EXPECT_GT(poses_with_all_eight, trials / 2);
}

TEST(Ur10AnalyticIk, RoundTripRandomConfigurations) {
  const Ur10Kinematics kinematics;
  std::mt19937_64 rng(20240601);
  ExpectRoundTrip(kinematics, rng, 200);
}

TEST(Ur10AnalyticIk, RoundTripWithToolOffset) {
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  tool.translation() = Eigen::Vector3d(0.0, 0.05, 0.2);
  tool.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Ur10Kinematics kinematics(Ur10Parameters{}, tool);
  std::mt19937_64 rng(99);
  ExpectRoundTrip(kinematics, rng, 50);
}

TEST(Ur10AnalyticIk, ClosestToSeedReturnsSeedConfiguration) {
  const Ur10Kinematics kinematics;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> noise(-0.05, 0.05);
  for (int trial = 0; trial < 50; ++trial) {
    const JointVector q = RandomConfiguration(rng, kinematics.parameters(), 0.1);
    JointVector seed = q;
    for (int i = 0; i < 6; ++i) seed(i) += noise(rng);
    const IkSeededResult result = kinematics.SolveIkClosestToSeed(kinematics.ToolPose(q), seed);
    ASSERT_TRUE(result.ok()) << result.reason;
    // Not merely equal modulo 2 pi: the representative nearest the seed is q itself.
    EXPECT_LT((*result.q - q).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
    EXPECT_NEAR(result.distance_to_seed, (q - seed).norm(), 1e-7);
  }
}

TEST(Ur10AnalyticIk, ClosestToSeedWrapsByTwoPiWithinLimits) {
  const Ur10Kinematics kinematics;
  // q1 = 6.0 and q6 = -5.5 are inside +-2 pi; SolveIk reports them as 6.0 - 2 pi and
  // -5.5 + 2 pi (nearest the middle of the range), the seeded solver must give them back.
  const JointVector q = Joints(6.0, -1.2, 1.5, -0.8, 1.1, -5.5);
  const Eigen::Isometry3d target = kinematics.ToolPose(q);
  const IkResult all = kinematics.SolveIk(target);
  ASSERT_TRUE(all.ok());
  bool canonical_found = false;
  for (const IkSolution& s : all.solutions) {
    if ((s.q - Joints(6.0 - 2 * kPi, -1.2, 1.5, -0.8, 1.1, -5.5 + 2 * kPi)).norm() < 1e-7) {
      canonical_found = true;
    }
  }
  EXPECT_TRUE(canonical_found);
  const IkSeededResult near = kinematics.SolveIkClosestToSeed(target, q);
  ASSERT_TRUE(near.ok());
  EXPECT_LT((*near.q - q).norm(), 1e-7) << near.q->transpose();
}

TEST(Ur10AnalyticIk, TargetTwoMetresAwayIsOutOfReach) {
  const Ur10Kinematics kinematics;
  // Reach from the shoulder is at most |a2| + |a3| + wrist offsets < 1.5 m; 2 m is far beyond.
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() = Eigen::Vector3d(2.0, 0.0, kD1);
  const IkResult ik = kinematics.SolveIk(target);
  EXPECT_FALSE(ik.ok());
  EXPECT_EQ(ik.status, IkStatus::kOutOfReach);
  EXPECT_EQ(ik.reason, "target out of reach");
  const IkSeededResult seeded = kinematics.SolveIkClosestToSeed(target, JointVector::Zero());
  EXPECT_FALSE(seeded.ok());
  EXPECT_EQ(seeded.reason, "target out of reach");
}

TEST(Ur10AnalyticIk, WristCentreOnBaseAxisIsOutOfReach) {
  const Ur10Kinematics kinematics;
  // Flange z pointing down at (0, 0, 0.5): wrist centre (0, 0, 0.5 + d6) is on the base axis,
  // closer than d4 to it, which no shoulder angle can produce.
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  target.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  const IkResult ik = kinematics.SolveIk(target);
  EXPECT_EQ(ik.status, IkStatus::kOutOfReach);
  EXPECT_EQ(ik.reason, "target out of reach");
}

TEST(Ur10AnalyticIk, ReportsNoSolutionWithinLimits) {
  Ur10Parameters narrow;
  narrow.position_lower[0] = -0.2;
  narrow.position_upper[0] = 0.2;
  const Ur10Kinematics narrow_kinematics(narrow);
  const Ur10Kinematics full_kinematics;
  // Reachable with q1 = 1.5; the other shoulder branch differs by pi - 2 asin(d4 / r), more
  // than 2 rad here, so neither branch has a 2 pi-equivalent within +-0.2.
  const Eigen::Isometry3d target = full_kinematics.ToolPose(Joints(1.5, -1.0, 1.0, -0.5, 1.0, 0.3));
  ASSERT_TRUE(full_kinematics.SolveIk(target).ok());
  const IkResult ik = narrow_kinematics.SolveIk(target);
  EXPECT_FALSE(ik.ok());
  EXPECT_EQ(ik.status, IkStatus::kNoSolutionWithinLimits);
  EXPECT_EQ(ik.reason, "no solution within joint limits");
}

TEST(Ur10AnalyticIk, ElbowLimitKeepsOnlyInRangeBranches) {
  Ur10Parameters elbow_positive;
  elbow_positive.position_lower[2] = 0.0;
  const Ur10Kinematics kinematics(elbow_positive);
  const Eigen::Isometry3d target = kinematics.ToolPose(Joints(0.3, -1.0, 1.2, -0.5, 1.0, 0.3));
  const IkResult ik = kinematics.SolveIk(target);
  ASSERT_TRUE(ik.ok());
  EXPECT_EQ(ik.solutions.size(), 4u);  // Half the elbow branches have q3 < 0.
  for (const IkSolution& s : ik.solutions) {
    EXPECT_GE(s.q(2), 0.0);
    EXPECT_EQ(s.branch.elbow_sign, 1);
  }
}

TEST(Ur10AnalyticIk, WristSingularityIsReportedWhenEveryBranchIsSingular) {
  const Ur10Kinematics kinematics;
  // Arm straight up with q5 = 0: joint 6 is parallel to joints 2-4, and the wrist centre
  // (0, -d4, ...) is exactly d4 from the base axis, so both shoulder branches coincide and
  // every branch is singular.
  const JointVector q = Joints(0, -kPi / 2, 0, -kPi / 2, 0, 0);
  const Eigen::Isometry3d target = kinematics.ToolPose(q);
  const IkResult strict = kinematics.SolveIk(target);
  EXPECT_FALSE(strict.ok());
  EXPECT_EQ(strict.status, IkStatus::kWristSingularity);
  EXPECT_EQ(strict.reason, "wrist singularity");
  EXPECT_TRUE(strict.wrist_singularity_encountered);

  // Allowed, with q6 at its true value, the configuration itself comes back.
  IkOptions allow;
  allow.allow_wrist_singularity = true;
  const IkResult resolved = kinematics.SolveIk(target, allow);
  ASSERT_TRUE(resolved.ok());
  bool found_original = false;
  for (const IkSolution& s : resolved.solutions) {
    EXPECT_LT(PoseDistance(kinematics.ToolPose(s.q), target), 1e-9);
    if (SameModulo2Pi(s.q, q, 1e-7)) found_original = true;
  }
  EXPECT_TRUE(found_original);

  // The elbow is straight here, so turning q6 away from 0 would need a longer arm: with
  // q6 = 0.4 the singular branches cannot be solved, and that is reported as the singularity.
  allow.singular_q6 = 0.4;
  const IkResult stretched = kinematics.SolveIk(target, allow);
  EXPECT_FALSE(stretched.ok());
  EXPECT_EQ(stretched.status, IkStatus::kWristSingularity);
}

TEST(Ur10AnalyticIk, WristSingularityOnOneShoulderBranch) {
  const Ur10Kinematics kinematics;
  // q5 = 0 with a bent elbow: the matching shoulder branch is singular, the other shoulder
  // branch has cos q5 = cos(q1' - q1) != +-1 and is regular.
  const JointVector q = Joints(0.3, -1.0, 1.2, -0.5, 0.0, 0.7);
  const Eigen::Isometry3d target = kinematics.ToolPose(q);

  const IkResult strict = kinematics.SolveIk(target);
  ASSERT_TRUE(strict.ok());
  EXPECT_TRUE(strict.wrist_singularity_encountered);
  for (const IkSolution& s : strict.solutions) {
    EXPECT_GT(std::abs(std::sin(s.q(4))), 1e-3);  // Only regular branches were kept.
    EXPECT_LT(PoseDistance(kinematics.ToolPose(s.q), target), 1e-9);
  }

  // Self-motion: with q6 = 0.9 instead of 0.7, q2-q4 re-solve and still reach the pose.
  IkOptions allow;
  allow.allow_wrist_singularity = true;
  allow.singular_q6 = 0.9;
  const IkResult moved = kinematics.SolveIk(target, allow);
  int singular_solutions = 0;
  for (const IkSolution& s : moved.solutions) {
    EXPECT_LT(PoseDistance(kinematics.ToolPose(s.q), target), 1e-9) << s.q.transpose();
    if (std::abs(std::sin(s.q(4))) < 1e-6) {
      ++singular_solutions;
      EXPECT_NEAR(s.q(5), 0.9, 1e-12);
    }
  }
  EXPECT_GT(singular_solutions, 0);

  // Seeded: q6 stays where the seed has it, the pose is still reached exactly.
  const JointVector seed = Joints(0.32, -0.98, 1.18, -0.52, 0.01, 0.75);
  const IkSeededResult seeded = kinematics.SolveIkClosestToSeed(target, seed);
  ASSERT_TRUE(seeded.ok());
  EXPECT_NEAR((*seeded.q)(5), 0.75, 1e-12);
  EXPECT_LT(std::abs(std::sin((*seeded.q)(4))), 1e-6);
  EXPECT_LT(PoseDistance(kinematics.ToolPose(*seeded.q), target), 1e-9);
  EXPECT_LT(seeded.distance_to_seed, 0.3);
}

TEST(Ur10DampedLeastSquares, ConvergesFromNearbySeedWithinLimits) {
  const Ur10Kinematics kinematics;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> noise(-0.1, 0.1);
  for (int trial = 0; trial < 50; ++trial) {
    const JointVector q = RandomConfiguration(rng, kinematics.parameters(), 0.15);
    JointVector seed = q;
    for (int i = 0; i < 6; ++i) seed(i) += noise(rng);
    const Eigen::Isometry3d target = kinematics.ToolPose(q);
    const DlsResult result = kinematics.SolveIkDampedLeastSquares(target, seed);
    EXPECT_TRUE(result.converged) << "trial " << trial << ": " << result.reason;
    EXPECT_TRUE(result.reason.empty());
    EXPECT_LE(result.position_residual, 1e-10);
    EXPECT_LE(result.orientation_residual, 1e-10);
    EXPECT_LT(PoseDistance(kinematics.ToolPose(result.q), target), 1e-9);
    EXPECT_TRUE(kinematics.WithinPositionLimits(result.q));
    EXPECT_GT(result.iterations, 0);
  }
}

TEST(Ur10DampedLeastSquares, RespectsJointLimitsAndReportsFailure) {
  Ur10Parameters narrow;
  narrow.position_lower[0] = -0.5;
  narrow.position_upper[0] = 0.5;
  const Ur10Kinematics kinematics(narrow);
  // Needs q1 = 0.8, which is outside [-0.5, 0.5]; the seed starts at q1 = 0.45.
  const Eigen::Isometry3d target = kinematics.ToolPose(Joints(0.8, -1.0, 1.2, -0.5, 1.0, 0.3));
  const DlsResult result =
      kinematics.SolveIkDampedLeastSquares(target, Joints(0.45, -1.0, 1.2, -0.5, 1.0, 0.3));
  EXPECT_FALSE(result.converged);
  EXPECT_FALSE(result.reason.empty());
  EXPECT_TRUE(kinematics.WithinPositionLimits(result.q, 0.0));
  EXPECT_LE(result.q(0), 0.5);
  EXPECT_GT(result.position_residual, 1e-3);

  // A seed outside the limits is clamped before iterating.
  const DlsResult from_outside =
      kinematics.SolveIkDampedLeastSquares(target, Joints(3.0, -1.0, 1.2, -0.5, 1.0, 0.3));
  EXPECT_TRUE(kinematics.WithinPositionLimits(from_outside.q, 0.0));
}

TEST(Ur10DampedLeastSquares, UnreachableTargetReportsResiduals) {
  const Ur10Kinematics kinematics;
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() = Eigen::Vector3d(2.0, 0.0, kD1);
  DlsOptions options;
  options.max_iterations = 100;
  const DlsResult result =
      kinematics.SolveIkDampedLeastSquares(target, Joints(0, -0.3, 0.3, 0, 1.0, 0), options);
  EXPECT_FALSE(result.converged);
  EXPECT_FALSE(result.reason.empty());
  // Best case the stretched arm reaches about 1.4 m from the shoulder, so >= 0.5 m remains.
  EXPECT_GT(result.position_residual, 0.5);
  EXPECT_TRUE(kinematics.WithinPositionLimits(result.q));
}

// Hand computation: joint 1 moves pi rad = 180 deg at 120 deg/s -> 1.5 s; joint 4 moves
// pi/2 = 90 deg at 180 deg/s -> 0.5 s. The move needs 1.5 s, set by joint 1.
TEST(Ur10VelocityLimits, MinimumDurationMatchesHandComputation) {
  const Ur10Kinematics kinematics;
  const JointVector from = JointVector::Zero();
  const JointVector to = Joints(kPi, 0, 0, -kPi / 2, 0, 0);
  const VelocityCheckResult fast = kinematics.CheckVelocityLimits(from, to, 1.4);
  EXPECT_FALSE(fast.within_limits);
  EXPECT_NEAR(fast.minimum_duration, 1.5, 1e-12);
  EXPECT_EQ(fast.limiting_joint, 0);

  const VelocityCheckResult slow = kinematics.CheckVelocityLimits(from, to, 2.0);
  EXPECT_TRUE(slow.within_limits);
  EXPECT_NEAR(slow.peak_velocity(0), kPi / 2, 1e-12);  // 180 deg over 2 s = 90 deg/s.
  EXPECT_NEAR(slow.peak_velocity(3), kPi / 4, 1e-12);
  EXPECT_EQ(slow.peak_velocity(1), 0.0);

  EXPECT_TRUE(kinematics.CheckVelocityLimits(from, to, 1.5).within_limits);  // Exactly enough.
  // Direction does not matter.
  EXPECT_NEAR(kinematics.CheckVelocityLimits(to, from, 1.0).minimum_duration, 1.5, 1e-12);

  // Cubic profile with zero end speeds peaks at 1.5 x the mean: 1.5 s * 1.5 = 2.25 s.
  EXPECT_NEAR(kinematics.CheckVelocityLimits(from, to, 2.0, 1.5).minimum_duration, 2.25, 1e-12);
  EXPECT_FALSE(kinematics.CheckVelocityLimits(from, to, 2.0, 1.5).within_limits);
}

// Joint 6: 3 pi = 540 deg at 180 deg/s -> 3 s; joint 2: 1 rad = 57.3 deg at 120 deg/s ->
// 0.477 s. A wrist joint can set the limit even though it is the faster joint.
TEST(Ur10VelocityLimits, WristJointCanBeLimiting) {
  const Ur10Kinematics kinematics;
  const VelocityCheckResult r = kinematics.CheckVelocityLimits(
      JointVector::Zero(), Joints(0, 1.0, 0, 0, 0, -3 * kPi), 2.9);
  EXPECT_FALSE(r.within_limits);
  EXPECT_NEAR(r.minimum_duration, 3.0, 1e-12);
  EXPECT_EQ(r.limiting_joint, 5);
}

TEST(Ur10VelocityLimits, ZeroMoveAndBadArguments) {
  const Ur10Kinematics kinematics;
  const JointVector q = Joints(0.1, 0.2, 0.3, 0.4, 0.5, 0.6);
  const VelocityCheckResult still = kinematics.CheckVelocityLimits(q, q, 0.0);
  EXPECT_TRUE(still.within_limits);
  EXPECT_EQ(still.minimum_duration, 0.0);
  EXPECT_EQ(still.limiting_joint, -1);
  EXPECT_FALSE(kinematics.CheckVelocityLimits(q, JointVector::Zero(), 0.0).within_limits);
  EXPECT_THROW(kinematics.CheckVelocityLimits(q, q, -1.0), std::invalid_argument);
  EXPECT_THROW(kinematics.CheckVelocityLimits(q, q, 1.0, 0.5), std::invalid_argument);
}

TEST(WrapIntoLimitsNear, PicksRepresentativeNearReference) {
  const double two_pi = 2 * kPi;
  // Within +-2 pi, 0.5 has the representatives 0.5 and 0.5 - 2 pi = -5.78.
  EXPECT_NEAR(*WrapIntoLimitsNear(0.5, -two_pi, two_pi, 6.0), 0.5, 1e-15);
  EXPECT_NEAR(*WrapIntoLimitsNear(0.5, -two_pi, two_pi, -4.0), 0.5 - two_pi, 1e-15);
  EXPECT_NEAR(*WrapIntoLimitsNear(-0.5, -two_pi, two_pi, 6.0), two_pi - 0.5, 1e-15);
  EXPECT_NEAR(*WrapIntoLimitsNear(0.5 + 2 * two_pi, -two_pi, two_pi, 0.0), 0.5, 1e-12);
  // Reference far outside the limits: the nearest value that still fits.
  EXPECT_NEAR(*WrapIntoLimitsNear(-0.5, -two_pi, two_pi, 100.0), two_pi - 0.5, 1e-15);
  // No representative of 3 inside [-1, 1].
  EXPECT_FALSE(WrapIntoLimitsNear(3.0, -1.0, 1.0, 0.0).has_value());
  // Exactly on a limit is accepted.
  EXPECT_NEAR(*WrapIntoLimitsNear(-kPi, -kPi, kPi, 3.0), kPi, 1e-12);
}

}  // namespace
}  // namespace liftgym::tactile
