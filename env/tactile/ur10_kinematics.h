// UR10 (CB3) kinematics: forward kinematics, geometric Jacobian, closed-form and
// damped-least-squares inverse kinematics, and a joint velocity-limit check.
//
// Include as "tactile/ur10_kinematics.h" with <project>/env on the include path.
// Depends only on Eigen 3 (<Eigen/Dense>, <Eigen/Geometry>) and the standard library.
//
// Conventions (all SI: metres, radians, seconds, kilograms, newton metres):
//  * Standard (distal) Denavit-Hartenberg: the transform from frame i-1 to frame i is
//      T_{i-1,i} = Rz(theta_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i),   theta_i = q_i.
//    UR's published zero offsets are all zero, so theta_i is exactly the joint reading.
//  * Frame 0 is the robot base frame (z up along joint 1). Frame i (i = 1..6) is rigidly
//    attached to link i; joint i rotates about the z axis of frame i-1.
//  * Frame 6 is the tool flange. An optional tool offset maps flange -> tool point (TCP).
//  * Twists and Jacobian rows are ordered (linear x, y, z, angular x, y, z), base frame.
#pragma once

#include <array>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace liftgym::tactile {

using JointVector = Eigen::Matrix<double, 6, 1>;
using Jacobian6 = Eigen::Matrix<double, 6, 6>;

inline constexpr int kNumJoints = 6;

/// Degrees to radians (constexpr so parameter tables can be written in the units
/// the data sheets use).
constexpr double DegToRad(double degrees) { return degrees * std::numbers::pi / 180.0; }

/// Kinematic and actuator data of a UR10 (CB3).
///
/// Figures are from /work/shared/reference/hardware.md, which gathers them from the
/// ros-industrial `universal_robot` ur_description config for the ur10 and Universal Robots'
/// ROS 2 description (`config/ur10/`). Two copies of the UR manual print d1 = 0.118,
/// a2 = -0.6127, a3 = -0.5716; the description files and the robotics toolbox agree on the
/// values used here.
///
/// Every field can be changed (e.g. tighter joint limits for a cell). The closed-form IK
/// relies on the UR kinematic structure (alpha pattern and zero a1, d2, d3, a4, a5, a6);
/// Ur10Kinematics rejects parameter sets that break it.
struct Ur10Parameters {
  /// DH link offsets d_i (m).
  std::array<double, 6> d{0.1273, 0.0, 0.0, 0.163941, 0.1157, 0.0922};
  /// DH link lengths a_i (m). Negative a2, a3 are UR's convention (links point along -x).
  std::array<double, 6> a{0.0, -0.612, -0.5723, 0.0, 0.0, 0.0};
  /// DH link twists alpha_i (rad).
  std::array<double, 6> alpha{std::numbers::pi / 2, 0.0, 0.0, std::numbers::pi / 2,
                              -std::numbers::pi / 2, 0.0};

  /// Joint position limits (rad). The controller allows +-360 deg on every joint; ROS limits
  /// the elbow (joint 3) to +-180 deg because the cable routing cannot take more, and so do we.
  std::array<double, 6> position_lower{-2 * std::numbers::pi, -2 * std::numbers::pi,
                                       -std::numbers::pi,     -2 * std::numbers::pi,
                                       -2 * std::numbers::pi, -2 * std::numbers::pi};
  std::array<double, 6> position_upper{2 * std::numbers::pi, 2 * std::numbers::pi,
                                       std::numbers::pi,     2 * std::numbers::pi,
                                       2 * std::numbers::pi, 2 * std::numbers::pi};

  /// Joint speed limits (rad/s): 120 deg/s for base and shoulder, 180 deg/s for the rest.
  std::array<double, 6> velocity_limit{DegToRad(120), DegToRad(120), DegToRad(180),
                                       DegToRad(180), DegToRad(180), DegToRad(180)};

  /// Joint torque limits (N m).
  std::array<double, 6> effort_limit{330.0, 330.0, 150.0, 56.0, 56.0, 56.0};

  /// Masses of links 1..6 (kg) and of the fixed base (kg).
  std::array<double, 6> link_mass{7.1, 12.7, 4.27, 2.0, 2.0, 0.365};
  double base_mass = 4.0;

  JointVector LowerLimits() const;
  JointVector UpperLimits() const;
  JointVector VelocityLimits() const;
};

/// Homogeneous transform of one standard DH link: Rz(theta) Tz(d) Tx(a) Rx(alpha).
Eigen::Isometry3d DhTransform(double theta, double d, double a, double alpha);

