#include "tactile/robotiq_gripper_model.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "liftgym/env/errors.h"

namespace liftgym::tactile {
namespace {

constexpr double kTimeEpsilon = 1e-9;

// hardware.md: driver scaling of the speed and force bytes.
constexpr double kSpeedOffsetMmPerS = 22.0;
constexpr double kSpeedCountsPerMmPerS = 2.94;
constexpr double kForceOffsetN = 15.0;
constexpr double kForceCountsPerN = 5.7;

constexpr std::array<GripperActuator, 3> kFingers{
    GripperActuator::kFingerA, GripperActuator::kFingerB, GripperActuator::kFingerC};

std::uint8_t Bit(bool value, int position) {
  return static_cast<std::uint8_t>(value ? (1u << position) : 0u);
}
bool GetBit(std::uint8_t byte, int position) { return ((byte >> position) & 1u) != 0; }
std::uint8_t Field2(std::uint8_t byte, int position) {
  return static_cast<std::uint8_t>((byte >> position) & 0x3u);
}

std::uint8_t RoundClampToByte(double value) {
  return static_cast<std::uint8_t>(std::clamp(std::round(value), 0.0, 255.0));
}

RobotiqRegisters RegistersFromSpan(std::span<const std::uint16_t> registers, const char* what) {
  if (registers.size() != kRobotiqRegisterCount) {
    Fail(ErrorCode::kInvalidArgument,
         std::string(what) + ": expected 8 registers, got " + std::to_string(registers.size()));
  }
  RobotiqRegisters r{};
  std::copy(registers.begin(), registers.end(), r.begin());
  return r;
}

}  // namespace

bool IsMajorRobotiqFault(std::uint8_t code) {
  return code == robotiq_fault::kActivationFault || code == robotiq_fault::kModeChangeFault ||
         code == robotiq_fault::kAutomaticReleaseCompleted;
}

RobotiqCommandBytes PackCommandBytes(const RobotiqCommand& c) {
  RobotiqCommandBytes b{};
  b[0] = static_cast<std::uint8_t>(Bit(c.activate, 0) |
                                   (static_cast<std::uint8_t>(c.mode) & 0x3u) << 1 |
                                   Bit(c.go_to, 3) | Bit(c.automatic_release, 4));
  b[1] = static_cast<std::uint8_t>(Bit(c.glove_mode, 0) | Bit(c.individual_finger_control, 2) |
                                   Bit(c.individual_scissor_control, 3));
  b[2] = 0;  // reserved
  for (std::size_t i = 0; i < kGripperActuatorCount; ++i) {
    b[3 + 3 * i] = c.actuators[i].position;
    b[4 + 3 * i] = c.actuators[i].speed;
    b[5 + 3 * i] = c.actuators[i].force;
  }
  return b;
}

RobotiqCommand UnpackCommandBytes(std::span<const std::uint8_t> b) {
  if (b.size() != kRobotiqCommandBytes && b.size() != kRobotiqCommandBytes + 1) {
    Fail(ErrorCode::kInvalidArgument,
         "UnpackCommandBytes: expected 15 or 16 bytes, got " + std::to_string(b.size()));
  }
  RobotiqCommand c;
  c.activate = GetBit(b[0], 0);
  c.mode = static_cast<GripperMode>(Field2(b[0], 1));
  c.go_to = GetBit(b[0], 3);
  c.automatic_release = GetBit(b[0], 4);
  c.glove_mode = GetBit(b[1], 0);
  c.individual_finger_control = GetBit(b[1], 2);
  c.individual_scissor_control = GetBit(b[1], 3);
  for (std::size_t i = 0; i < kGripperActuatorCount; ++i) {
    c.actuators[i] = {b[3 + 3 * i], b[4 + 3 * i], b[5 + 3 * i]};
  }
  return c;
}

RobotiqRegisters PackCommandRegisters(const RobotiqCommand& command) {
  return BytesToRegisters(PackCommandBytes(command));
}

RobotiqCommand UnpackCommandRegisters(std::span<const std::uint16_t> registers) {
  return UnpackCommandBytes(
      RegistersToBytes(RegistersFromSpan(registers, "UnpackCommandRegisters")));
}

RobotiqStatusBytes PackStatusBytes(const RobotiqStatus& s) {
  RobotiqStatusBytes b{};
  b[0] = static_cast<std::uint8_t>(
      Bit(s.activated, 0) | (static_cast<std::uint8_t>(s.mode) & 0x3u) << 1 | Bit(s.going_to, 3) |
      (static_cast<std::uint8_t>(s.init_status) & 0x3u) << 4 |
      (static_cast<std::uint8_t>(s.motion_status) & 0x3u) << 6);
  std::uint8_t objects = 0;
  for (std::size_t i = 0; i < kGripperActuatorCount; ++i) {
    objects = static_cast<std::uint8_t>(
        objects | (static_cast<std::uint8_t>(s.object_status[i]) & 0x3u) << (2 * i));
  }
  b[1] = objects;
  b[2] = s.fault;
  for (std::size_t i = 0; i < kGripperActuatorCount; ++i) {
    b[3 + 3 * i] = s.actuators[i].position_request_echo;
    b[4 + 3 * i] = s.actuators[i].position;
    b[5 + 3 * i] = s.actuators[i].current;
  }
  b[15] = 0;  // reserved
  return b;
}

RobotiqStatus UnpackStatusBytes(std::span<const std::uint8_t> b) {
  if (b.size() != kRobotiqStatusBytes && b.size() != kRobotiqStatusBytes - 1) {
    Fail(ErrorCode::kInvalidArgument,
         "UnpackStatusBytes: expected 15 or 16 bytes, got " + std::to_string(b.size()));
  }
  RobotiqStatus s;
  s.activated = GetBit(b[0], 0);
  s.mode = static_cast<GripperMode>(Field2(b[0], 1));
  s.going_to = GetBit(b[0], 3);
  s.init_status = static_cast<GripperInitStatus>(Field2(b[0], 4));
  s.motion_status = static_cast<GripperMotionStatus>(Field2(b[0], 6));
  for (std::size_t i = 0; i < kGripperActuatorCount; ++i) {
    s.object_status[i] = static_cast<GripperObjectStatus>(Field2(b[1], static_cast<int>(2 * i)));
  }
  s.fault = b[2];
  for (std::size_t i = 0; i < kGripperActuatorCount; ++i) {
    s.actuators[i] = {b[3 + 3 * i], b[4 + 3 * i], b[5 + 3 * i]};
  }
  return s;
}

RobotiqRegisters PackStatusRegisters(const RobotiqStatus& status) {
  return BytesToRegisters(PackStatusBytes(status));
}

RobotiqStatus UnpackStatusRegisters(std::span<const std::uint16_t> registers) {
  return UnpackStatusBytes(RegistersToBytes(RegistersFromSpan(registers, "UnpackStatusRegisters")));
}

std::array<std::uint8_t, 2 * kRobotiqRegisterCount> RegistersToBytes(const RobotiqRegisters& r) {
  std::array<std::uint8_t, 2 * kRobotiqRegisterCount> b{};
  for (std::size_t i = 0; i < kRobotiqRegisterCount; ++i) {
    b[2 * i] = static_cast<std::uint8_t>(r[i] >> 8);
    b[2 * i + 1] = static_cast<std::uint8_t>(r[i] & 0xFFu);
  }
  return b;
}

RobotiqRegisters BytesToRegisters(std::span<const std::uint8_t> bytes) {
  if (bytes.size() > 2 * kRobotiqRegisterCount) {
    Fail(ErrorCode::kInvalidArgument,
         "BytesToRegisters: at most 16 bytes, got " + std::to_string(bytes.size()));
  }
  RobotiqRegisters r{};
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    const unsigned shift = (i % 2 == 0) ? 8u : 0u;
    r[i / 2] = static_cast<std::uint16_t>(r[i / 2] | (static_cast<unsigned>(bytes[i]) << shift));
  }
  return r;
}

