// Robotiq 3-Finger adaptive gripper at register level: the command (robot output) and status
// (robot input) registers with their byte packing, the driver's unit conversions, and a small
// model of the gripper's controller that turns commands plus the simulated fingers' state into
// status registers. Used to drive the simulated gripper and to emulate the real one over Modbus.
//
// Include as "tactile/robotiq_gripper_model.h" with <project>/env on the include path.
// Standard library only; independent of Bullet.
//
// Register layout (/work/shared/reference/hardware.md; the Robotiq manual agrees):
//  * Command: 15 bytes written from register 0 (function 16); two bytes per register, high byte
//    first, so register k = byte 2k << 8 | byte 2k+1 and the 16th byte is padding.
//    Byte 0: rACT bit 0, rMOD bits 1-2, rGTO bit 3, rATR bit 4. Byte 1: rGLV bit 0, rICF bit 2,
//    rICS bit 3. Byte 2: reserved. Bytes 3-14: position, speed, force of A, B, C, scissor.
//  * Status: 8 input registers (function 4) = 16 bytes. Byte 0: gACT bit 0, gMOD bits 1-2,
//    gGTO bit 3, gIMC bits 4-5, gSTA bits 6-7. Byte 1: gDTA bits 0-1, gDTB 2-3, gDTC 4-5,
//    gDTS 6-7. Byte 2: gFLT. Bytes 3-14: position request echo, position, current of A, B, C,
//    scissor. Byte 15: reserved.
//  Reserved bits and bytes are packed as 0 and ignored when unpacked.
//
// Published figures used here (hardware.md): speed = 22 + count / 2.94 mm/s, force =
// 15 + count / 5.7 N (the ROS driver's scaling); pinch mode reaches full finger travel at
// position count 177; activation is "write 0x0100, poll until status reads 0x31".
// From the Robotiq manual, not in hardware.md: the meanings of gIMC, gSTA, gDTx, and the fault
// codes (RobotiqFault). Chosen, not published: the controller's activation and mode-change
// durations, the at-position tolerance, and the scissor positions per mode (see
// RobotiqControllerConfig).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace liftgym::tactile {

/// Grasping mode (rMOD / gMOD).
enum class GripperMode : std::uint8_t { kBasic = 0, kPinch = 1, kWide = 2, kScissor = 3 };

/// Index of each actuator in the per-actuator arrays, in register order.
enum class GripperActuator : std::size_t { kFingerA = 0, kFingerB = 1, kFingerC = 2, kScissor = 3 };
inline constexpr std::size_t kGripperActuatorCount = 4;
constexpr std::size_t ActuatorIndex(GripperActuator a) { return static_cast<std::size_t>(a); }

/// gIMC: initialisation and mode-change status.
enum class GripperInitStatus : std::uint8_t {
  kReset = 0,         ///< in reset or automatic release (see the fault byte if activated)
  kActivating = 1,    ///< activation in progress
  kChangingMode = 2,  ///< mode change in progress
  kReady = 3,         ///< activation and mode change complete
};

/// gSTA: motion status of fingers A, B and C (only meaningful while gGTO = 1).
enum class GripperMotionStatus : std::uint8_t {
  kMoving = 0,            ///< in motion towards the requested position
  kSomeStoppedEarly = 1,  ///< stopped; one or two fingers before the requested position
  kAllStoppedEarly = 2,   ///< stopped; all fingers before the requested position
  kAllAtRequest = 3,      ///< stopped; all fingers at the requested position
};

/// gDTA / gDTB / gDTC / gDTS: object detection per actuator (only meaningful while gGTO = 1).
enum class GripperObjectStatus : std::uint8_t {
  kMoving = 0,               ///< in motion
  kContactWhileOpening = 1,  ///< stopped by a contact while opening
  kContactWhileClosing = 2,  ///< stopped by a contact while closing
  kAtRequest = 3,            ///< at the requested position
};

