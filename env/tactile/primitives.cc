#include "tactile/primitives.h"

#include <algorithm>
#include <cmath>

namespace liftgym::tactile {

namespace {
constexpr double kApproachClearance = 0.06;  // m above the grasp pose
constexpr double kOpenClearance = 0.012;     // m between an open fingertip and the face
constexpr double kTravelSpeed = 0.25;        // m/s for moves in free space
constexpr double kCloseTimeout = 3.0;        // s
constexpr double kSettle = 0.1;              // s after closing, before lifting
constexpr int kUnloadRounds = 10;
constexpr double kUnloadTolerance = 0.05;    // N of weight the fingertips may carry at lift start
constexpr double kFastPhaseFraction = 0.6;   // of the grasp force, closing at full speed
constexpr double kOpenTimeout = 3.0;          // s to wait for the fingers to open before descending
constexpr double kOpenAngleTolerance = 0.05;  // rad: open enough
constexpr double kSettleStep = 0.02;         // s: a few dome time constants (c / k = 10 ms)
constexpr int kSettleRounds = 60;
constexpr double kForceTolerance = 0.03;     // settled within 3% below the grasp force
constexpr double kMinFineTravel = 2e-6;      // m of vertex travel per fine step
}  // namespace

Eigen::Isometry3d Primitives::PalmDown(const Eigen::Vector2d& xy, double theta, double z) {
  // Palm z points down; palm y (the B-C line) along the object's axis; x across the grasp.
  const Eigen::Vector3d axis(std::cos(theta), std::sin(theta), 0.0);
  const Eigen::Vector3d down(0, 0, -1);
  Eigen::Matrix3d r;
  r.col(1) = axis;
  r.col(2) = down;
  r.col(0) = axis.cross(down);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = r;
  pose.translation() = Eigen::Vector3d(xy.x(), xy.y(), z);
  return pose;
}

double Primitives::PalmHeightForGrasp(double grasp_height, double half_width) const {
  const GripperGeometry& g = cell_.config().gripper;
  const double theta = cell_.PinchAngleForGap(Finger::kA, half_width);
  const double depth = g.finger_base_z + g.proximal_length * std::cos(theta) + g.distal_length -
                       g.dome_radius;
  return grasp_height + depth;
}

void Primitives::Step() {
  cell_.Step();
  if (observer_) observer_();
}

void Primitives::Wait(double seconds) {
  const int n = static_cast<int>(std::lround(seconds / cell_.config().time_step_s));
  for (int i = 0; i < n; ++i) Step();
}

bool Primitives::MovePalmLinear(const Eigen::Isometry3d& target, double speed) {
  const Eigen::Isometry3d start = cell_.PalmPose();
  const double distance = (target.translation() - start.translation()).norm();
  const double angle = Eigen::AngleAxisd(start.linear().transpose() * target.linear()).angle();
  const double dt = cell_.config().time_step_s;
  // Minimum-jerk timing: no velocity step at start or stop, whose jolt the fingertip sensors
  // would read as a transient. Peak speed 1.875 x the mean; mean speed `speed`, rotation at
  // most 1 rad/s on average.
  const double duration = std::max({distance / speed, angle / 1.0, dt});
  const int n = static_cast<int>(std::ceil(duration / dt));
  const Eigen::Quaterniond q0(start.linear()), q1(target.linear());
  std::vector<JointVector> path;
  path.reserve(static_cast<std::size_t>(n));
  JointVector seed = cell_.ArmJointPositions();
  for (int i = 1; i <= n; ++i) {
    const double tau = static_cast<double>(i) / n;
    const double s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = q0.slerp(s, q1).toRotationMatrix();
    pose.translation() = start.translation() + s * (target.translation() - start.translation());
    const IkSeededResult ik = cell_.SolvePalmIk(pose, seed);
    if (!ik.ok()) return false;
    seed = *ik.q;
    path.push_back(seed);
  }
  for (const JointVector& q : path) {
    cell_.SetArmJointTargets(q);
    Step();
  }
  return true;
}

ForceSample Primitives::Sample() const {
  ForceSample s;
  s.time_s = cell_.time_s();
  for (Finger f : kFingers) {
    const auto k = static_cast<std::size_t>(f);
    s.on_object_world[k] = -cell_.DomeForceWorld(f);
    s.sensor[k] = cell_.DomeForceSensor(f);
  }
  return s;
}

LiftResult Primitives::Lift(const LiftRequest& req) {
  LiftResult result;
  const GripperGeometry& g = cell_.config().gripper;
  const double palm_z = PalmHeightForGrasp(req.grasp_height, req.half_width);
  const Eigen::Isometry3d grasp = PalmDown(req.grasp_xy, req.axis_theta, palm_z);
  Eigen::Isometry3d above = grasp;
  above.translation().z() += kApproachClearance;
  Eigen::Isometry3d lifted = grasp;
  lifted.translation().z() += req.lift_height;

  // Open wide enough to clear the object, then approach from above.
  std::array<double, 3> angle{};
  for (Finger f : kFingers) {
    angle[static_cast<std::size_t>(f)] = cell_.PinchAngleForGap(f, req.half_width + kOpenClearance);
    cell_.SetFingerTarget(f, angle[static_cast<std::size_t>(f)], 15.0);
  }
  cell_.SetExploratoryMode(false);
  if (!MovePalmLinear(above, kTravelSpeed)) {
    result.reachable = false;
    result.failure = "grasp pose out of the arm's reach";
    return result;
  }
  // A real gripper changes mode and opens its fingers over a second or so; descend only once
  // they are open (in simulation they already are).
  for (double t = 0; t < kOpenTimeout; t += cell_.config().time_step_s) {
    bool open = true;
    for (Finger f : kFingers) {
      open &= cell_.FingerAngle(f) <= angle[static_cast<std::size_t>(f)] + kOpenAngleTolerance;
    }
    if (open) break;
    Step();
  }
  if (!MovePalmLinear(grasp, req.lift_speed)) {
    result.reachable = false;
    result.failure = "grasp pose out of the arm's reach";
    return result;
  }

  // Close by position until the sensors read the grasp force: A carries the whole force, B and
  // C half each (A opposes both). B and C move as one mirrored pair, as the gripper drives them
  // in pinch mode: closing them separately would lock different shear into their contacts
  // (Bullet's friction has no shear compliance), which skews the lifting forces they record.
  // The domes are viscoelastic, so a force read while closing includes the damping term c v;
  // the fast phase stops short and a step-and-settle phase then adds small position steps
  // until the settled force is reached.
  const double dt = cell_.config().time_step_s;
  struct Group {
    std::vector<Finger> fingers;
    double target;
    double angle;
  };
  std::array<Group, 2> groups = {
      Group{{Finger::kA}, req.grasp_force, angle[0]},
      Group{{Finger::kB, Finger::kC}, req.grasp_force / 2, std::min(angle[1], angle[2])}};
  auto force = [&](const Group& group) {
    double sum = 0;
    for (Finger f : group.fingers) sum += cell_.DomeForceSensor(f).z();
    return sum / static_cast<double>(group.fingers.size());
  };
  auto command = [&](Group& group, double new_angle) {
    group.angle = std::min(new_angle, g.proximal_upper);
    for (Finger f : group.fingers) cell_.SetFingerTarget(f, group.angle, 60.0);
  };
  std::array<bool, 2> done{};
  const double dtheta = req.close_speed * dt / g.proximal_length;
  for (double t = 0; t < kCloseTimeout && !(done[0] && done[1]); t += dt) {
    for (std::size_t k = 0; k < groups.size(); ++k) {
      if (done[k]) continue;
      if (force(groups[k]) >= kFastPhaseFraction * groups[k].target ||
          groups[k].angle >= g.proximal_upper) {
        done[k] = true;
        continue;
      }
      command(groups[k], groups[k].angle + dtheta);
    }
    Step();
  }
  const double stiffness = cell_.config().dome.stiffness;  // an upper bound on the contact's
  bool settled = false;
  for (int round = 0; round < kSettleRounds && !settled; ++round) {
    Wait(kSettleStep);
    settled = true;
    for (Group& group : groups) {
      const double missing = group.target - force(group);
      const double tolerance = kForceTolerance * group.target;
      // A gripper that moves in position counts (a real one: a count swings the tip about
      // 0.4 mm, several newtons through a dome) cannot land on the target: it settles at or
      // above it, as the paper raises a grasp by closing further, within one count's force.
      // The simulation's continuous joints settle within the tolerance either side.
      const double count_travel = cell_.FingerAngleResolution() * g.proximal_length;
      const double count_force = stiffness * count_travel;
      if (missing <= tolerance && -missing <= std::max(tolerance, count_force)) continue;
      settled = false;
      // Vertex travel for the missing (or excess: the closing impact on a stiff dome
      // overshoots) force through the dome alone: never more than needed, since an object in
      // series only makes the contact softer; at least one count. Backing off by the excess
      // leaves at least the target, the dome alone being the stiffest path.
      const double travel = std::copysign(
          std::max({std::abs(missing) / stiffness, kMinFineTravel, count_travel}), missing);
      command(group, group.angle + travel / g.proximal_length);
    }
  }
  result.contact = settled;
  if (!result.contact) result.failure = "fingers did not reach the grasp force";
  Wait(kSettle);
  // Squeezing in pinch mode raises the fingertips a little (the proximal links swing up as they
  // close), so the domes' shear springs end up carrying part of the weight before the lift.
  // Lower the palm until the sensed lifting forces are back near zero, so the lift starts from
  // the table carrying the object, as it would if the fingertips had closed horizontally.
  const double shear = cell_.config().dome.shear_stiffness;
  for (int round = 0; round < kUnloadRounds && shear > 0; ++round) {
    double carried = 0;
    for (Finger f : kFingers) carried += -cell_.DomeForceWorld(f).z();
    if (carried < kUnloadTolerance) break;
    Eigen::Isometry3d lower = cell_.PalmPose();
    lower.translation().z() -= carried / (3 * shear);
    MovePalmLinear(lower, req.lift_speed);
    Wait(kSettleStep);
  }

  const btVector3 start = truth_object_ ? truth_object_->getCenterOfMassPosition() : btVector3(0, 0, 0);
  // Lift and hold, recording every step.
  auto record = [&] { result.lift_samples.push_back(Sample()); };
  const auto previous = observer_;
  observer_ = [&] {
    if (previous) previous();
    record();
  };
  MovePalmLinear(lifted, req.lift_speed);
  Wait(req.hold_s);
  observer_ = previous;

  const int hold_steps = static_cast<int>(std::lround(req.hold_s / dt));
  for (int i = 0; i < hold_steps && i < static_cast<int>(result.lift_samples.size()); ++i) {
    const ForceSample& s = result.lift_samples[result.lift_samples.size() - 1 - static_cast<std::size_t>(i)];
    for (std::size_t k = 0; k < 3; ++k) result.normal_force[k] += s.sensor[k].z() / hold_steps;
  }
  if (truth_object_) {
    const btVector3 end = truth_object_->getCenterOfMassPosition();
    result.object_rise = end.z() - start.z();
    const btVector3 up = truth_object_->getWorldTransform().getBasis().getColumn(2);
    result.object_tilt = std::acos(std::clamp(static_cast<double>(up.z()), -1.0, 1.0));
  }
  result.reached_height = result.object_rise >= 0.8 * req.lift_height;

  // Set down, release, retreat.
  MovePalmLinear(grasp, req.lift_speed);
  for (Finger f : kFingers) {
    cell_.SetFingerTarget(f, cell_.PinchAngleForGap(f, req.half_width + kOpenClearance), 15.0);
  }
  Wait(0.3);
  MovePalmLinear(above, kTravelSpeed);
  return result;
}

}  // namespace liftgym::tactile