double SpeedCountToMmPerS(std::uint8_t count) {
  return kSpeedOffsetMmPerS + count / kSpeedCountsPerMmPerS;
}

std::uint8_t MmPerSToSpeedCount(double speed_mm_per_s) {
  if (std::isnan(speed_mm_per_s)) Fail(ErrorCode::kInvalidArgument, "MmPerSToSpeedCount: NaN");
  return RoundClampToByte((speed_mm_per_s - kSpeedOffsetMmPerS) * kSpeedCountsPerMmPerS);
}

double ForceCountToNewton(std::uint8_t count) { return kForceOffsetN + count / kForceCountsPerN; }

std::uint8_t NewtonToForceCount(double force_n) {
  if (std::isnan(force_n)) Fail(ErrorCode::kInvalidArgument, "NewtonToForceCount: NaN");
  return RoundClampToByte((force_n - kForceOffsetN) * kForceCountsPerN);
}

double FingerPositionCountToTravel(std::uint8_t count, GripperMode mode) {
  if (mode == GripperMode::kPinch) {
    return std::min<double>(count, kPinchFullTravelCount) / kPinchFullTravelCount;
  }
  return count / 255.0;
}

std::uint8_t FingerTravelToPositionCount(double travel, GripperMode mode) {
  if (std::isnan(travel)) Fail(ErrorCode::kInvalidArgument, "FingerTravelToPositionCount: NaN");
  const double full = mode == GripperMode::kPinch ? kPinchFullTravelCount : 255.0;
  return RoundClampToByte(std::clamp(travel, 0.0, 1.0) * full);
}