/// gFLT codes, as the Robotiq 3-Finger manual lists them (not in hardware.md).
namespace robotiq_fault {
inline constexpr std::uint8_t kNone = 0x00;
/// Action delayed: activation (re-activation) must complete first. Minor.
inline constexpr std::uint8_t kActivationPending = 0x05;
/// Action delayed: mode change must complete first. Minor.
inline constexpr std::uint8_t kModeChangePending = 0x06;
/// The activation bit must be set prior to the action. Minor.
inline constexpr std::uint8_t kNotActivated = 0x07;
/// Communication chip not ready (booting). Minor.
inline constexpr std::uint8_t kCommunicationNotReady = 0x09;
/// Mode change: interference on the scissor for less than 20 s. Minor.
inline constexpr std::uint8_t kScissorInterferenceMinor = 0x0A;
/// Automatic release in progress. Minor.
inline constexpr std::uint8_t kAutomaticReleaseInProgress = 0x0B;
/// Activation fault: interference or another error. Major (reset needed).
inline constexpr std::uint8_t kActivationFault = 0x0D;
/// Mode change fault: interference on the scissor for more than 20 s. Major.
inline constexpr std::uint8_t kModeChangeFault = 0x0E;
/// Automatic release completed: reset and activation required. Major.
inline constexpr std::uint8_t kAutomaticReleaseCompleted = 0x0F;
}  // namespace robotiq_fault

/// True for faults that stop the gripper until a reset (rACT 0, then 1): 0x0D, 0x0E, 0x0F.
bool IsMajorRobotiqFault(std::uint8_t code);

/// Position, speed and force request bytes of one actuator (rPRx, rSPx, rFRx), 0-255 each.
struct GripperActuatorRequest {
  std::uint8_t position = 0;  ///< 0 fully open .. 255 fully closed
  std::uint8_t speed = 0;     ///< see SpeedCountToMmPerS
  std::uint8_t force = 0;     ///< see ForceCountToNewton
  bool operator==(const GripperActuatorRequest&) const = default;
};

/// The command (robot output) registers.
struct RobotiqCommand {
  bool activate = false;                    ///< rACT: 0 reset, 1 activate
  GripperMode mode = GripperMode::kBasic;   ///< rMOD
  bool go_to = false;                       ///< rGTO: 1 go to the requested position, 0 stop
  bool automatic_release = false;           ///< rATR: emergency release (open all fingers)
  bool glove_mode = false;                  ///< rGLV
  bool individual_finger_control = false;   ///< rICF: B and C use their own requests
  bool individual_scissor_control = false;  ///< rICS: the scissor uses its own request
  /// Requests of fingers A, B, C and the scissor (index with GripperActuator).
  std::array<GripperActuatorRequest, kGripperActuatorCount> actuators{};
  bool operator==(const RobotiqCommand&) const = default;
};

/// Status bytes of one actuator.
struct GripperActuatorStatus {
  std::uint8_t position_request_echo = 0;  ///< gPRx
  std::uint8_t position = 0;               ///< gPOx: 0 fully open .. 255 fully closed
  std::uint8_t current = 0;                ///< gCUx: raw current reading
  bool operator==(const GripperActuatorStatus&) const = default;
};

/// The status (robot input) registers.
struct RobotiqStatus {
  bool activated = false;                                            ///< gACT: echo of rACT
  GripperMode mode = GripperMode::kBasic;                            ///< gMOD
  bool going_to = false;                                             ///< gGTO
  GripperInitStatus init_status = GripperInitStatus::kReset;         ///< gIMC
  GripperMotionStatus motion_status = GripperMotionStatus::kMoving;  ///< gSTA
  /// gDTA, gDTB, gDTC, gDTS.
  std::array<GripperObjectStatus, kGripperActuatorCount> object_status{};
  std::uint8_t fault = robotiq_fault::kNone;  ///< gFLT
  std::array<GripperActuatorStatus, kGripperActuatorCount> actuators{};
  bool operator==(const RobotiqStatus&) const = default;
};

inline constexpr std::size_t kRobotiqCommandBytes = 15;
inline constexpr std::size_t kRobotiqStatusBytes = 16;
inline constexpr std::size_t kRobotiqRegisterCount = 8;

using RobotiqCommandBytes = std::array<std::uint8_t, kRobotiqCommandBytes>;
using RobotiqStatusBytes = std::array<std::uint8_t, kRobotiqStatusBytes>;
using RobotiqRegisters = std::array<std::uint16_t, kRobotiqRegisterCount>;

/// Command -> the 15 output bytes.
RobotiqCommandBytes PackCommandBytes(const RobotiqCommand& command);
/// The output bytes -> command. Accepts 15 bytes, or 16 with the padding byte. Reserved bits
/// are ignored. Throws kInvalidArgument for any other length.
RobotiqCommand UnpackCommandBytes(std::span<const std::uint8_t> bytes);
/// Command -> the 8 output registers (register 0 = 0x0100 for a plain activation request).
RobotiqRegisters PackCommandRegisters(const RobotiqCommand& command);
/// The 8 output registers -> command. Throws kInvalidArgument unless 8 registers are given.
RobotiqCommand UnpackCommandRegisters(std::span<const std::uint16_t> registers);

