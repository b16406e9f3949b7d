// HardwareCell: the tactile cell's CellHardware interface on the real devices (UR10 over RTDE,
// Robotiq 3-Finger over Modbus TCP, three OptoForce DAQs over UDP), with the safety layer of
// safety.h between the caller and the devices and every command and safety transition in a
// replayable log (safety_log.h). The motion primitives (tactile/primitives.h, exploration.h) run
// on it unchanged.
//
// One control cycle (Step()):
//  1. refuse if a fault is latched; check the devices (may latch one);
//  2. send one RTDE input package: input_int_register_0 = sequence + 1, input_int_register_1 =
//     the mode (servo while the caller sets targets, else hold), input_double_register_0..5 = the
//     joint targets after the safety filter (ur_control_registers.h);
//  3. hand the gripper command to the gripper thread if it changed (that thread writes it, then
//     checks the position-request echo on its next status reads, without blocking the cycle);
//  4. wait for the next RTDE state package; take the newest sample of each fingertip sensor;
//  5. check the devices again.
// config().time_step_s is the control period (1 / control_rate_hz); time_s() is the controller's
// RTDE timestamp since Connect().
//
// Threads: besides the device clients' own receive threads, a keepalive thread sends hold
// packages while the arm is not servoing (so that the robot-side watchdog, which stops the
// program when packages stop, only trips when the bridge itself is gone), trips the step watchdog
// (servoing, but no Step() for safety.step_watchdog_s: the arm holds, and the next Step() resumes
// from where the arm stopped), and latches faults as they appear between steps; a gripper thread
// owns the Modbus client. The CellHardware methods, Connect(), Disconnect() and Recover() belong
// to one control thread (as CellHardware says); status(), fault() and connected() may be called
// from any thread.
//
// Frames and signs (the simulation's, tactile_cell.h): PalmPose = robot_base * FK(actual_q)
// (flange = palm frame); SensorFrame = PalmPose * GripperKinematics(measured finger angle,
// mode) * the configured correction; DomeForceSensor = the OptoForce reading (N, sensor frame;
// pressing gives +z); DomeForceWorld = -(world_R_sensor * reading), the force on the dome from
// what it touches, so that TactileCell's DomeForceSensor = -(R^T * DomeForceWorld) holds here too.
// The motion primitives hand world poses to kinematics(), which works in the robot base frame:
// as in the simulation, that assumes calibration.robot_base = identity.
//
// Faults (safety.h) end the episode: the Step() or command that meets one throws kAborted naming
// it, the arm holds, and everything motion-related stays refused until Recover(operator) (logged)
// has cleared it. The gripper is not commanded further while a fault is latched (it keeps its
// last command, so a held object is not dropped).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "liftgym/bridge/cell/cell_config.h"
#include "liftgym/bridge/cell/gripper_kinematics.h"
#include "liftgym/bridge/cell/safety.h"
#include "tactile/cell_hardware.h"
#include "tactile/optoforce_sensor.h"
#include "tactile/robotiq_gripper_model.h"
#include "tactile/tactile_cell.h"

namespace liftgym::bridge::cell {

/// A snapshot for the server and for tests.
struct HardwareCellStatus {
  bool connected = false;
  /// The arm follows the targets (false: it holds).
  bool servoing = false;
  std::optional<SafetyFault> fault;
  /// The sequence number of the last RTDE input package sent.
  std::int32_t last_sequence = 0;
  std::uint64_t watchdog_trips = 0;
  /// RTDE state packages received since Connect() (reconnects included).
  std::uint64_t state_packages = 0;
  /// The gripper's status as last read by the gripper thread.
  std::optional<tactile::RobotiqStatus> gripper;
  /// Position-request echoes checked and found right.
  std::uint64_t gripper_echoes_checked = 0;
};

class HardwareCell final : public tactile::CellHardware {
 public:
  /// Validates the config (kInvalidArgument naming the key) and opens the safety log
  /// (kUnavailable if it cannot). Connects to nothing yet.
  explicit HardwareCell(const CellConfig& config);
  /// Disconnect().
  ~HardwareCell() override;
  HardwareCell(const HardwareCell&) = delete;
  HardwareCell& operator=(const HardwareCell&) = delete;