RobotiqGripperController::RobotiqGripperController(const RobotiqControllerConfig& config)
    : config_(config) {
  if (!(std::isfinite(config.activation_duration_s) && config.activation_duration_s >= 0.0)) {
    Fail(ErrorCode::kInvalidArgument, "RobotiqControllerConfig.activation_duration_s must be >= 0");
  }
  if (!(std::isfinite(config.mode_change_duration_s) && config.mode_change_duration_s >= 0.0)) {
    Fail(ErrorCode::kInvalidArgument,
         "RobotiqControllerConfig.mode_change_duration_s must be >= 0");
  }
  if (config.at_request_tolerance_counts < 0) {
    Fail(ErrorCode::kInvalidArgument,
         "RobotiqControllerConfig.at_request_tolerance_counts must be >= 0");
  }
  if (!(std::isfinite(config.release_open_travel) && config.release_open_travel >= 0.0)) {
    Fail(ErrorCode::kInvalidArgument, "RobotiqControllerConfig.release_open_travel must be >= 0");
  }
  Reset();
}

void RobotiqGripperController::Reset() {
  command_ = RobotiqCommand{};
  command_registers_ = PackCommandRegisters(command_);
  phase_ = Phase::kReset;
  phase_time_ = 0.0;
  mode_ = GripperMode::kBasic;
  injected_fault_ = robotiq_fault::kNone;
  measured_ = {};
}

void RobotiqGripperController::WriteCommand(const RobotiqCommand& command) {
  ApplyCommand(command);
}

void RobotiqGripperController::WriteCommandRegisters(std::size_t first,
                                                     std::span<const std::uint16_t> values) {
  if (first > kRobotiqRegisterCount || values.size() > kRobotiqRegisterCount - first) {
    Fail(ErrorCode::kInvalidArgument, "WriteCommandRegisters: registers " + std::to_string(first) +
                                          ".." + std::to_string(first + values.size()) +
                                          " exceed the 8 command registers");
  }
  RobotiqRegisters image = command_registers_;
  std::copy(values.begin(), values.end(), image.begin() + static_cast<std::ptrdiff_t>(first));
  ApplyCommand(UnpackCommandRegisters(image));
  // Keep the bytes exactly as written, reserved bits included, for read-back.
  command_registers_ = image;
}

void RobotiqGripperController::ApplyCommand(const RobotiqCommand& command) {
  const bool was_active = command_.activate;
  command_ = command;
  command_registers_ = PackCommandRegisters(command);
  if (!command.activate) {
    phase_ = Phase::kReset;
    phase_time_ = 0.0;
    injected_fault_ = robotiq_fault::kNone;
    return;
  }
  if (!was_active) {
    phase_ = Phase::kActivating;
    phase_time_ = 0.0;
    mode_ = command.mode;
    injected_fault_ = robotiq_fault::kNone;
  }
  StartModeChangeIfNeeded();
}

void RobotiqGripperController::StartModeChangeIfNeeded() {
  const bool running =
      phase_ == Phase::kActivating || phase_ == Phase::kChangingMode || phase_ == Phase::kReady;
  if (running && command_.automatic_release) {
    phase_ = Phase::kReleasing;
    phase_time_ = 0.0;
    return;
  }
  if (phase_ == Phase::kReady && command_.mode != mode_) {
    phase_ = Phase::kChangingMode;
    phase_time_ = 0.0;
    mode_ = command_.mode;
  }
}

