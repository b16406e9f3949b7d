// The digital twin of the tactile cell: the Bullet TactileCell (UR10, Robotiq 3-Finger,
// OptoForce domes) behind the three device protocols, so that the bridge (bridge/cell) runs
// against emulated devices exactly as it would against the real ones:
//  * UR10: RtdeEmulator (externally paced by the twin's simulated clock) and the dashboard
//    server (DashboardEmulator). The twin implements the control script's semantics
//    (liftgym/bridge/ur_control_registers.h, bridge/common/liftgym_control.script) in C++.
//  * Robotiq 3-Finger: RobotiqModbusEmulator in front of tactile::RobotiqGripperController,
//    whose drive moves the simulated fingers (liftgym/bridge/gripper_calibration.h).
//  * OptoForce: one OptoForceUdpEmulator (externally paced) per fingertip, each in front of a
//    tactile::OptoForceSensor DAQ model fed with the cell's dome force every physics step.
//
// Time: one simulation thread steps physics at the cell's 1 ms. Everything a device reports
// follows SIMULATED time (the RTDE timestamp, the RTDE cycle, the DAQ sample instants, the
// gripper's activation and mode-change durations, the 5 s protective-stop rule), and the
// simulated clock is paced against the wall clock by time_scale (1 = real time, 4 = four times
// faster). A machine too slow for the requested scale simply runs slower: the bridge still sees
// a consistent robot.
//
// Robot states (chosen where the UR documentation is silent or the twin simplifies; each is
// reported through RTDE outputs and the dashboard as a UR controller reports it):
//  * At construction the arm is powered, brakes released (robot_mode RUNNING) and the control
//    program is loaded but stopped (script state kNotRunning). The program starts with a
//    dashboard "play", or, with start_program_on_first_input (the default), when the first
//    RTDE input package arrives: the real bridge starts its script once it is sending inputs,
//    because the script's rtde_set_watchdog stops a program whose inputs do not arrive.
//  * Program start arms the robot-side watchdog as the script does (RtdeEmulator::ArmWatchdog
//    on input_int_register_0 at ur::kWatchdogMinFrequencyHz). A trip stops the program: the
//    arm decelerates to a stand-still and the script state reads kNotRunning until "play".
//  * Script cycle (every RTDE cycle: 8 ms CB3, 2 ms e-Series): the script reads the input
//    registers; ControlMode::kServoJoints moves the joint targets toward
//    input_double_register_0..5, each joint at most at its published speed limit (UR10:
//    120 deg/s base and shoulder, 180 deg/s the others; tactile::Ur10Parameters), advanced
//    every physics step; ControlMode::kHold (or any other value) decelerates as
//    stopj(kStopDeceleration) would. output_int_register_0 echoes the sequence number the
//    script acted on, output_int_register_1 the ScriptState. A target that is not finite or
//    lies outside the joint position limits stops the program (kNotRunning) with a text
//    message, as a URScript runtime error does. A stopped or paused program brings the arm to
//    a stand-still at program_stop_deceleration.
//  * InjectProtectiveStop(): safety_mode PROTECTIVE_STOP, safety_status_bits protective stop +
//    stopped due to safety; the arm stops at once and servo targets are ignored; the program is
//    paused. The dashboard's "unlock protective stop" is refused within
//    protective_stop_unlock_delay_s (5 s, the documented rule) of simulated time and then
//    releases it; the program resumes (resume_program_after_unlock; a real controller may wait
//    for "play").
//  * InjectEmergencyStop(): safety_mode ROBOT_EMERGENCY_STOP, the arm stops at once, the
//    program stops, the arm powers off (robot_mode POWER_OFF). Only ReleaseEmergencyStop() (the
//    operator's hand on the button) clears the safety state; then dashboard "power on" (IDLE),
//    "brake release" (RUNNING) and "play".
//
// Thread safety: every public method may be called from any thread. The twin's state sits
// behind one mutex; the emulators are never called while it is held.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "liftgym/bridge/optoforce/optoforce_udp_emulator.h"
#include "liftgym/bridge/robotiq/robotiq_modbus_emulator.h"
#include "liftgym/bridge/rtde/dashboard.h"
#include "liftgym/bridge/rtde/rtde_emulator.h"
#include "tactile/object_description.h"
#include "tactile/optoforce_sensor.h"
#include "tactile/robotiq_gripper_model.h"
#include "tactile/tactile_cell.h"
#include "tactile/tactile_station.h"