/// Poses of every link frame for one joint configuration.
struct ForwardKinematicsResult {
  /// link_frames[i] is the pose of DH frame i+1 (attached to link i+1) in the base frame.
  /// link_frames[5] is the flange. Joint i+1 rotates about the z axis of the previous frame
  /// (the base frame for joint 1).
  std::array<Eigen::Isometry3d, 6> link_frames;
  /// Flange pose in the base frame (same as link_frames[5]).
  Eigen::Isometry3d flange;
  /// Tool point pose: flange * tool_offset.
  Eigen::Isometry3d tool;
};

/// Why a closed-form IK query produced no solution.
enum class IkStatus {
  kOk,
  kOutOfReach,              ///< No branch can place the wrist: target too far, or too close to
                            ///< the base axis (wrist centre inside the radius-d4 cylinder).
  kWristSingularity,        ///< Every remaining branch has sin(q5) ~ 0: joint 6 is parallel to
                            ///< joints 2-4, so the solution is not isolated (see IkOptions).
  kNoSolutionWithinLimits,  ///< Solutions exist but none fits the joint position limits.
};

/// Human-readable reason for an IkStatus ("target out of reach", "wrist singularity",
/// "no solution within joint limits"; empty for kOk).
std::string IkStatusReason(IkStatus status);

/// Which closed-form branch a solution came from. Each sign is exactly defined so that no
/// "up/down" naming ambiguity arises:
///  * shoulder_sign: sign of the square root chosen for q1, i.e. of cos(q1 - phi) where phi
///    is the azimuth of the wrist centre (the two "shoulder left/right" solutions).
///  * wrist_sign: sign of sin(q5) ("wrist up/down").
///  * elbow_sign: sign of sin(q3) ("elbow up/down").
struct IkBranch {
  int shoulder_sign = 1;
  int wrist_sign = 1;
  int elbow_sign = 1;
};

struct IkSolution {
  JointVector q;
  IkBranch branch;
};

struct IkOptions {
  /// |sin(q5)| below this counts as a wrist singularity (joint 6 parallel to joints 2-4).
  double wrist_singularity_threshold = 1e-9;
  /// If false, singular branches are dropped (and reported when nothing else remains).
  /// If true, they are solved with q6 fixed to singular_q6 and q2, q3, q4 taking up the rest;
  /// only some q6 values work (a branch whose planar arm cannot then reach is dropped and
  /// counted as singular).
  bool allow_wrist_singularity = false;
  double singular_q6 = 0.0;
};

/// Result of the closed-form IK: zero to eight solutions, one per branch.
struct IkResult {
  /// Distinct solutions, each wrapped by multiples of 2 pi into the joint limits, choosing
  /// the representative closest to the middle of each joint's range (for the default
  /// +-2 pi limits that is the value in [-pi, pi]). Other 2 pi-equivalent values within the
  /// limits are equally valid; SolveIkClosestToSeed picks among them.
  std::vector<IkSolution> solutions;
  IkStatus status = IkStatus::kOk;
  /// Empty when solutions were found; otherwise IkStatusReason(status).
  std::string reason;
  /// True if some branch met the wrist singularity (dropped, or solved with singular_q6).
  bool wrist_singularity_encountered = false;

  bool ok() const { return !solutions.empty(); }
};

/// Result of picking one IK solution near a seed configuration.
struct IkSeededResult {
  std::optional<JointVector> q;  ///< Empty when no solution exists.
  IkBranch branch;
  IkStatus status = IkStatus::kOk;
  std::string reason;
  double distance_to_seed = 0.0;  ///< Euclidean joint-space distance |q - seed| (rad).

  bool ok() const { return q.has_value(); }
};

struct DlsOptions {
  int max_iterations = 200;
  /// Damping lambda in dq = J^T (J J^T + lambda^2 I)^-1 e. Small values converge fast away
  /// from singularities; larger values keep steps bounded near them.
  double damping = 1e-3;
  /// Largest change of any single joint per iteration (rad); keeps the linearisation valid.
  double max_step = 0.2;
  double position_tolerance = 1e-10;     ///< m
  double orientation_tolerance = 1e-10;  ///< rad
};

struct DlsResult {
  JointVector q;  ///< Last iterate; always within the joint position limits.
  bool converged = false;
  int iterations = 0;
  double position_residual = 0.0;     ///< |p_target - p(q)| (m)
  double orientation_residual = 0.0;  ///< rotation angle of R_target R(q)^T (rad)
  std::string reason;                 ///< Empty when converged.
};

