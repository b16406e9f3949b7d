#include "tactile/ur10_kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace liftgym::tactile {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Slack for quantities that are exactly on a boundary in theory but land a few ulps outside
// it in floating point (wrist centre exactly on the d4 cylinder, elbow exactly straight,
// joint value exactly at its limit).
constexpr double kBoundarySlack = 1e-12;

JointVector ToJointVector(const std::array<double, 6>& values) {
  JointVector v;
  for (int i = 0; i < kNumJoints; ++i) v(i) = values[i];
  return v;
}

// Wrapped difference in (-pi, pi]: how far apart two angles are on the circle.
double AngularDistance(double x, double y) { return std::abs(std::remainder(x - y, kTwoPi)); }

bool SameModulo2Pi(const JointVector& x, const JointVector& y, double tolerance) {
  for (int i = 0; i < kNumJoints; ++i) {
    if (AngularDistance(x(i), y(i)) > tolerance) return false;
  }
  return true;
}

void ValidateParameters(const Ur10Parameters& p) {
  const std::array<double, 6> expected_alpha{kPi / 2, 0.0, 0.0, kPi / 2, -kPi / 2, 0.0};
  for (int i = 0; i < kNumJoints; ++i) {
    if (std::abs(p.alpha[i] - expected_alpha[i]) > 1e-12) {
      throw std::invalid_argument("Ur10Parameters: alpha must be (pi/2, 0, 0, pi/2, -pi/2, 0)");
    }
  }
  // The closed form needs joints 2-4 parallel and coplanar links, and a spherical-offset
  // wrist with no link lengths: a1 = a4 = a5 = a6 = 0 and d2 = d3 = 0.
  for (int i : {0, 3, 4, 5}) {
    if (p.a[i] != 0.0) throw std::invalid_argument("Ur10Parameters: a1, a4, a5, a6 must be 0");
  }
  for (int i : {1, 2}) {
    if (p.d[i] != 0.0) throw std::invalid_argument("Ur10Parameters: d2, d3 must be 0");
  }
  if (p.a[1] == 0.0 || p.a[2] == 0.0) {
    throw std::invalid_argument("Ur10Parameters: a2 and a3 must be non-zero");
  }
  for (int i = 0; i < kNumJoints; ++i) {
    if (!(p.position_lower[i] < p.position_upper[i])) {
      throw std::invalid_argument("Ur10Parameters: position_lower must be below position_upper");
    }
    if (!(p.velocity_limit[i] > 0.0)) {
      throw std::invalid_argument("Ur10Parameters: velocity limits must be positive");
    }
  }
}

}  // namespace

JointVector Ur10Parameters::LowerLimits() const { return ToJointVector(position_lower); }
JointVector Ur10Parameters::UpperLimits() const { return ToJointVector(position_upper); }
JointVector Ur10Parameters::VelocityLimits() const { return ToJointVector(velocity_limit); }

Eigen::Isometry3d DhTransform(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  Eigen::Isometry3d t;
  t.matrix() << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,            //
      0.0, sa, ca, d,                           //
      0.0, 0.0, 0.0, 1.0;
  return t;
}

std::string IkStatusReason(IkStatus status) {
  switch (status) {
    case IkStatus::kOk:
      return "";
    case IkStatus::kOutOfReach:
      return "target out of reach";
    case IkStatus::kWristSingularity:
      return "wrist singularity";
    case IkStatus::kNoSolutionWithinLimits:
      return "no solution within joint limits";
  }
  return "unknown";
}

std::optional<double> WrapIntoLimitsNear(double angle, double lower, double upper,
                                         double reference) {
  if (!std::isfinite(angle)) return std::nullopt;
  const double k_min = std::ceil((lower - kBoundarySlack - angle) / kTwoPi);
  const double k_max = std::floor((upper + kBoundarySlack - angle) / kTwoPi);
  if (k_min > k_max) return std::nullopt;
  const double k = std::clamp(std::round((reference - angle) / kTwoPi), k_min, k_max);
  return std::clamp(angle + k * kTwoPi, lower, upper);
}

Eigen::Vector3d OrientationError(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current) {
  const Eigen::AngleAxisd error(target * current.transpose());
  return error.angle() * error.axis();
}

Ur10Kinematics::Ur10Kinematics(const Ur10Parameters& parameters,
                               const Eigen::Isometry3d& tool_offset)
    : parameters_(parameters), tool_offset_(tool_offset) {
  ValidateParameters(parameters_);
}

ForwardKinematicsResult Ur10Kinematics::ForwardKinematics(const JointVector& q) const {
  ForwardKinematicsResult result;
  Eigen::Isometry3d base_to_link = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kNumJoints; ++i) {
    base_to_link = base_to_link * DhTransform(q(i), parameters_.d[i], parameters_.a[i],
                                              parameters_.alpha[i]);
    result.link_frames[i] = base_to_link;
  }
  result.flange = result.link_frames[5];
  result.tool = result.flange * tool_offset_;
  return result;
}