  /// Connects to every device: RTDE (recipes below), starts the keepalive (hold packages), starts
  /// the program through the dashboard if robot.play_program_on_connect and waits for the control
  /// script; connects to the gripper, activates it and sets pinch mode with the fingers open;
  /// starts and biases (zeroes) the three fingertip sensors. Outputs: timestamp, actual_q,
  /// actual_qd, actual_TCP_pose, robot_mode, safety_mode, safety_status_bits, runtime_state,
  /// output_int_register_0/1; inputs: input_int_register_0/1, input_double_register_0..5.
  /// Throws (and leaves everything disconnected) when a device cannot be reached (kUnavailable),
  /// does not answer (kDeadlineExceeded), or refuses (kFailedPrecondition: e.g. RTDE inputs in
  /// use, a rate the controller cannot give). A device that is reached but in a fault state (a
  /// protective stop, a gripper fault, a script that does not run) does not make Connect() throw:
  /// the fault is latched, and Recover() deals with it. kFailedPrecondition if already connected.
  void Connect();
  /// Holds the arm, stops the threads and the sensor streams, closes every connection. The
  /// robot-side watchdog then stops the program. A latched fault stays latched. Idempotent.
  void Disconnect();
  bool connected() const;

  /// The id of the client whose commands follow (the server sets it); it goes into the log.
  void set_client_id(const std::string& client_id);
  std::string client_id() const;

  /// The latched fault, if any.
  std::optional<SafetyFault> fault() const;
  /// The operator's explicit recovery, logged with their name. Clears whatever is wrong now, not
  /// only the latched fault: reconnects RTDE if it was lost; unlocks a protective stop through
  /// the dashboard server; starts the program again (dashboard play) if it stopped; resets a
  /// faulted gripper (ResetFaults, then the current mode with the fingers open); restarts lost
  /// sensor streams (without re-biasing: the fingers may be loaded). Then it checks everything
  /// again and only then clears the fault; the arm holds until new targets arrive. An emergency
  /// stop, safeguard stop or robot fault must be cleared at the robot first: kFailedPrecondition
  /// says so and the fault stays latched. No-op (logged) when nothing is latched.
  void Recover(const std::string& operator_name);
  /// Stops servoing: the arm holds until the next SetArmJointTargets(). Logged with the reason.
  void Hold(const std::string& reason);
  /// Zeroes (biases) the three fingertip sensors, which must touch nothing: the episode's
  /// zero, as the simulated DAQs are zeroed at reset. kAborted while a fault is latched;
  /// kUnavailable naming the sensor whose stream does not come back. Logged with the reason.
  void ZeroSensors(const std::string& reason);
  /// An extra factor in (0, 1] on the joint speed limits (e.g. slow hardware resets). Logged.
  void SetSpeedScale(double scale);

  HardwareCellStatus status() const;
  const CellConfig& cell_config() const;
  const GripperKinematics& gripper_kinematics() const;
  /// The measured joint speeds (rad/s) of the last state package.
  JointVector ArmJointVelocities() const;

  // --- tactile::CellHardware ---
  const tactile::TactileCellConfig& config() const override;
  const tactile::Ur10Kinematics& kinematics() const override;
  tactile::JointVector ArmJointPositions() const override;
  /// Refused (kInvalidArgument, logged) per safety.h; kAborted while a fault is latched;
  /// kFailedPrecondition when not connected. Takes effect at the next Step().
  void SetArmJointTargets(const tactile::JointVector& q) override;
  Eigen::Isometry3d PalmPose() const override;
  /// Non-finite values refused, force and angle clamped (safety.h); sent at the next Step().
  void SetFingerTarget(tactile::Finger finger, double proximal_angle, double max_force_n) override;
  /// Exploratory: basic mode, A straight (angle 0), B and C closed (curled away), at the highest
  /// allowed force, as the simulation does. Pinch: pinch mode, the finger targets as set.
  void SetExploratoryMode(bool exploratory) override;
  /// From the gripper's position count (gPOx), through gripper_calibration.h.
  double FingerAngle(tactile::Finger finger) const override;
  /// One pinch-mode position count (gripper_calibration.h: full travel at count 177).
  double FingerAngleResolution() const override;
  double PinchAngleForGap(tactile::Finger finger, double half_gap) const override;
  Eigen::Isometry3d SensorFrame(tactile::Finger finger) const override;
  Eigen::Vector3d DomeForceWorld(tactile::Finger finger) const override;
  /// The mean of the DAQ samples received during the last cycle (the newest sample if none).
  Eigen::Vector3d DomeForceSensor(tactile::Finger finger) const override;
  /// The largest of those samples by norm.
  Eigen::Vector3d DomeForceSensorPeak(tactile::Finger finger) const override;
  /// Every DAQ sample the last Step() (or Connect/Recover) took from the stream, in counter
  /// order: the full-rate stream, stamped in time_s() from the DAQ's sample counter at its rate
  /// (anchored to when datagrams arrive, never after one did), strictly increasing. counter is
  /// the DAQ's sample counter; counts are not transmitted (zero).
  const std::vector<tactile::OptoForceSample>& LastCycleSamples(tactile::Finger finger) const;
  /// Counts the takes from the streams: LastCycleSamples changes when it does.
  std::uint64_t sensor_cycle() const;
  void Step() override;
  double time_s() const override;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace liftgym::bridge::cell