/// Outcome of checking a joint-space move against the joint speed limits.
struct VelocityCheckResult {
  bool within_limits = false;
  /// Shortest duration (s) for which the move respects every limit; 0 for a zero move.
  double minimum_duration = 0.0;
  /// Joint (0-based) that sets minimum_duration; -1 for a zero move.
  int limiting_joint = -1;
  /// Peak speed each joint would reach over the requested duration (rad/s).
  JointVector peak_velocity = JointVector::Zero();
};

/// UR10 kinematics with an optional tool offset. Cheap to copy; all methods are const and
/// thread-compatible.
class Ur10Kinematics {
 public:
  /// Throws std::invalid_argument if the parameters break the UR kinematic structure that
  /// the closed-form IK depends on, or if a limit is not positive/ordered.
  explicit Ur10Kinematics(const Ur10Parameters& parameters = Ur10Parameters{},
                          const Eigen::Isometry3d& tool_offset = Eigen::Isometry3d::Identity());

  const Ur10Parameters& parameters() const { return parameters_; }
  /// Flange -> tool point transform.
  const Eigen::Isometry3d& tool_offset() const { return tool_offset_; }
  void set_tool_offset(const Eigen::Isometry3d& tool_offset) { tool_offset_ = tool_offset; }

  /// All link frames, flange and tool pose for joint angles q.
  ForwardKinematicsResult ForwardKinematics(const JointVector& q) const;
  /// Flange pose (frame 6) in the base frame.
  Eigen::Isometry3d FlangePose(const JointVector& q) const;
  /// Tool point pose (flange * tool_offset) in the base frame.
  Eigen::Isometry3d ToolPose(const JointVector& q) const;

  /// Geometric Jacobian at the tool point, in the base frame: rows 0-2 map joint rates to the
  /// tool point's linear velocity, rows 3-5 to the angular velocity.
  Jacobian6 GeometricJacobian(const JointVector& q) const;

  /// Closed-form IK for a desired tool pose (base frame). Returns every branch's solution
  /// that fits the joint limits, or a status saying why there is none.
  IkResult SolveIk(const Eigen::Isometry3d& tool_target, const IkOptions& options = {}) const;

  /// Closed-form IK, then for each branch the 2 pi-equivalent joint values within the limits
  /// nearest the seed; returns the branch nearest the seed. At a wrist singularity q6 is
  /// kept at the seed's value if the target stays reachable that way, otherwise the first
  /// workable value in 30-degree steps away from it is used.
  IkSeededResult SolveIkClosestToSeed(const Eigen::Isometry3d& tool_target,
                                      const JointVector& seed,
                                      double wrist_singularity_threshold = 1e-9) const;

  /// Damped least-squares IK from a seed (fallback near singularities, or refinement).
  /// Each iterate is clamped to the joint position limits.
  DlsResult SolveIkDampedLeastSquares(const Eigen::Isometry3d& tool_target,
                                      const JointVector& seed,
                                      const DlsOptions& options = {}) const;

  /// True if every joint of q lies within the position limits (with a tiny tolerance).
  bool WithinPositionLimits(const JointVector& q, double tolerance = 1e-12) const;

  /// Checks the move q_from -> q_to over `duration` seconds against the speed limits.
  /// Joint angles are taken literally (no 2 pi wrapping: the arm really travels q_to - q_from).
  /// peak_to_mean_speed_ratio describes the time profile: 1 for constant speed (linear
  /// interpolation), 1.5 for a cubic with zero end velocities, 1.875 for the minimum-jerk
  /// quintic. A joint's peak speed is ratio * |dq| / duration.
  VelocityCheckResult CheckVelocityLimits(const JointVector& q_from, const JointVector& q_to,
                                          double duration,
                                          double peak_to_mean_speed_ratio = 1.0) const;

 private:
  Ur10Parameters parameters_;
  Eigen::Isometry3d tool_offset_;
};

/// Returns angle + 2 pi k (integer k) inside [lower, upper] that is nearest `reference`, or
/// nothing if no such value exists. Values within 1e-12 of a limit are accepted and clamped.
std::optional<double> WrapIntoLimitsNear(double angle, double lower, double upper,
                                         double reference);

/// Orientation error vector (axis * angle, base frame) that rotates `current` onto `target`:
/// target = AngleAxis(error) * current.
Eigen::Vector3d OrientationError(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current);

}  // namespace liftgym::tactile