Eigen::Isometry3d Ur10Kinematics::FlangePose(const JointVector& q) const {
  return ForwardKinematics(q).flange;
}

Eigen::Isometry3d Ur10Kinematics::ToolPose(const JointVector& q) const {
  return ForwardKinematics(q).tool;
}

Jacobian6 Ur10Kinematics::GeometricJacobian(const JointVector& q) const {
  const ForwardKinematicsResult fk = ForwardKinematics(q);
  const Eigen::Vector3d tool_point = fk.tool.translation();
  Jacobian6 jacobian;
  for (int i = 0; i < kNumJoints; ++i) {
    // Joint i turns about the z axis of the frame before it (the base frame for joint 1).
    const Eigen::Vector3d axis =
        i == 0 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d(fk.link_frames[i - 1].linear().col(2));
    const Eigen::Vector3d axis_point =
        i == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(fk.link_frames[i - 1].translation());
    jacobian.block<3, 1>(0, i) = axis.cross(tool_point - axis_point);
    jacobian.block<3, 1>(3, i) = axis;
  }
  return jacobian;
}

// Closed-form solution for the UR structure (d2 = d3 = 0, joints 2-4 parallel).
//
// Facts used (all in the base frame, z1 = axis of joints 2, 3, 4 = (sin q1, -cos q1, 0)):
//  * Links 2 and 3 move in the plane z1 . x = 0, and d4 shifts frame 4 off that plane, so the
//    wrist centre p5 = p6 - d6 * z6 satisfies z1 . p5 = d4. Writing p5 = r (cos phi, sin phi)
//    in the xy plane: r sin(q1 - phi) = d4, giving two q1 (shoulder branches); r < d4 means
//    the target cannot be reached.
//  * z1 is the y axis of frame 4; expressed in the flange frame it is
//    (sin q5 cos q6, -sin q5 sin q6, cos q5). That fixes q5 up to sign (wrist branches) and q6
//    unless sin q5 = 0. That is the wrist singularity: joint 6 becomes parallel to joints
//    2, 3 and 4, so q6 can be traded against q2, q3, q4 (the d5 offset makes q4 move the
//    wrist centre, so the planar joints follow too). We then fix q6 and solve the rest.
//  * With q1, q5, q6 known, T14 = A1^-1 T06 A6^-1 A5^-1 = A2 A3 A4 is a planar two-link arm
//    plus a rotation q2 + q3 + q4 about z1: the law of cosines gives q3 (elbow branches), then
//    q2 and q4 follow.
IkResult Ur10Kinematics::SolveIk(const Eigen::Isometry3d& tool_target,
                                 const IkOptions& options) const {
  const Ur10Parameters& p = parameters_;
  const double d1 = p.d[0], d4 = p.d[3], d5 = p.d[4], d6 = p.d[5];
  const double a2 = p.a[1], a3 = p.a[2];

  const Eigen::Isometry3d flange = tool_target * tool_offset_.inverse();
  const Eigen::Matrix3d rotation = flange.linear();
  const Eigen::Vector3d wrist_centre = flange.translation() - d6 * rotation.col(2);

  IkResult result;
  int branches_outside_limits = 0;
  int branches_singular_unsolved = 0;

  const double planar_radius_sq =
      wrist_centre.x() * wrist_centre.x() + wrist_centre.y() * wrist_centre.y();
  double shoulder_radicand = planar_radius_sq - d4 * d4;
  if (shoulder_radicand < -kBoundarySlack) {
    result.status = IkStatus::kOutOfReach;
    result.reason = IkStatusReason(result.status);
    return result;
  }
  shoulder_radicand = std::max(shoulder_radicand, 0.0);
  const double wrist_azimuth = std::atan2(wrist_centre.y(), wrist_centre.x());

  const JointVector lower = p.LowerLimits(), upper = p.UpperLimits();
  const JointVector range_middle = 0.5 * (lower + upper);

  for (int shoulder_sign : {1, -1}) {
    const double q1 =
        wrist_azimuth + std::atan2(d4, shoulder_sign * std::sqrt(shoulder_radicand));
    const Eigen::Vector3d z1(std::sin(q1), -std::cos(q1), 0.0);
    const double ux = rotation.col(0).dot(z1);
    const double uy = rotation.col(1).dot(z1);
    const double uz = rotation.col(2).dot(z1);
    const double sin_q5_magnitude = std::hypot(ux, uy);
    const bool singular = sin_q5_magnitude < options.wrist_singularity_threshold;

    for (int wrist_sign : {1, -1}) {
      if (singular) {
        result.wrist_singularity_encountered = true;
        if (!options.allow_wrist_singularity) {
          ++branches_singular_unsolved;
          continue;
        }
      }
      const double q5 = std::atan2(wrist_sign * sin_q5_magnitude, uz);
      const double q6 =
          singular ? options.singular_q6 : std::atan2(-wrist_sign * uy, wrist_sign * ux);

      const Eigen::Isometry3d link1_to_link4 =
          DhTransform(q1, d1, 0.0, p.alpha[0]).inverse() * flange *
          DhTransform(q6, d6, 0.0, p.alpha[5]).inverse() *
          DhTransform(q5, d5, 0.0, p.alpha[4]).inverse();
      const double px = link1_to_link4.translation().x();
      const double py = link1_to_link4.translation().y();
      const double q234 = std::atan2(link1_to_link4(1, 0), link1_to_link4(0, 0));

      double cos_q3 = (px * px + py * py - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
      if (std::abs(cos_q3) > 1.0 + kBoundarySlack) {
        // Too far or too close for the planar arm. On a singular branch this may only be the
        // chosen singular_q6, so report it as the singularity rather than out of reach.
        if (singular) ++branches_singular_unsolved;
        continue;
      }
      cos_q3 = std::clamp(cos_q3, -1.0, 1.0);
      const double sin_q3_magnitude = std::sqrt(1.0 - cos_q3 * cos_q3);

      for (int elbow_sign : {1, -1}) {
        const double q3 = std::atan2(elbow_sign * sin_q3_magnitude, cos_q3);
        const double q2 = std::atan2(py, px) -
                          std::atan2(a3 * std::sin(q3), a2 + a3 * std::cos(q3));
        const double q4 = q234 - q2 - q3;

        const std::array<double, 6> raw{q1, q2, q3, q4, q5, q6};
        JointVector q;
        bool fits = true;
        for (int j = 0; j < kNumJoints && fits; ++j) {
          const std::optional<double> wrapped =
              WrapIntoLimitsNear(raw[j], lower(j), upper(j), range_middle(j));
          if (wrapped) {
            q(j) = *wrapped;
          } else {
            fits = false;
          }
        }
        if (!fits) {
          ++branches_outside_limits;
          continue;
        }
        // Degenerate targets (wrist centre on the d4 cylinder, straight elbow, singular wrist)
        // make branches coincide; keep one copy.
        const bool duplicate =
            std::any_of(result.solutions.begin(), result.solutions.end(),
                        [&](const IkSolution& s) { return SameModulo2Pi(s.q, q, 1e-9); });
        if (!duplicate) {
          result.solutions.push_back({q, IkBranch{shoulder_sign, wrist_sign, elbow_sign}});
        }
      }
    }
  }

  if (result.solutions.empty()) {
    if (branches_outside_limits > 0) {
      result.status = IkStatus::kNoSolutionWithinLimits;
    } else if (branches_singular_unsolved > 0) {
      result.status = IkStatus::kWristSingularity;
    } else {
      result.status = IkStatus::kOutOfReach;
    }
    result.reason = IkStatusReason(result.status);
  }
  return result;
}

IkSeededResult Ur10Kinematics::SolveIkClosestToSeed(const Eigen::Isometry3d& tool_target,
                                                    const JointVector& seed,
                                                    double wrist_singularity_threshold) const {
  IkOptions options;
  options.wrist_singularity_threshold = wrist_singularity_threshold;
  options.allow_wrist_singularity = true;

  // At a wrist singularity q6 is free within some range; keep it at the seed if possible,
  // otherwise try values spreading out from the seed in steps of 30 degrees.
  std::vector<IkSolution> candidates;
  IkResult last;
  for (int attempt = 0; attempt <= 12; ++attempt) {
    const int k = (attempt + 1) / 2 * (attempt % 2 == 1 ? 1 : -1);  // 0, 1, -1, 2, -2, ...
    options.singular_q6 = seed(5) + k * kPi / 6;
    last = SolveIk(tool_target, options);
    candidates.insert(candidates.end(), last.solutions.begin(), last.solutions.end());
    if (!last.wrist_singularity_encountered) break;  // q6 choice did not matter.
    const bool singular_branch_solved =
        std::any_of(last.solutions.begin(), last.solutions.end(), [&](const IkSolution& s) {
          return std::abs(std::sin(s.q(4))) < wrist_singularity_threshold;
        });
    if (singular_branch_solved) break;
  }

  IkSeededResult best;
  best.status = last.status;
  best.reason = last.reason;
  const JointVector lower = parameters_.LowerLimits(), upper = parameters_.UpperLimits();
  double best_distance = std::numeric_limits<double>::infinity();
  for (const IkSolution& solution : candidates) {
    JointVector near_seed;
    bool fits = true;
    for (int j = 0; j < kNumJoints && fits; ++j) {
      const std::optional<double> wrapped =
          WrapIntoLimitsNear(solution.q(j), lower(j), upper(j), seed(j));
      if (wrapped) {
        near_seed(j) = *wrapped;
      } else {
        fits = false;  // Cannot happen for SolveIk output; kept for safety.
      }
    }
    if (!fits) continue;
    // Per-joint nearest values also minimise the Euclidean distance, since limits are per joint.
    const double distance = (near_seed - seed).norm();
    if (distance < best_distance) {
      best_distance = distance;
      best.q = near_seed;
      best.branch = solution.branch;
    }
  }
  if (best.q) {
    best.status = IkStatus::kOk;
    best.reason.clear();
    best.distance_to_seed = best_distance;
  }
  return best;
}

bool Ur10Kinematics::WithinPositionLimits(const JointVector& q, double tolerance) const {
  const JointVector lower = parameters_.LowerLimits(), upper = parameters_.UpperLimits();
  for (int i = 0; i < kNumJoints; ++i) {
    if (!(q(i) >= lower(i) - tolerance && q(i) <= upper(i) + tolerance)) return false;
  }
  return true;
}

DlsResult Ur10Kinematics::SolveIkDampedLeastSquares(const Eigen::Isometry3d& tool_target,
                                                    const JointVector& seed,
                                                    const DlsOptions& options) const {
  const JointVector lower = parameters_.LowerLimits(), upper = parameters_.UpperLimits();
  const double damping_sq = options.damping * options.damping;

  DlsResult result;
  result.q = seed.cwiseMax(lower).cwiseMin(upper);

  Eigen::Matrix<double, 6, 1> error;
  const auto update_residuals = [&](const JointVector& q) {
    const Eigen::Isometry3d pose = ToolPose(q);
    error.head<3>() = tool_target.translation() - pose.translation();
    error.tail<3>() = OrientationError(tool_target.linear(), pose.linear());
    result.position_residual = error.head<3>().norm();
    result.orientation_residual = error.tail<3>().norm();
    return result.position_residual <= options.position_tolerance &&
           result.orientation_residual <= options.orientation_tolerance;
  };

  if (update_residuals(result.q)) {
    result.converged = true;
    return result;
  }
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    const Jacobian6 jacobian = GeometricJacobian(result.q);
    const Eigen::Matrix<double, 6, 6> damped =
        jacobian * jacobian.transpose() + damping_sq * Eigen::Matrix<double, 6, 6>::Identity();
    JointVector step = jacobian.transpose() * damped.ldlt().solve(error);

    // Scale the whole step (not per joint) so its direction is kept.
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > options.max_step) step *= options.max_step / largest;

    const JointVector next = (result.q + step).cwiseMax(lower).cwiseMin(upper);
    const double actual_step = (next - result.q).cwiseAbs().maxCoeff();
    result.q = next;
    result.iterations = iteration + 1;
    if (update_residuals(result.q)) {
      result.converged = true;
      return result;
    }
    if (actual_step < 1e-15) {
      result.reason = "stalled (joint limit or singularity) before reaching the tolerance";
      return result;
    }
  }
  result.reason = "did not converge within " + std::to_string(options.max_iterations) +
                  " iterations";
  return result;
}

