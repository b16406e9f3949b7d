// The tactile cell as its motion primitives see it: one interface, implemented by the Bullet
// simulation (TactileCell) and by the hardware bridge (bridge/cell: UR10 over RTDE, Robotiq over
// Modbus TCP, OptoForce DAQs over UDP), so that probes, slides and lifts run the same code on
// both (the ros2_control idea: read state, write commands, advance one control cycle).
//
// Include as "tactile/cell_hardware.h" with <project>/env on the include path.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "tactile/ur10_kinematics.h"

namespace liftgym::tactile {

/// The three fingers of the Robotiq 3-Finger gripper: A alone on one side, B and C side by side
/// on the other, symmetric about A (the paper's naming).
enum class Finger { kA = 0, kB = 1, kC = 2 };
inline constexpr std::array<Finger, 3> kFingers = {Finger::kA, Finger::kB, Finger::kC};
const char* FingerName(Finger finger);

struct TactileCellConfig;

/// State and commands of the cell, one control cycle at a time. World frame, SI units; the
/// table top is the plane z = 0. Implementations are not thread-safe: one control loop owns one.
class CellHardware {
 public:
  virtual ~CellHardware() = default;

  /// Geometry and timing: config().time_step_s is the control period Step() advances by.
  virtual const TactileCellConfig& config() const = 0;
  virtual const Ur10Kinematics& kinematics() const = 0;

  // --- arm ---
  virtual JointVector ArmJointPositions() const = 0;
  /// Joint position targets the arm tracks from the next cycle on.
  virtual void SetArmJointTargets(const JointVector& q) = 0;
  /// The palm frame (flange) in the world, as measured now.
  virtual Eigen::Isometry3d PalmPose() const = 0;
  /// Joint positions that put the palm at `palm_world` (world frame), on the IK branch closest
  /// to `seed`. kinematics() works in the robot's base frame; this maps through
  /// config().robot_base, so a cell whose base is not the world origin (a real table's height)
  /// moves where the world pose says.
  IkSeededResult SolvePalmIk(const Eigen::Isometry3d& palm_world, const JointVector& seed) const;

  // --- gripper ---
  /// Proximal joint target (rad, 0 = straight down, positive closes) for one finger, and the
  /// largest tip force (N) it may exert, within the gripper's 15-60 N range.
  virtual void SetFingerTarget(Finger finger, double proximal_angle, double max_force_n) = 0;
  /// Pinch mode (distal links parallel to the approach axis) or exploratory mode (finger A
  /// straight, B and C curled out of the way).
  virtual void SetExploratoryMode(bool exploratory) = 0;
  virtual double FingerAngle(Finger finger) const = 0;
  /// The smallest change of a finger's proximal angle the gripper can command (rad): 0 for the
  /// simulation's continuous joints; a real gripper moves in position counts.
  virtual double FingerAngleResolution() const { return 0.0; }
  /// The proximal angle at which a finger's dome vertex reaches the plane |x| = half_gap in the
  /// palm frame (pinch mode geometry, closed form).
  virtual double PinchAngleForGap(Finger finger, double half_gap) const = 0;

  // --- sensing ---
  /// World pose of a dome's sensor frame: origin at the vertex, z along the outward normal.
  virtual Eigen::Isometry3d SensorFrame(Finger finger) const = 0;
  /// Force (N, world frame) on the dome from what it touches, during the last cycle.
  virtual Eigen::Vector3d DomeForceWorld(Finger finger) const = 0;
  /// The fingertip sensor's reading in its sensor frame (pressing gives a positive z), over the
  /// last cycle: a sensor sampling faster than the cycle reports the mean of its samples.
  virtual Eigen::Vector3d DomeForceSensor(Finger finger) const = 0;
  /// The sensor's largest reading (by norm) during the last cycle, sensor frame. A guarded
  /// motion stops on it: a dome nudging a light object may read in single samples of a 1 kHz
  /// stream that a cycle's mean or its last sample miss. The simulation's cycle is one physics
  /// step, whose one reading this is.
  virtual Eigen::Vector3d DomeForceSensorPeak(Finger finger) const { return DomeForceSensor(finger); }

  /// Advances one control cycle (simulation: one physics step; hardware: waits for the next
  /// state package and sends the commands).
  virtual void Step() = 0;
  /// Time (s) since the cell started: simulated time, or the robot controller's clock.
  virtual double time_s() const = 0;
};

}  // namespace liftgym::tactile