void RobotiqGripperController::Update(
    double dt, const std::array<GripperActuatorMeasurement, kGripperActuatorCount>& measured) {
  if (!(std::isfinite(dt) && dt >= 0.0)) {
    Fail(ErrorCode::kInvalidArgument, "RobotiqGripperController::Update: dt must be >= 0");
  }
  for (const auto& m : measured) {
    if (!std::isfinite(m.travel)) {
      Fail(ErrorCode::kInvalidArgument, "RobotiqGripperController::Update: non-finite travel");
    }
  }
  measured_ = measured;
  if (Halted()) return;
  phase_time_ += dt;
  switch (phase_) {
    case Phase::kActivating:
      if (phase_time_ >= config_.activation_duration_s - kTimeEpsilon) {
        phase_ = Phase::kReady;
        phase_time_ = 0.0;
      }
      break;
    case Phase::kChangingMode:
      if (phase_time_ >= config_.mode_change_duration_s - kTimeEpsilon) {
        phase_ = Phase::kReady;
        phase_time_ = 0.0;
      }
      break;
    case Phase::kReleasing: {
      const bool all_open = std::all_of(kFingers.begin(), kFingers.end(), [&](GripperActuator f) {
        return measured_[ActuatorIndex(f)].travel <= config_.release_open_travel;
      });
      if (all_open) {
        phase_ = Phase::kReleased;
        phase_time_ = 0.0;
      }
      break;
    }
    case Phase::kReset:
    case Phase::kReady:
    case Phase::kReleased:
      break;
  }
  StartModeChangeIfNeeded();
}

void RobotiqGripperController::InjectFault(std::uint8_t code) { injected_fault_ = code; }

bool RobotiqGripperController::Halted() const { return IsMajorRobotiqFault(injected_fault_); }

GripperActuatorRequest RobotiqGripperController::EffectiveRequest(GripperActuator actuator) const {
  const auto& requests = command_.actuators;
  const GripperActuatorRequest& a = requests[ActuatorIndex(GripperActuator::kFingerA)];
  switch (actuator) {
    case GripperActuator::kFingerA:
      return a;
    case GripperActuator::kFingerB:
    case GripperActuator::kFingerC:
      return command_.individual_finger_control ? requests[ActuatorIndex(actuator)] : a;
    case GripperActuator::kScissor:
      if (command_.individual_scissor_control) return requests[ActuatorIndex(actuator)];
      return {config_.mode_scissor_position[static_cast<std::size_t>(mode_)], a.speed, a.force};
  }
  return a;
}

double RobotiqGripperController::TargetTravel(GripperActuator actuator) const {
  const std::uint8_t position = EffectiveRequest(actuator).position;
  if (actuator == GripperActuator::kScissor) return position / 255.0;
  return FingerPositionCountToTravel(position, mode_);
}

int RobotiqGripperController::MeasuredCount(GripperActuator actuator) const {
  const double travel = measured_[ActuatorIndex(actuator)].travel;
  if (actuator == GripperActuator::kScissor)
    return RoundClampToByte(std::clamp(travel, 0.0, 1.0) * 255.0);
  return FingerTravelToPositionCount(travel, mode_);
}

int RobotiqGripperController::EffectiveRequestCount(GripperActuator actuator) const {
  const int position = EffectiveRequest(actuator).position;
  if (actuator != GripperActuator::kScissor && mode_ == GripperMode::kPinch) {
    return std::min<int>(position, kPinchFullTravelCount);
  }
  return position;
}

GripperObjectStatus RobotiqGripperController::ObjectStatus(GripperActuator actuator) const {
  const int measured = MeasuredCount(actuator);
  const int requested = EffectiveRequestCount(actuator);
  if (std::abs(measured - requested) <= config_.at_request_tolerance_counts) {
    return GripperObjectStatus::kAtRequest;
  }
  if (measured_[ActuatorIndex(actuator)].stopped_by_contact) {
    return requested > measured ? GripperObjectStatus::kContactWhileClosing
                                : GripperObjectStatus::kContactWhileOpening;
  }
  return GripperObjectStatus::kMoving;
}