namespace liftgym::bridge::twin {

/// Where an object lies on the table: its centre (m, world frame) and its main axis' angle
/// from world +x (rad), as the simulated env's "object_pose" reset option.
struct ObjectPlacement {
  double x = 0.75;
  double y = 0.0;
  double theta = 0.0;
};

/// The range the twin draws object poses from when none is given (the simulated env's: centre
/// x 0.70..0.80 m, y -0.08..0.08 m, theta -0.35..0.35 rad), and which PlaceObject accepts.
struct PlacementRange {
  double x_min = tactile::layout::kObjectXMin, x_max = tactile::layout::kObjectXMax;
  double y_min = tactile::layout::kObjectYMin, y_max = tactile::layout::kObjectYMax;
  double theta_max = tactile::layout::kYawRange;
};

struct DigitalTwinOptions {
  /// The object: a catalogue name ("object01" .. "object12", "tableII_a" ..), unless
  /// object_description is set.
  std::string object = "object01";
  std::optional<tactile::ObjectDescription> object_description;
  /// Where the object lies; drawn from the seed within placement_range when empty.
  std::optional<ObjectPlacement> object_pose;
  PlacementRange placement_range;
  /// Seeds the object pose draws and the three DAQ models (offsets, noise).
  std::uint64_t seed = 0;
  /// Simulated seconds per wall-clock second (> 0, finite).
  double time_scale = 1.0;
  /// false: a CB3 controller (3.15.7, RTDE at 125 Hz); true: e-Series (5.11, 500 Hz).
  bool e_series = false;

  /// Address every emulator binds (loopback by default) and their ports (0 = ephemeral).
  std::string bind_address = "127.0.0.1";
  std::uint16_t rtde_port = 0;
  std::uint16_t dashboard_port = 0;
  std::uint16_t modbus_port = 0;
  /// The DAQs of fingers A, B, C.
  std::array<std::uint16_t, 3> optoforce_ports{0, 0, 0};
  /// Modbus unit id the gripper answers (the Robotiq manual's examples use 2).
  int modbus_unit_id = 2;

  /// The Bullet cell (geometry, solver iterations; time_step_s is the physics step).
  tactile::TactileCellConfig cell;
  /// The DAQ model of each fingertip (initial rate and filter, noise, offset spread). The
  /// DAQs are not zeroed at start-up: the bridge's bias command does that, as on the real cell.
  tactile::OptoForceConfig sensor;
  /// The gripper controller's timing (activation, mode change).
  tactile::RobotiqControllerConfig gripper;
  /// Fingertip path from fully open to fully closed (mm): the drive's speed (mm/s) moves a
  /// finger's travel by speed / finger_travel_mm per second. Chosen, about the 3-Finger's size.
  double finger_travel_mm = 100.0;

  /// See the file comment.
  bool start_program_on_first_input = true;
  double protective_stop_unlock_delay_s = 5.0;
  bool resume_program_after_unlock = true;
  /// Joint deceleration (rad/s^2) of ControlMode::kHold, as the script's stopj(2.0).
  double stop_deceleration = 2.0;
  /// Joint deceleration (rad/s^2) when the program stops or pauses (watchdog, dashboard stop or
  /// pause, a script error). Chosen: UR does not publish it; a base at full speed stops within
  /// about 0.2 s and 0.2 rad.
  double program_stop_deceleration = 10.0;
  /// Simulated seconds the object is left to settle on the table at construction.
  double settle_s = 0.2;
};

/// The ports the emulators listen on (on bind_address).
struct TwinPorts {
  std::uint16_t rtde = 0;
  std::uint16_t dashboard = 0;
  std::uint16_t modbus = 0;
  std::array<std::uint16_t, 3> optoforce{0, 0, 0};  ///< fingers A, B, C
};

/// The robot's state as the twin holds it (what RTDE and the dashboard report).
struct TwinRobotState {
  rtde::RobotMode robot_mode = rtde::RobotMode::kRunning;
  rtde::SafetyMode safety_mode = rtde::SafetyMode::kNormal;
  std::uint32_t safety_status_bits = rtde::kSafetyNormal;
  rtde::ProgramState program_state = rtde::ProgramState::kStopped;
  std::int32_t script_state = 0;    ///< ur::ScriptState
  std::int32_t acted_sequence = 0;  ///< output_int_register_0
  bool emergency_stop_pressed = false;
  std::uint64_t watchdog_trips = 0;
};

/// Ground truth for tests and the operator (never sent to the bridge).
struct TwinTruth {
  double sim_time_s = 0.0;
  std::string object_name;
  /// Object frame (geometric centre, m) and its main axis' angle theta (rad), world frame.
  Eigen::Vector3d object_position = Eigen::Vector3d::Zero();
  double object_theta = 0.0;
  /// World position of the object's centre of mass.
  Eigen::Vector3d com_world = Eigen::Vector3d::Zero();
  /// CoM in the object frame and the CoM feature lambda (x, y, z) of the description.
  Eigen::Vector3d com_object = Eigen::Vector3d::Zero();
  Eigen::Vector3d lambda = Eigen::Vector3d::Zero();
  tactile::JointVector arm_q = tactile::JointVector::Zero();
  /// The joint targets the arm tracks (after the speed limit).
  tactile::JointVector arm_target_q = tactile::JointVector::Zero();
  Eigen::Isometry3d palm_pose = Eigen::Isometry3d::Identity();
  std::array<double, 3> finger_angles{};
  /// What each fingertip sensor truly feels (N, sensor frame): cell.DomeForceSensor.
  std::array<Eigen::Vector3d, 3> dome_force_sensor{};
  /// Each dome's sensor frame in the world, as Bullet has it (cell.SensorFrame).
  std::array<Eigen::Isometry3d, 3> sensor_frame{Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(),
                                                Eigen::Isometry3d::Identity()};
  /// Each DAQ model's episode offset (N), what an unzeroed, unloaded sensor reads.
  std::array<Eigen::Vector3d, 3> sensor_offset{};
  tactile::RobotiqStatus gripper;
  TwinRobotState robot;
  /// Empty while the simulation runs; else why it stopped (the devices then stand still).
  std::string simulation_error;
};

class DigitalTwin {
 public:
  /// Builds the cell and the object, lets it settle, binds every emulator and starts the
  /// simulation thread. kInvalidArgument for bad options (an unknown object, a pose outside
  /// the placement range, a time scale that is not positive), kUnavailable if a port cannot
  /// be bound.
  explicit DigitalTwin(DigitalTwinOptions options = {});
  /// Stops the simulation thread, then every emulator (closing their connections).
  ~DigitalTwin();
  DigitalTwin(const DigitalTwin&) = delete;
  DigitalTwin& operator=(const DigitalTwin&) = delete;