/// Status -> the 16 input bytes.
RobotiqStatusBytes PackStatusBytes(const RobotiqStatus& status);
/// The input bytes -> status. Accepts 15 or 16 bytes; throws kInvalidArgument otherwise.
RobotiqStatus UnpackStatusBytes(std::span<const std::uint8_t> bytes);
/// Status -> the 8 input registers (register 0 = 0x3100 after activation in basic mode).
RobotiqRegisters PackStatusRegisters(const RobotiqStatus& status);
/// The 8 input registers -> status. Throws kInvalidArgument unless 8 registers are given.
RobotiqStatus UnpackStatusRegisters(std::span<const std::uint16_t> registers);

/// Registers -> bytes, high byte first (2 bytes per register).
std::array<std::uint8_t, 2 * kRobotiqRegisterCount> RegistersToBytes(const RobotiqRegisters& r);
/// Bytes -> registers, high byte first; a missing last byte counts as 0. Throws
/// kInvalidArgument for more than 16 bytes.
RobotiqRegisters BytesToRegisters(std::span<const std::uint8_t> bytes);

/// Speed request count -> finger speed (mm/s): 22 + count / 2.94 (22 .. 108.7 mm/s).
double SpeedCountToMmPerS(std::uint8_t count);
/// Finger speed (mm/s) -> nearest count, clamped to 0..255. Throws kInvalidArgument for NaN.
std::uint8_t MmPerSToSpeedCount(double speed_mm_per_s);
/// Force request count -> grip force (N): 15 + count / 5.7 (15 .. 59.7 N).
double ForceCountToNewton(std::uint8_t count);
/// Grip force (N) -> nearest count, clamped to 0..255. Throws kInvalidArgument for NaN.
std::uint8_t NewtonToForceCount(double force_n);

/// Position count at which a finger has travelled fully closed in pinch mode (hardware.md).
inline constexpr std::uint8_t kPinchFullTravelCount = 177;

/// Finger position count -> fraction of the finger's travel, 0 open .. 1 closed: count / 255,
/// except in pinch mode, where full travel is reached at 177 (counts above 177 give 1).
double FingerPositionCountToTravel(std::uint8_t count, GripperMode mode);
/// Fraction of travel -> nearest position count (clamped to [0, 1] first; pinch mode maps 1 to
/// 177). Throws kInvalidArgument for NaN.
std::uint8_t FingerTravelToPositionCount(double travel, GripperMode mode);

/// What the simulation measures on one actuator at each step.
struct GripperActuatorMeasurement {
  /// Fraction of travel, 0 fully open .. 1 fully closed (for the scissor: of its range, 0 at
  /// the widest spread, matching count / 255).
  double travel = 0.0;
  /// The actuator has stopped because a contact holds it (its force limit is reached), not
  /// because it reached its target.
  bool stopped_by_contact = false;
  /// Raw current byte reported in gCUx. The manual's conversion to amperes is ambiguous
  /// between copies, so the simulation supplies the byte itself.
  std::uint8_t current = 0;
};

/// What the controller asks of one actuator; the simulation's finger drive follows it.
struct GripperActuatorDrive {
  /// False: hold where it is (stopped, reset or faulted); the other fields are then unused.
  bool enabled = false;
  /// Target fraction of travel, 0 open .. 1 closed.
  double target_travel = 0.0;
  double speed_mm_per_s = 22.0;
  double force_n = 15.0;
};

/// Drive targets for the whole gripper.
struct GripperDrive {
  /// Mode whose finger geometry applies (e.g. pinch: scissor joints at -+0.1919 rad).
  GripperMode mode = GripperMode::kBasic;
  std::array<GripperActuatorDrive, kGripperActuatorCount> actuators{};
};

/// Timing and tolerances of the controller model; all chosen, none published.
struct RobotiqControllerConfig {
  /// Time from the rACT rising edge to gIMC = 3 (s). The real gripper opens its fingers and
  /// calibrates for several seconds; 1 s keeps simulated episodes short.
  double activation_duration_s = 1.0;
  /// Duration of a mode change (s).
  double mode_change_duration_s = 0.5;
  /// A finger within this many counts of its (effective) request is "at the requested position".
  int at_request_tolerance_counts = 2;
  /// A finger at or below this travel counts as open when an automatic release ends.
  double release_open_travel = 0.02;
  /// Scissor position count each mode sets when rICS = 0, indexed by GripperMode. Basic 137 is
  /// the scissor position in a status readout in the manual's examples; pinch 255 and wide 0
  /// are the two ends of the scissor range (pinch brings B and C together); scissor mode is a
  /// placeholder (the paper uses pinch mode only).
  std::array<std::uint8_t, 4> mode_scissor_position{137, 255, 0, 137};
};

