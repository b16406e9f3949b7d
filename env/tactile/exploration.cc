#include "tactile/exploration.h"

#include <algorithm>
#include <cmath>

namespace liftgym::tactile {

namespace {

// Settling: the vertex counts as still in the palm frame when it moved less than this over the
// window (the fingers' motors hold their targets within microns once there).
constexpr double kStillTolerance = 1e-6;  // m
constexpr int kStillWindowSteps = 10;
constexpr int kMinSettleSteps = 20;
// After a free move the arm's motors still close their last few steps of lag.
constexpr double kArriveWait = 0.1;  // s
// A reading below this is no contact at all (a touching dome reads at least millinewtons).
constexpr double kUntouched = 1e-4;  // N

Eigen::Vector3d HorizontalUnit(const Eigen::Vector3d& v) {
  const Eigen::Vector3d h(v.x(), v.y(), 0.0);
  return h.norm() > 1e-9 ? Eigen::Vector3d(h.normalized()) : Eigen::Vector3d::Zero();
}

Eigen::Isometry3d PalmFromSensor(const CellHardware& cell) {
  return cell.PalmPose().inverse() * cell.SensorFrame(Finger::kA);
}

ExplorationSample SampleNow(const CellHardware& cell, const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& direction) {
  ExplorationSample s;
  s.time_s = cell.time_s();
  s.vertex = cell.SensorFrame(Finger::kA).translation();
  s.travel = (s.vertex - origin).dot(direction);
  s.force = cell.DomeForceSensor(Finger::kA);
  s.peak_force = cell.DomeForceSensorPeak(Finger::kA);
  return s;
}

// Holds the arm where it is now (the real robot's "stop": targets = measured joints).
void StopArm(CellHardware& cell) { cell.SetArmJointTargets(cell.ArmJointPositions()); }

// Commands one physics step of a guarded motion: the palm pose that puts the vertex at
// `vertex`. The IK is seeded with the previous step's solution so the branch never jumps.
bool StepVertexTowards(CellHardware& cell, Primitives& primitives,
                       const Eigen::Isometry3d& palm_from_sensor, const Eigen::Vector3d& vertex,
                       const Eigen::Vector3d& facing, JointVector& seed) {
  const IkSeededResult ik =
      cell.SolvePalmIk(PalmPoseForVertex(palm_from_sensor, vertex, facing), seed);
  if (!ik.ok()) return false;
  seed = *ik.q;
  cell.SetArmJointTargets(seed);
  primitives.Wait(cell.config().time_step_s);  // one step, seen by the primitives' observer
  return true;
}

constexpr double kCurledAtLeast = 1.0;  // rad of proximal angle: B and C out of the way

}  // namespace

Eigen::Isometry3d SettleExploratoryFinger(CellHardware& cell, Primitives& primitives,
                                          double max_wait_s) {
  cell.SetExploratoryMode(true);
  const double dt = cell.config().time_step_s;
  const int max_steps = std::max(kMinSettleSteps, static_cast<int>(std::lround(max_wait_s / dt)));
  std::vector<Eigen::Vector3d> history;
  std::vector<double> curled_angles;  // B + C
  for (int i = 0; i < max_steps; ++i) {
    primitives.Wait(dt);
    history.push_back(PalmFromSensor(cell).translation());
    curled_angles.push_back(cell.FingerAngle(Finger::kB) + cell.FingerAngle(Finger::kC));
    const std::size_t n = history.size();
    if (i + 1 >= kMinSettleSteps && n > kStillWindowSteps) {
      const std::size_t back = n - 1 - kStillWindowSteps;
      // B and C must be curled too: until then they may still swing into the workspace.
      const bool curled = cell.FingerAngle(Finger::kB) >= kCurledAtLeast && cell.FingerAngle(Finger::kC) >= kCurledAtLeast;
      if (curled && (history[n - 1] - history[back]).norm() < kStillTolerance &&
          std::abs(curled_angles[n - 1] - curled_angles[back]) < 1e-4) {
        break;
      }
    }
  }
  return PalmFromSensor(cell);
}

Eigen::Isometry3d PalmPoseForVertex(const Eigen::Isometry3d& palm_from_sensor,
                                    const Eigen::Vector3d& vertex, const Eigen::Vector3d& facing) {
  // Finger A's dome faces palm -x: palm -x along the facing, palm z down.
  const Eigen::Vector3d f = HorizontalUnit(facing);
  Eigen::Matrix3d r;
  r.col(0) = -f;
  r.col(2) = -Eigen::Vector3d::UnitZ();
  r.col(1) = r.col(2).cross(r.col(0));
  Eigen::Isometry3d palm = Eigen::Isometry3d::Identity();
  palm.linear() = r;
  palm.translation() = vertex - r * palm_from_sensor.translation();
  return palm;
}

bool MoveVertexTo(CellHardware& cell, Primitives& primitives, const Eigen::Vector3d& vertex,
                  const Eigen::Vector3d& facing, double speed) {
  const Eigen::Isometry3d palm_from_sensor = SettleExploratoryFinger(cell, primitives);
  if (!primitives.MovePalmLinear(PalmPoseForVertex(palm_from_sensor, vertex, facing), speed)) {
    return false;
  }
  primitives.Wait(kArriveWait);
  return true;
}

ProbeResult Probe(CellHardware& cell, Primitives& primitives, const ProbeRequest& req) {
  ProbeResult result;
  const Eigen::Vector3d direction = req.direction.normalized();
  const Eigen::Vector3d facing = HorizontalUnit(direction);
  if (facing.isZero()) {
    result.reachable = false;
    result.failure = "probe direction has no horizontal part for the dome to face";
    return result;
  }
  if (!MoveVertexTo(cell, primitives, req.start, facing, req.approach_speed)) {
    result.reachable = false;
    result.failure = "starting position out of the arm's reach";
    return result;
  }
  // The finger settled during the move: measure the palm-to-vertex transform at rest.
  const Eigen::Isometry3d palm_from_sensor = SettleExploratoryFinger(cell, primitives);
  const Eigen::Vector3d origin = cell.SensorFrame(Finger::kA).translation();

  const double dt = cell.config().time_step_s;
  const double step = req.speed * dt;
  const int steps = static_cast<int>(std::ceil(req.max_travel / step));
  JointVector seed = cell.ArmJointPositions();
  for (int i = 1; i <= steps; ++i) {
    const double s = std::min(i * step, req.max_travel);
    // The commanded line starts at the requested start; the measured vertex may sit a few
    // microns off it (the arm's tracking), which the samples record as they are.
    if (!StepVertexTowards(cell, primitives, palm_from_sensor, req.start + s * direction, facing, seed)) {
      result.reachable = false;
      result.failure = "probe path leaves the arm's reach";
      break;
    }
    const ExplorationSample sample = SampleNow(cell, origin, direction);
    result.samples.push_back(sample);
    result.travel = sample.travel;
    if (sample.peak_force.norm() > req.contact_threshold) {
      result.contact = true;
      result.contact_vertex = sample.vertex;
      break;
    }
  }
  StopArm(cell);
  if (result.contact) {
    // A step's reading is the impulse that kept the pose before it from overlapping the
    // surface (Bullet finds the contacts of the pose it starts from, speculative ones for gaps
    // that close within the step included), so the dome met the surface at the vertex of the
    // sample before the first nonzero reading, to within a step of travel. Searching back for
    // that reading rather than the threshold crossing also covers slow probes whose first
    // touches read below the threshold.
    result.contact_point = result.contact_vertex;
    const auto& s = result.samples;
    for (std::size_t m = s.size() - 1; m >= 1; --m) {
      if (s[m - 1].peak_force.norm() < kUntouched) {
        result.contact_point = s[m - 1].vertex;
        break;
      }
    }
    result.detection_lag = (result.contact_vertex - result.contact_point).dot(direction);
  }
  return result;
}

SlideResult Slide(CellHardware& cell, Primitives& primitives, const SlideRequest& req) {
  SlideResult result;
  const Eigen::Vector3d press = req.press_direction.normalized();
  // The dome keeps the facing the probe left it with: turning the palm about a touching dome
  // would roll the dome off the contact.
  const Eigen::Vector3d facing = HorizontalUnit(cell.SensorFrame(Finger::kA).linear().col(2));
  if (facing.isZero() || HorizontalUnit(press).isZero()) {
    result.reachable = false;
    result.failure = "the dome or the press direction is not horizontal";
    return result;
  }
  // Slide strictly parallel to the face.
  Eigen::Vector3d along = req.direction - req.direction.dot(press) * press;
  if (along.norm() < 1e-9) {
    result.failure = "slide direction is along the press direction";
    return result;
  }
  along.normalize();

  const Eigen::Isometry3d palm_from_sensor = SettleExploratoryFinger(cell, primitives, 0.2);
  const Eigen::Vector3d origin = cell.SensorFrame(Finger::kA).translation();
  const double dt = cell.config().time_step_s;
  JointVector seed = cell.ArmJointPositions();
  double offset = 0.0;  // pressing depth of the commanded vertex beyond the start (m)
  auto command = [&](double slid) {
    return StepVertexTowards(cell, primitives, palm_from_sensor,
                             origin + slid * along + offset * press, facing, seed);
  };

  // Press until the dome carries the normal force.
  ExplorationSample sample = SampleNow(cell, origin, along);
  const int press_steps = static_cast<int>(std::lround(req.press_timeout_s / dt));
  for (int i = 0; i < press_steps && sample.force.norm() < req.normal_force; ++i) {
    // The pressing law itself, not a fixed speed: a cell that reads its force a few
    // milliseconds late (a real robot's control cycle) sinks the dome by speed x latency past
    // the target before it sees it, and the proportional rate is smallest where that matters.
    const double rate = std::clamp(req.press_gain * (req.normal_force - sample.force.norm()), 0.0,
                                   req.max_press_speed);
    offset = std::min(offset + rate * dt, req.max_press_offset);
    if (!command(0.0)) {
      result.reachable = false;
      result.failure = "pressing pose out of the arm's reach";
      StopArm(cell);
      return result;
    }
    sample = SampleNow(cell, origin, along);
    result.samples.push_back(sample);
  }
  if (sample.force.norm() < req.normal_force) {
    result.failure = "no contact to slide from";
    StopArm(cell);
    return result;
  }
  result.started = true;

  // The vertex of the pose before the latest sample: the pose that sample's force came from.
  Eigen::Vector3d previous_vertex = sample.vertex;
  // Separation must last a few steps and separate_travel of sliding: the dome rides on shear
  // springs, and the start of a slide can make it ring through a brief dip in contact force; on
  // a real cell a late control cycle can lift the dome off for tens of milliseconds, which the
  // pressing law makes up within millimetres. Past a real edge nothing comes back.
  constexpr int kSeparateSteps = 5;
  int below = 0;
  Eigen::Vector3d first_below_vertex = sample.vertex;
  double first_below_travel = 0.0;
  const double step = req.speed * dt;
  const int steps = static_cast<int>(std::ceil(req.max_travel / step));
  for (int i = 1; i <= steps; ++i) {
    // Proportional pressing law on the normal force, rate- and depth-limited.
    const double rate = std::clamp(req.press_gain * (req.normal_force - sample.force.z()),
                                   -req.max_press_speed, req.max_press_speed);
    offset = std::clamp(offset + rate * dt, -req.max_press_offset, req.max_press_offset);
    if (!command(std::min(i * step, req.max_travel))) {
      result.reachable = false;
      result.failure = "slide path leaves the arm's reach";
      break;
    }
    const Eigen::Vector3d vertex_before = sample.vertex;
    sample = SampleNow(cell, origin, along);
    result.samples.push_back(sample);
    result.travel = sample.travel;
    if (sample.force.norm() < req.separate_threshold) {
      if (below++ == 0) {
        first_below_vertex = vertex_before;
        first_below_travel = sample.travel;
      }
      if (below >= kSeparateSteps && sample.travel - first_below_travel >= req.separate_travel) {
        result.separated = true;
        previous_vertex = first_below_vertex;
        break;
      }
    } else {
      below = 0;
      previous_vertex = vertex_before;
    }
  }
  if (!result.separated && result.reachable && below >= kSeparateSteps) {
    // Off the face at the end of the travel, with less than separate_travel to confirm it.
    result.separated = true;
    previous_vertex = first_below_vertex;
  }
  StopArm(cell);
  // No correction for the dome's radius. Past a sharp edge a quasi-static sphere would keep
  // touching until its centre is a radius from the edge, sqrt(2 r delta) ~ 1.2 mm beyond it for
  // 0.2 N on a 10 mm dome; in this cell the contact's damping lets the force fall to zero
  // earlier, and the object's box has edges rounded by its 1 mm collision margin, where the
  // dome starts to roll 1 mm before the nominal edge. Measured against the true edges
  // (tests/tactile/exploration_test.cc) the raw point is within about 0.7 mm for 10-40 mm/s and
  // 0.15-0.3 N, while the sharp-edge correction moves it 1-1.8 mm to the wrong side.
  result.separate_point = previous_vertex;
  return result;
}

std::optional<VerticalFace> FaceFromContacts(const Eigen::Vector3d& first,
                                             const Eigen::Vector3d& second,
                                             const Eigen::Vector3d& probe_direction) {
  const Eigen::Vector3d line(second.x() - first.x(), second.y() - first.y(), 0.0);
  if (line.norm() < 1e-3) return std::nullopt;
  VerticalFace face;
  face.point = 0.5 * (first + second);
  face.normal = line.normalized().cross(Eigen::Vector3d::UnitZ());
  if (face.normal.dot(probe_direction) > 0) face.normal = -face.normal;
  return face;
}

Edge VerticalEdgeAt(const VerticalFace& face, const Eigen::Vector3d& separate_point) {
  return {face.Project(separate_point), Eigen::Vector3d::UnitZ()};
}

Edge HorizontalEdgeAt(const VerticalFace& face, const Eigen::Vector3d& separate_point) {
  return {face.Project(separate_point), face.Along()};
}

Eigen::Vector3d EdgeCorner(const Edge& a, const Edge& b) {
  // Closest points of the two lines; the corner is their midpoint.
  const Eigen::Vector3d w = a.point - b.point;
  const double ab = a.direction.dot(b.direction);
  const double denom = 1.0 - ab * ab;
  if (denom < 1e-12) return 0.5 * (a.point + b.point);
  const double ta = (ab * b.direction.dot(w) - a.direction.dot(w)) / denom;
  const double tb = (b.direction.dot(w) - ab * a.direction.dot(w)) / denom;
  return 0.5 * ((a.point + ta * a.direction) + (b.point + tb * b.direction));
}

}  // namespace liftgym::tactile