RobotiqStatus RobotiqGripperController::status() const {
  RobotiqStatus s;
  s.activated = command_.activate;
  s.mode = phase_ == Phase::kReset ? command_.mode : mode_;
  switch (phase_) {
    case Phase::kActivating:
      s.init_status = GripperInitStatus::kActivating;
      break;
    case Phase::kChangingMode:
      s.init_status = GripperInitStatus::kChangingMode;
      break;
    case Phase::kReady:
      s.init_status = GripperInitStatus::kReady;
      break;
    case Phase::kReset:
    case Phase::kReleasing:
    case Phase::kReleased:
      s.init_status = GripperInitStatus::kReset;
      break;
  }
  s.going_to = phase_ == Phase::kReady && command_.go_to && !Halted();
  if (s.going_to) {
    int at_request = 0;
    bool moving = false;
    for (std::size_t i = 0; i < kGripperActuatorCount; ++i) {
      s.object_status[i] = ObjectStatus(static_cast<GripperActuator>(i));
    }
    for (GripperActuator f : kFingers) {
      const GripperObjectStatus o = s.object_status[ActuatorIndex(f)];
      if (o == GripperObjectStatus::kMoving) moving = true;
      if (o == GripperObjectStatus::kAtRequest) ++at_request;
    }
    if (moving) {
      s.motion_status = GripperMotionStatus::kMoving;
    } else if (at_request == 3) {
      s.motion_status = GripperMotionStatus::kAllAtRequest;
    } else if (at_request == 0) {
      s.motion_status = GripperMotionStatus::kAllStoppedEarly;
    } else {
      s.motion_status = GripperMotionStatus::kSomeStoppedEarly;
    }
  }

  if (injected_fault_ != robotiq_fault::kNone) {
    s.fault = injected_fault_;
  } else if (phase_ == Phase::kReleasing) {
    s.fault = robotiq_fault::kAutomaticReleaseInProgress;
  } else if (phase_ == Phase::kReleased) {
    s.fault = robotiq_fault::kAutomaticReleaseCompleted;
  } else if (command_.go_to) {
    if (!command_.activate) {
      s.fault = robotiq_fault::kNotActivated;
    } else if (phase_ == Phase::kActivating) {
      s.fault = robotiq_fault::kActivationPending;
    } else if (phase_ == Phase::kChangingMode) {
      s.fault = robotiq_fault::kModeChangePending;
    }
  }

  for (std::size_t i = 0; i < kGripperActuatorCount; ++i) {
    const auto actuator = static_cast<GripperActuator>(i);
    // The echo is the byte as written (the manual's readouts echo rPRB = 0 while B follows A).
    s.actuators[i].position_request_echo = command_.actuators[i].position;
    s.actuators[i].position = static_cast<std::uint8_t>(MeasuredCount(actuator));
    s.actuators[i].current = measured_[i].current;
  }
  return s;
}

GripperDrive RobotiqGripperController::drive() const {
  GripperDrive d;
  d.mode = phase_ == Phase::kReset ? command_.mode : mode_;
  if (Halted()) return d;
  const double slowest = SpeedCountToMmPerS(0);
  const double fastest = SpeedCountToMmPerS(255);
  const double weakest = ForceCountToNewton(0);
  auto& scissor = d.actuators[ActuatorIndex(GripperActuator::kScissor)];
  switch (phase_) {
    case Phase::kReset:
    case Phase::kReleased:
      break;
    case Phase::kActivating:
    case Phase::kChangingMode:
      // Fingers open while the scissor moves to the mode's position.
      for (GripperActuator f : kFingers)
        d.actuators[ActuatorIndex(f)] = {true, 0.0, fastest, weakest};
      scissor = {true, config_.mode_scissor_position[static_cast<std::size_t>(mode_)] / 255.0,
                 fastest, weakest};
      break;
    case Phase::kReleasing:
      // Emergency release: a slow, gentle opening of every finger; the scissor holds.
      for (GripperActuator f : kFingers)
        d.actuators[ActuatorIndex(f)] = {true, 0.0, slowest, weakest};
      break;
    case Phase::kReady:
      if (!command_.go_to) break;  // rGTO = 0: stop where they are
      for (std::size_t i = 0; i < kGripperActuatorCount; ++i) {
        const auto actuator = static_cast<GripperActuator>(i);
        const GripperActuatorRequest request = EffectiveRequest(actuator);
        d.actuators[i] = {true, TargetTravel(actuator), SpeedCountToMmPerS(request.speed),
                          ForceCountToNewton(request.force)};
      }
      break;
  }
  return d;
}

}  // namespace liftgym::tactile
