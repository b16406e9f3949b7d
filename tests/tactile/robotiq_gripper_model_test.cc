// Tests for tactile/robotiq_gripper_model.h.
//
// Byte strings are written out by hand from the bit layout in
// /work/shared/reference/hardware.md and from the register dumps printed in the Robotiq
// 3-Finger manual's Modbus examples (request 0x0900 0x00FF 0xFFFF: activate, basic mode, go to,
// position 255, full speed and force; status 0xF9FF 0x0000 0x0700 ...: all fingers at the
// requested position). Conversions are checked at their endpoints against the published
// formulas speed = 22 + count / 2.94 mm/s and force = 15 + count / 5.7 N.

#include "tactile/robotiq_gripper_model.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "liftgym/env/errors.h"

namespace liftgym::tactile {
namespace {

using Measurements = std::array<GripperActuatorMeasurement, kGripperActuatorCount>;

constexpr std::size_t kA = ActuatorIndex(GripperActuator::kFingerA);
constexpr std::size_t kB = ActuatorIndex(GripperActuator::kFingerB);
constexpr std::size_t kC = ActuatorIndex(GripperActuator::kFingerC);
constexpr std::size_t kS = ActuatorIndex(GripperActuator::kScissor);

void ExpectInvalidArgument(const std::function<void()>& call) {
  try {
    call();
    ADD_FAILURE() << "expected liftgym::Error(kInvalidArgument)";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument) << e.what();
  }
}

Measurements AllAt(double travel, bool contact = false) {
  Measurements m{};
  for (auto& a : m) a = {travel, contact, 0};
  return m;
}

// ---------------------------------------------------------------------------------------------
// Command registers

TEST(RobotiqCommandTest, ActivationRequestIs0x0100) {
  RobotiqCommand command;
  command.activate = true;
  const RobotiqRegisters registers = PackCommandRegisters(command);
  EXPECT_EQ(registers, (RobotiqRegisters{0x0100, 0, 0, 0, 0, 0, 0, 0}));
  const RobotiqCommandBytes bytes = PackCommandBytes(command);
  EXPECT_EQ(bytes[0], 0x01);
  EXPECT_EQ(bytes[1], 0x00);
  for (std::size_t i = 2; i < bytes.size(); ++i) EXPECT_EQ(bytes[i], 0x00) << i;

  const std::array<std::uint16_t, 8> written{0x0100, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(UnpackCommandRegisters(written), command);
}

TEST(RobotiqCommandTest, ManualCloseRequestPacksAsPrinted) {
  // Manual: "0900 00FF FFFF": rACT = 1, rMOD = 0, rGTO = 1; position 255; speed 255, force 255.
  RobotiqCommand command;
  command.activate = true;
  command.go_to = true;
  command.actuators[kA] = {255, 255, 255};
  const RobotiqRegisters r = PackCommandRegisters(command);
  EXPECT_EQ(r[0], 0x0900);
  EXPECT_EQ(r[1], 0x00FF);
  EXPECT_EQ(r[2], 0xFFFF);
  const RobotiqCommandBytes b = PackCommandBytes(command);
  const std::array<std::uint8_t, 6> printed{0x09, 0x00, 0x00, 0xFF, 0xFF, 0xFF};
  for (std::size_t i = 0; i < printed.size(); ++i) EXPECT_EQ(b[i], printed[i]) << i;
}

TEST(RobotiqCommandTest, EveryFieldLandsOnItsBit) {
  RobotiqCommand command;
  command.activate = true;                    // byte 0 bit 0: 0x01
  command.mode = GripperMode::kPinch;         // bits 1-2 = 1: 0x02
  command.go_to = true;                       // bit 3: 0x08
  command.automatic_release = true;           // bit 4: 0x10
  command.glove_mode = true;                  // byte 1 bit 0: 0x01
  command.individual_finger_control = true;   // bit 2: 0x04
  command.individual_scissor_control = true;  // bit 3: 0x08
  std::uint8_t v = 0x10;
  for (auto& a : command.actuators) a = {v++, v++, v++};  // bytes 3..14 = 0x10..0x1B

  const RobotiqCommandBytes expected_bytes{0x1B, 0x0D, 0x00, 0x10, 0x11, 0x12, 0x13, 0x14,
                                           0x15, 0x16, 0x17, 0x18, 0x19, 0x1A, 0x1B};
  EXPECT_EQ(PackCommandBytes(command), expected_bytes);
  const RobotiqRegisters expected_registers{0x1B0D, 0x0010, 0x1112, 0x1314,
                                            0x1516, 0x1718, 0x191A, 0x1B00};
  EXPECT_EQ(PackCommandRegisters(command), expected_registers);
  EXPECT_EQ(UnpackCommandBytes(expected_bytes), command);
  EXPECT_EQ(UnpackCommandRegisters(expected_registers), command);

  // Finger order within the bytes: A at 3-5, B at 6-8, C at 9-11, scissor at 12-14.
  EXPECT_EQ(command.actuators[kA].position, 0x10);
  EXPECT_EQ(command.actuators[kB].speed, 0x14);
  EXPECT_EQ(command.actuators[kC].force, 0x18);
  EXPECT_EQ(command.actuators[kS].position, 0x19);
}

TEST(RobotiqCommandTest, ModeBits) {
  const std::array<std::pair<GripperMode, std::uint8_t>, 4> cases{{{GripperMode::kBasic, 0x00},
                                                                   {GripperMode::kPinch, 0x02},
                                                                   {GripperMode::kWide, 0x04},
                                                                   {GripperMode::kScissor, 0x06}}};
  for (const auto& [mode, byte0] : cases) {
    RobotiqCommand command;
    command.mode = mode;
    EXPECT_EQ(PackCommandBytes(command)[0], byte0);
    std::array<std::uint8_t, 15> bytes{};
    bytes[0] = byte0;
    EXPECT_EQ(UnpackCommandBytes(bytes).mode, mode);
  }
}

TEST(RobotiqCommandTest, ReservedBitsAreIgnoredAndLengthsChecked) {
  std::array<std::uint8_t, 16> bytes{};
  bytes[0] = 0xE1;   // bits 5-7 reserved, rACT set
  bytes[1] = 0xF2;   // bits 1 and 4-7 reserved
  bytes[2] = 0xAB;   // reserved byte
  bytes[15] = 0xCD;  // padding
  const RobotiqCommand command = UnpackCommandBytes(bytes);
  RobotiqCommand expected;
  expected.activate = true;
  EXPECT_EQ(command, expected);

  ExpectInvalidArgument([] { UnpackCommandBytes(std::vector<std::uint8_t>(14)); });
  ExpectInvalidArgument([] { UnpackCommandBytes(std::vector<std::uint8_t>(17)); });
  ExpectInvalidArgument([] { UnpackCommandRegisters(std::vector<std::uint16_t>(7)); });
  ExpectInvalidArgument([] { BytesToRegisters(std::vector<std::uint8_t>(17)); });
}

TEST(RobotiqRegistersTest, HighByteFirst) {
  const std::array<std::uint8_t, 3> bytes{0x12, 0x34, 0x56};
  EXPECT_EQ(BytesToRegisters(bytes), (RobotiqRegisters{0x1234, 0x5600, 0, 0, 0, 0, 0, 0}));
  const auto back = RegistersToBytes({0xA1B2, 0, 0, 0, 0, 0, 0, 0x00FF});
  EXPECT_EQ(back[0], 0xA1);
  EXPECT_EQ(back[1], 0xB2);
  EXPECT_EQ(back[14], 0x00);
  EXPECT_EQ(back[15], 0xFF);
}

// ---------------------------------------------------------------------------------------------
// Status registers

TEST(RobotiqStatusTest, Status0x31IsActivatedInBasicMode) {
  std::array<std::uint8_t, 16> bytes{};
  bytes[0] = 0x31;
  const RobotiqStatus s = UnpackStatusBytes(bytes);
  EXPECT_TRUE(s.activated);
  EXPECT_EQ(s.mode, GripperMode::kBasic);
  EXPECT_FALSE(s.going_to);
  EXPECT_EQ(s.init_status, GripperInitStatus::kReady);
  EXPECT_EQ(s.motion_status, GripperMotionStatus::kMoving);
  EXPECT_EQ(PackStatusRegisters(s)[0], 0x3100);
}

TEST(RobotiqStatusTest, ManualStatusDumpDecodes) {
  // Manual, after opening: F9FF 0000 0700 0006 0000 0600 0089 0000.
  const std::array<std::uint16_t, 8> dump{0xF9FF, 0x0000, 0x0700, 0x0006,
                                          0x0000, 0x0600, 0x0089, 0x0000};
  const RobotiqStatus s = UnpackStatusRegisters(dump);
  EXPECT_TRUE(s.activated);
  EXPECT_EQ(s.mode, GripperMode::kBasic);
  EXPECT_TRUE(s.going_to);
  EXPECT_EQ(s.init_status, GripperInitStatus::kReady);
  EXPECT_EQ(s.motion_status, GripperMotionStatus::kAllAtRequest);
  for (const auto o : s.object_status) EXPECT_EQ(o, GripperObjectStatus::kAtRequest);
  EXPECT_EQ(s.fault, 0x00);
  EXPECT_EQ(s.actuators[kA], (GripperActuatorStatus{0x00, 0x07, 0x00}));
  EXPECT_EQ(s.actuators[kB], (GripperActuatorStatus{0x00, 0x06, 0x00}));
  EXPECT_EQ(s.actuators[kC], (GripperActuatorStatus{0x00, 0x06, 0x00}));
  EXPECT_EQ(s.actuators[kS], (GripperActuatorStatus{0x00, 0x89, 0x00}));
  EXPECT_EQ(PackStatusRegisters(s),
            (RobotiqRegisters{0xF9FF, 0x0000, 0x0700, 0x0006, 0x0000, 0x0600, 0x0089, 0x0000}));
}

TEST(RobotiqStatusTest, EveryFieldLandsOnItsBits) {
  RobotiqStatus s;
  s.activated = true;                                            // 0x01
  s.mode = GripperMode::kScissor;                                // 0x06
  s.going_to = true;                                             // 0x08
  s.init_status = GripperInitStatus::kChangingMode;              // 2 << 4 = 0x20
  s.motion_status = GripperMotionStatus::kSomeStoppedEarly;      // 1 << 6 = 0x40
  s.object_status = {GripperObjectStatus::kContactWhileOpening,  // gDTA = 1
                     GripperObjectStatus::kContactWhileClosing,  // gDTB = 2 << 2
                     GripperObjectStatus::kAtRequest,            // gDTC = 3 << 4
                     GripperObjectStatus::kMoving};              // gDTS = 0
  s.fault = 0x0B;
  std::uint8_t v = 0x20;
  for (auto& a : s.actuators) a = {v++, v++, v++};
  const RobotiqStatusBytes expected{0x6F, 0x39, 0x0B, 0x20, 0x21, 0x22, 0x23, 0x24,
                                    0x25, 0x26, 0x27, 0x28, 0x29, 0x2A, 0x2B, 0x00};
  EXPECT_EQ(PackStatusBytes(s), expected);
  EXPECT_EQ(UnpackStatusBytes(expected), s);
  EXPECT_EQ(UnpackStatusBytes(std::span(expected).first(15)), s);
  ExpectInvalidArgument([] { UnpackStatusBytes(std::vector<std::uint8_t>(14)); });
  ExpectInvalidArgument([] { UnpackStatusRegisters(std::vector<std::uint16_t>(9)); });
}

// ---------------------------------------------------------------------------------------------
// Conversions

TEST(RobotiqConversionTest, SpeedAndForceEndpoints) {
  EXPECT_DOUBLE_EQ(SpeedCountToMmPerS(0), 22.0);
  EXPECT_DOUBLE_EQ(SpeedCountToMmPerS(255), 22.0 + 255.0 / 2.94);
  EXPECT_DOUBLE_EQ(ForceCountToNewton(0), 15.0);
  EXPECT_DOUBLE_EQ(ForceCountToNewton(255), 15.0 + 255.0 / 5.7);

  EXPECT_EQ(MmPerSToSpeedCount(22.0), 0);
  EXPECT_EQ(MmPerSToSpeedCount(22.0 + 255.0 / 2.94), 255);
  EXPECT_EQ(NewtonToForceCount(15.0), 0);
  EXPECT_EQ(NewtonToForceCount(15.0 + 255.0 / 5.7), 255);
  // Clamped outside the range.
  EXPECT_EQ(MmPerSToSpeedCount(0.0), 0);
  EXPECT_EQ(MmPerSToSpeedCount(1000.0), 255);
  EXPECT_EQ(NewtonToForceCount(-5.0), 0);
  EXPECT_EQ(NewtonToForceCount(60.0), 255);  // 60 N is past the 59.7 N of count 255
  EXPECT_EQ(NewtonToForceCount(std::numeric_limits<double>::infinity()), 255);
  ExpectInvalidArgument([] { MmPerSToSpeedCount(std::nan("")); });
  ExpectInvalidArgument([] { NewtonToForceCount(std::nan("")); });
}

TEST(RobotiqConversionTest, InversesRoundToTheNearestCount) {
  for (int count = 0; count <= 255; ++count) {
    const auto c = static_cast<std::uint8_t>(count);
    EXPECT_EQ(MmPerSToSpeedCount(SpeedCountToMmPerS(c)), c);
    EXPECT_EQ(NewtonToForceCount(ForceCountToNewton(c)), c);
  }
  // 30 N: (30 - 15) * 5.7 = 85.5 -> 86 (round half away from zero); 29.99 N -> 85.443 -> 85.
  EXPECT_EQ(NewtonToForceCount(30.0), 86);
  EXPECT_EQ(NewtonToForceCount(29.99), 85);
  // 50 mm/s: (50 - 22) * 2.94 = 82.32 -> 82.
  EXPECT_EQ(MmPerSToSpeedCount(50.0), 82);
}

TEST(RobotiqConversionTest, PositionToTravel) {
  EXPECT_DOUBLE_EQ(FingerPositionCountToTravel(0, GripperMode::kBasic), 0.0);
  EXPECT_DOUBLE_EQ(FingerPositionCountToTravel(255, GripperMode::kBasic), 1.0);
  EXPECT_DOUBLE_EQ(FingerPositionCountToTravel(51, GripperMode::kWide), 0.2);
  // Pinch: full travel at 177.
  EXPECT_DOUBLE_EQ(FingerPositionCountToTravel(177, GripperMode::kPinch), 1.0);
  EXPECT_DOUBLE_EQ(FingerPositionCountToTravel(255, GripperMode::kPinch), 1.0);
  EXPECT_DOUBLE_EQ(FingerPositionCountToTravel(59, GripperMode::kPinch), 59.0 / 177.0);

  EXPECT_EQ(FingerTravelToPositionCount(1.0, GripperMode::kPinch), 177);
  EXPECT_EQ(FingerTravelToPositionCount(1.0, GripperMode::kBasic), 255);
  EXPECT_EQ(FingerTravelToPositionCount(0.5, GripperMode::kBasic), 128);  // 127.5 rounds up
  EXPECT_EQ(FingerTravelToPositionCount(-0.5, GripperMode::kBasic), 0);
  EXPECT_EQ(FingerTravelToPositionCount(1.5, GripperMode::kPinch), 177);
  ExpectInvalidArgument([] { FingerTravelToPositionCount(std::nan(""), GripperMode::kBasic); });
}

// ---------------------------------------------------------------------------------------------
// Controller state machine

RobotiqControllerConfig FastConfig() {
  RobotiqControllerConfig c;
  c.activation_duration_s = 1.0;
  c.mode_change_duration_s = 0.5;
  return c;
}

TEST(RobotiqControllerTest, ActivationPollsFrom0x11To0x31) {
  RobotiqGripperController gripper(FastConfig());
  EXPECT_EQ(gripper.StatusBytes()[0], 0x00);  // power-on: reset
  const std::array<std::uint16_t, 1> activate{0x0100};
  gripper.WriteCommandRegisters(0, activate);
  EXPECT_EQ(gripper.StatusBytes()[0], 0x11);  // gACT = 1, gIMC = 1
  gripper.Update(0.6, AllAt(0.0));
  EXPECT_EQ(gripper.StatusBytes()[0], 0x11);
  gripper.Update(0.4, AllAt(0.0));
  EXPECT_EQ(gripper.StatusBytes()[0], 0x31);  // "poll until status reads 0x31"
  EXPECT_EQ(gripper.StatusRegisters()[0], 0x3100);
  EXPECT_EQ(gripper.status().fault, robotiq_fault::kNone);
}

TEST(RobotiqControllerTest, ActivationOpensTheFingers) {
  RobotiqGripperController gripper(FastConfig());
  RobotiqCommand command;
  command.activate = true;
  gripper.WriteCommand(command);
  const GripperDrive drive = gripper.drive();
  for (std::size_t f : {kA, kB, kC}) {
    EXPECT_TRUE(drive.actuators[f].enabled);
    EXPECT_EQ(drive.actuators[f].target_travel, 0.0);
  }
  EXPECT_TRUE(drive.actuators[kS].enabled);
  EXPECT_DOUBLE_EQ(drive.actuators[kS].target_travel, 137.0 / 255.0);  // basic-mode default
}

TEST(RobotiqControllerTest, GoToBeforeActivationIsAFault) {
  RobotiqGripperController gripper(FastConfig());
  RobotiqCommand command;
  command.go_to = true;
  gripper.WriteCommand(command);
  EXPECT_EQ(gripper.status().fault, robotiq_fault::kNotActivated);  // 0x07
  EXPECT_FALSE(gripper.status().going_to);

  command.activate = true;  // 0x0900: activate and go at once
  gripper.WriteCommand(command);
  EXPECT_EQ(gripper.status().fault, robotiq_fault::kActivationPending);  // 0x05
  EXPECT_FALSE(gripper.status().going_to);  // gGTO reads 0 while activating
  gripper.Update(1.0, AllAt(0.0));
  EXPECT_EQ(gripper.status().fault, robotiq_fault::kNone);
  EXPECT_TRUE(gripper.status().going_to);
  EXPECT_EQ(gripper.StatusBytes()[0] & 0x3F, 0x39);  // gACT, gGTO, gIMC = 3
}

RobotiqGripperController ActivatedGripper(GripperMode mode = GripperMode::kBasic) {
  RobotiqGripperController gripper(FastConfig());
  RobotiqCommand command;
  command.activate = true;
  command.mode = mode;
  gripper.WriteCommand(command);
  gripper.Update(1.0, AllAt(0.0));
  return gripper;
}

TEST(RobotiqControllerTest, ClosingOnAnObjectReportsContactWhileClosing) {
  RobotiqGripperController gripper = ActivatedGripper();
  RobotiqCommand command = gripper.command();
  command.go_to = true;
  command.actuators[kA] = {255, 128, 200};
  gripper.WriteCommand(command);

  // Drive: B and C follow A (rICF = 0), with the converted speed and force.
  const GripperDrive drive = gripper.drive();
  for (std::size_t f : {kA, kB, kC}) {
    EXPECT_TRUE(drive.actuators[f].enabled);
    EXPECT_DOUBLE_EQ(drive.actuators[f].target_travel, 1.0);
    EXPECT_DOUBLE_EQ(drive.actuators[f].speed_mm_per_s, 22.0 + 128 / 2.94);
    EXPECT_DOUBLE_EQ(drive.actuators[f].force_n, 15.0 + 200 / 5.7);
  }

  gripper.Update(0.01, AllAt(0.3));  // on the way
  RobotiqStatus s = gripper.status();
  EXPECT_EQ(s.motion_status, GripperMotionStatus::kMoving);
  EXPECT_EQ(s.object_status[kA], GripperObjectStatus::kMoving);
  EXPECT_EQ(s.actuators[kA].position, 77);  // 0.3 * 255 = 76.5 -> 77
  EXPECT_EQ(s.actuators[kA].position_request_echo, 255);
  EXPECT_EQ(s.actuators[kB].position_request_echo, 0);  // echo of the byte as written

  gripper.Update(0.01, AllAt(0.6, /*contact=*/true));  // all three stopped on the object
  s = gripper.status();
  for (std::size_t f : {kA, kB, kC}) {
    EXPECT_EQ(s.object_status[f], GripperObjectStatus::kContactWhileClosing);
  }
  EXPECT_EQ(s.motion_status, GripperMotionStatus::kAllStoppedEarly);
  EXPECT_EQ(PackStatusBytes(s)[0], 0xB9);         // gSTA = 2, gIMC = 3, gGTO, gACT
  EXPECT_EQ(PackStatusBytes(s)[1] & 0x3F, 0x2A);  // gDTA = gDTB = gDTC = 2

  Measurements m = AllAt(0.6, true);
  m[kC] = {1.0, false, 0};  // C reached its request
  gripper.Update(0.01, m);
  EXPECT_EQ(gripper.status().motion_status, GripperMotionStatus::kSomeStoppedEarly);

  gripper.Update(0.01, AllAt(1.0));
  EXPECT_EQ(gripper.status().motion_status, GripperMotionStatus::kAllAtRequest);
  EXPECT_EQ(gripper.StatusBytes()[0], 0xF9);
}

TEST(RobotiqControllerTest, OpeningAgainstAnObstacleReportsContactWhileOpening) {
  RobotiqGripperController gripper = ActivatedGripper();
  RobotiqCommand command = gripper.command();
  command.go_to = true;
  command.actuators[kA] = {0, 255, 0};
  gripper.WriteCommand(command);
  gripper.Update(0.01, AllAt(0.5, true));
  EXPECT_EQ(gripper.status().object_status[kA], GripperObjectStatus::kContactWhileOpening);
}

TEST(RobotiqControllerTest, StopHoldsTheFingers) {
  RobotiqGripperController gripper = ActivatedGripper();
  RobotiqCommand command = gripper.command();
  command.go_to = true;
  command.actuators[kA] = {255, 255, 255};
  gripper.WriteCommand(command);
  command.go_to = false;
  gripper.WriteCommand(command);
  for (const auto& a : gripper.drive().actuators) EXPECT_FALSE(a.enabled);
  const RobotiqStatus s = gripper.status();
  EXPECT_FALSE(s.going_to);
  EXPECT_EQ(s.motion_status, GripperMotionStatus::kMoving);  // 0: only meaningful with gGTO
}

TEST(RobotiqControllerTest, PinchModeReachesFullTravelAt177) {
  RobotiqGripperController gripper = ActivatedGripper(GripperMode::kPinch);
  EXPECT_EQ(gripper.StatusBytes()[0], 0x33);  // gACT, gMOD = 1, gIMC = 3
  RobotiqCommand command = gripper.command();
  command.go_to = true;
  command.actuators[kA] = {255, 255, 50};
  gripper.WriteCommand(command);
  EXPECT_EQ(gripper.drive().mode, GripperMode::kPinch);
  EXPECT_DOUBLE_EQ(gripper.drive().actuators[kA].target_travel, 1.0);

  gripper.Update(0.01, AllAt(1.0));
  const RobotiqStatus s = gripper.status();
  EXPECT_EQ(s.actuators[kA].position, 177);
  EXPECT_EQ(s.object_status[kA], GripperObjectStatus::kAtRequest);  // 255 counts as 177
  EXPECT_EQ(s.motion_status, GripperMotionStatus::kAllAtRequest);
}

TEST(RobotiqControllerTest, ModeChange) {
  RobotiqGripperController gripper = ActivatedGripper();
  RobotiqCommand command = gripper.command();
  command.mode = GripperMode::kPinch;
  gripper.WriteCommand(command);
  EXPECT_EQ(gripper.StatusBytes()[0], 0x23);  // gACT, gMOD = 1, gIMC = 2
  command.go_to = true;
  gripper.WriteCommand(command);
  EXPECT_EQ(gripper.status().fault, robotiq_fault::kModeChangePending);  // 0x06
  EXPECT_FALSE(gripper.status().going_to);
  EXPECT_DOUBLE_EQ(gripper.drive().actuators[kS].target_travel, 1.0);  // pinch: 255
  gripper.Update(0.25, AllAt(0.0));
  EXPECT_EQ(gripper.status().init_status, GripperInitStatus::kChangingMode);
  gripper.Update(0.25, AllAt(0.0));
  EXPECT_EQ(gripper.status().init_status, GripperInitStatus::kReady);
  EXPECT_EQ(gripper.status().fault, robotiq_fault::kNone);
  EXPECT_EQ(gripper.StatusBytes()[0] & 0x3F, 0x3B);
}

TEST(RobotiqControllerTest, IndividualControl) {
  RobotiqGripperController gripper = ActivatedGripper();
  RobotiqCommand command = gripper.command();
  command.go_to = true;
  command.individual_finger_control = true;
  command.individual_scissor_control = true;
  command.actuators[kA] = {255, 0, 0};
  command.actuators[kB] = {51, 0, 0};
  command.actuators[kC] = {102, 0, 0};
  command.actuators[kS] = {0, 0, 0};
  gripper.WriteCommand(command);
  const GripperDrive d = gripper.drive();
  EXPECT_DOUBLE_EQ(d.actuators[kA].target_travel, 1.0);
  EXPECT_DOUBLE_EQ(d.actuators[kB].target_travel, 0.2);
  EXPECT_DOUBLE_EQ(d.actuators[kC].target_travel, 0.4);
  EXPECT_DOUBLE_EQ(d.actuators[kS].target_travel, 0.0);
  EXPECT_EQ(gripper.status().actuators[kB].position_request_echo, 51);
}

TEST(RobotiqControllerTest, AutomaticReleaseOpensThenNeedsAReset) {
  RobotiqGripperController gripper = ActivatedGripper();
  RobotiqCommand command = gripper.command();
  command.go_to = true;
  command.actuators[kA] = {255, 255, 255};
  gripper.WriteCommand(command);
  gripper.Update(0.01, AllAt(0.7, true));

  command.automatic_release = true;
  gripper.WriteCommand(command);
  RobotiqStatus s = gripper.status();
  EXPECT_EQ(s.fault, robotiq_fault::kAutomaticReleaseInProgress);  // 0x0B
  EXPECT_EQ(s.init_status, GripperInitStatus::kReset);
  EXPECT_FALSE(s.going_to);
  for (std::size_t f : {kA, kB, kC}) {
    EXPECT_TRUE(gripper.drive().actuators[f].enabled);
    EXPECT_EQ(gripper.drive().actuators[f].target_travel, 0.0);
  }
  gripper.Update(0.5, AllAt(0.3));
  EXPECT_EQ(gripper.status().fault, robotiq_fault::kAutomaticReleaseInProgress);
  gripper.Update(0.5, AllAt(0.0));
  EXPECT_EQ(gripper.status().fault, robotiq_fault::kAutomaticReleaseCompleted);  // 0x0F
  for (const auto& a : gripper.drive().actuators) EXPECT_FALSE(a.enabled);

  command.automatic_release = false;  // clearing rATR alone does not recover
  gripper.WriteCommand(command);
  EXPECT_EQ(gripper.status().fault, robotiq_fault::kAutomaticReleaseCompleted);

  command = RobotiqCommand{};  // reset
  gripper.WriteCommand(command);
  EXPECT_EQ(gripper.status().fault, robotiq_fault::kNone);
  EXPECT_EQ(gripper.StatusBytes()[0], 0x00);
  command.activate = true;
  gripper.WriteCommand(command);
  EXPECT_EQ(gripper.StatusBytes()[0], 0x11);
}

TEST(RobotiqControllerTest, InjectedMajorFaultStopsUntilReset) {
  EXPECT_TRUE(IsMajorRobotiqFault(0x0D));
  EXPECT_TRUE(IsMajorRobotiqFault(0x0E));
  EXPECT_TRUE(IsMajorRobotiqFault(0x0F));
  EXPECT_FALSE(IsMajorRobotiqFault(0x05));
  EXPECT_FALSE(IsMajorRobotiqFault(0x0B));

  RobotiqGripperController gripper = ActivatedGripper();
  RobotiqCommand command = gripper.command();
  command.go_to = true;
  command.actuators[kA] = {255, 255, 255};
  gripper.WriteCommand(command);
  gripper.InjectFault(robotiq_fault::kActivationFault);
  EXPECT_EQ(gripper.status().fault, 0x0D);
  EXPECT_FALSE(gripper.status().going_to);
  for (const auto& a : gripper.drive().actuators) EXPECT_FALSE(a.enabled);
  gripper.Update(1.0, AllAt(0.0));
  EXPECT_EQ(gripper.status().fault, 0x0D);

  command.activate = false;
  gripper.WriteCommand(command);
  command.activate = true;
  gripper.WriteCommand(command);
  EXPECT_EQ(gripper.status().fault, robotiq_fault::kActivationPending);  // rGTO still set
  gripper.Update(1.0, AllAt(0.0));
  EXPECT_EQ(gripper.status().fault, robotiq_fault::kNone);
  EXPECT_TRUE(gripper.drive().actuators[kA].enabled);
}

TEST(RobotiqControllerTest, PartialRegisterWritesKeepTheRest) {
  RobotiqGripperController gripper(FastConfig());
  const std::array<std::uint16_t, 3> close{0x0900, 0x00FF, 0xFFFF};
  gripper.WriteCommandRegisters(0, close);
  const std::array<std::uint16_t, 1> scissor_force{0x1234};
  gripper.WriteCommandRegisters(7, scissor_force);
  EXPECT_EQ(gripper.CommandRegisters(),
            (RobotiqRegisters{0x0900, 0x00FF, 0xFFFF, 0, 0, 0, 0, 0x1234}));
  EXPECT_EQ(gripper.command().actuators[kS].force, 0x12);
  EXPECT_TRUE(gripper.command().activate);
  EXPECT_TRUE(gripper.command().go_to);
  EXPECT_EQ(gripper.command().actuators[kA], (GripperActuatorRequest{255, 255, 255}));

  const std::array<std::uint16_t, 2> two{0, 0};
  ExpectInvalidArgument([&] { gripper.WriteCommandRegisters(7, two); });
  ExpectInvalidArgument([&] { gripper.WriteCommandRegisters(9, {}); });
  ExpectInvalidArgument([&] { gripper.Update(-0.1, AllAt(0.0)); });
  ExpectInvalidArgument([&] { gripper.Update(0.1, AllAt(std::nan(""))); });
  ExpectInvalidArgument([] {
    RobotiqControllerConfig c;
    c.activation_duration_s = -1.0;
    RobotiqGripperController{c};
  });
}

TEST(RobotiqControllerTest, CurrentBytePassesThrough) {
  RobotiqGripperController gripper = ActivatedGripper();
  Measurements m = AllAt(0.2);
  m[kB].current = 42;
  gripper.Update(0.01, m);
  EXPECT_EQ(gripper.status().actuators[kB].current, 42);
  EXPECT_EQ(gripper.StatusBytes()[8], 42);  // gCUB is byte 8
}

}  // namespace
}  // namespace liftgym::tactile