VelocityCheckResult Ur10Kinematics::CheckVelocityLimits(const JointVector& q_from,
                                                        const JointVector& q_to, double duration,
                                                        double peak_to_mean_speed_ratio) const {
  if (!(duration >= 0.0) || !std::isfinite(duration)) {
    throw std::invalid_argument("CheckVelocityLimits: duration must be finite and >= 0");
  }
  if (!(peak_to_mean_speed_ratio >= 1.0)) {
    throw std::invalid_argument("CheckVelocityLimits: peak speed cannot be below mean speed");
  }
  const JointVector limits = parameters_.VelocityLimits();
  const JointVector travel = (q_to - q_from).cwiseAbs();

  VelocityCheckResult result;
  for (int i = 0; i < kNumJoints; ++i) {
    const double joint_minimum = peak_to_mean_speed_ratio * travel(i) / limits(i);
    if (joint_minimum > result.minimum_duration) {
      result.minimum_duration = joint_minimum;
      result.limiting_joint = i;
    }
    if (travel(i) == 0.0) {
      result.peak_velocity(i) = 0.0;
    } else if (duration == 0.0) {
      result.peak_velocity(i) = std::numeric_limits<double>::infinity();
    } else {
      result.peak_velocity(i) = peak_to_mean_speed_ratio * travel(i) / duration;
    }
  }
  // Relative slack so that exactly the minimum duration counts as allowed.
  result.within_limits = duration >= result.minimum_duration * (1.0 - 1e-12);
  return result;
}

}  // namespace liftgym::tactile