/// Model of the gripper's controller.
///
/// States and transitions (interpretations of the manual where it is silent are marked *):
///  * rACT = 0: reset. gACT = 0, gIMC = 0, drives disabled; faults are cleared.
///  * rACT rising edge: activation for activation_duration_s (gIMC = 1, fingers open, scissor
///    to the mode's position), then ready (gIMC = 3) in the commanded mode. A plain activation
///    request (register 0 = 0x0100) thus reads status byte 0 = 0x11, then 0x31.
///  * Ready and rMOD differs from the current mode*: mode change for mode_change_duration_s
///    (gIMC = 2, gMOD already the new mode*, fingers open), then ready again.
///  * Ready and rGTO = 1: gGTO = 1; the fingers are driven to their requests (B and C follow A
///    unless rICF; the scissor follows the mode unless rICS). rGTO = 0 stops them (hold).
///    gGTO reads 0 while activating, changing mode or releasing, as the manual says.
///  * rATR = 1 while activated: automatic release: all fingers open (gIMC = 0, fault 0x0B); once
///    A, B and C are open, fault 0x0F, drives disabled until a reset.
///  * Minor faults while rGTO = 1: 0x07 if not activated, 0x05 during activation, 0x06 during a
///    mode change. InjectFault() sets any code (e.g. an activation fault the simulation
///    detects); a major one stops the gripper until a reset.
///  * gDTx while gGTO = 1: at request if the measured position count is within the tolerance
///    of the effective request (pinch mode: requests above 177 count as 177); else, if the
///    simulation reports the actuator stopped by contact, contact while closing (request beyond
///    the measured position) or while opening; else moving. gSTA summarises A, B and C. While
///    gGTO = 0, gDTx and gSTA read 0.
class RobotiqGripperController {
 public:
  /// Throws kInvalidArgument for negative durations or tolerances.
  explicit RobotiqGripperController(const RobotiqControllerConfig& config = {});

  const RobotiqControllerConfig& config() const { return config_; }

  /// Back to power-on: all command registers 0, reset state, measurements cleared.
  void Reset();

  /// Writes all command registers.
  void WriteCommand(const RobotiqCommand& command);
  /// Writes `values` to command registers first .. first + size - 1 (a Modbus function 16
  /// write; the manual's examples write only registers 0-2). Throws kInvalidArgument if the
  /// range exceeds the 8 registers.
  void WriteCommandRegisters(std::size_t first, std::span<const std::uint16_t> values);
  /// The command in effect (decoded; reserved bits dropped).
  const RobotiqCommand& command() const { return command_; }
  /// The command registers as last written, reserved bits included (Modbus read-back).
  RobotiqRegisters CommandRegisters() const { return command_registers_; }

  /// Advances the controller by dt seconds with the actuators' measured state (index with
  /// GripperActuator). Throws kInvalidArgument for a negative or non-finite dt or a non-finite
  /// travel.
  void Update(double dt,
              const std::array<GripperActuatorMeasurement, kGripperActuatorCount>& measured);

  /// Sets gFLT to `code` until the next reset (0 clears it); major codes stop the gripper.
  void InjectFault(std::uint8_t code);

  RobotiqStatus status() const;
  RobotiqRegisters StatusRegisters() const { return PackStatusRegisters(status()); }
  RobotiqStatusBytes StatusBytes() const { return PackStatusBytes(status()); }

  /// What the simulated actuators should do now.
  GripperDrive drive() const;

 private:
  enum class Phase { kReset, kActivating, kChangingMode, kReady, kReleasing, kReleased };

  void ApplyCommand(const RobotiqCommand& command);
  void StartModeChangeIfNeeded();
  GripperActuatorRequest EffectiveRequest(GripperActuator actuator) const;
  double TargetTravel(GripperActuator actuator) const;
  int MeasuredCount(GripperActuator actuator) const;
  int EffectiveRequestCount(GripperActuator actuator) const;
  GripperObjectStatus ObjectStatus(GripperActuator actuator) const;
  bool Halted() const;

  RobotiqControllerConfig config_;
  RobotiqCommand command_;
  RobotiqRegisters command_registers_{};
  Phase phase_ = Phase::kReset;
  double phase_time_ = 0.0;
  GripperMode mode_ = GripperMode::kBasic;
  std::uint8_t injected_fault_ = robotiq_fault::kNone;
  std::array<GripperActuatorMeasurement, kGripperActuatorCount> measured_{};
};

}  // namespace liftgym::tactile