  const DigitalTwinOptions& options() const;
  TwinPorts ports() const;

  /// Simulated time (s) since construction (the RTDE timestamp's clock).
  double sim_time_s() const;
  /// Blocks until the simulated clock reaches time_s; false if the wall-clock timeout passes
  /// first (a safety net for tests).
  bool WaitForSimTime(double time_s, std::chrono::milliseconds timeout) const;

  // --- the operator -------------------------------------------------------------------------
  /// Relocates (or replaces) the object, as an operator putting it down on the table: the old
  /// body leaves the world, the new one lies at rest at `pose` (drawn from the twin's generator
  /// when empty). kInvalidArgument for an unknown name or a pose outside the placement range.
  void PlaceObject(const std::string& catalogue_name, std::optional<ObjectPlacement> pose = {});
  void PlaceObject(const tactile::ObjectDescription& description,
                   std::optional<ObjectPlacement> pose = {});

  // --- fault injection ----------------------------------------------------------------------
  void InjectProtectiveStop();
  void InjectEmergencyStop();
  /// The operator releases the emergency stop button (then power on, brake release, play).
  void ReleaseEmergencyStop();
  /// Sets the gripper's fault byte (tactile::RobotiqGripperController::InjectFault): a major
  /// code (0x0D, 0x0E, 0x0F) stops the gripper until a reset (rACT = 0).
  void InjectGripperFault(std::uint8_t code);
  /// Faults of one fingertip DAQ's UDP stream (drops, reordering, pause = sensor loss, latency).
  void SetSensorFaults(tactile::Finger finger, const optoforce::OptoForceUdpFaults& faults);
  /// Shorthand: pauses (lost = true) or resumes one DAQ's stream, other faults cleared.
  void SetSensorLoss(tactile::Finger finger, bool lost);
  /// Closes every RTDE connection (a cable pull); the program keeps running, so the
  /// robot-side watchdog trips unless the bridge reconnects within 1 / kWatchdogMinFrequencyHz.
  void DropRtdeConnections();

  /// The emulators, for latency injection and statistics.
  rtde::RtdeEmulator& rtde_emulator();
  rtde::DashboardEmulator& dashboard_emulator();
  robotiq::RobotiqModbusEmulator& modbus_emulator();
  optoforce::OptoForceUdpEmulator& optoforce_emulator(tactile::Finger finger);

  // --- truth --------------------------------------------------------------------------------
  TwinTruth Truth() const;
  TwinRobotState RobotState() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// "127.0.0.1:30004".
std::string Endpoint(const std::string& address, std::uint16_t port);

}  // namespace liftgym::bridge::twin
