// HardwareCell against the device emulators on loopback: connecting, servoing, the gripper's
// registers, the fingertip forces and frames, refused commands.
#include "liftgym/bridge/cell/hardware_cell.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "cell_test_support.h"
#include "liftgym/bridge/cell/safety_log.h"
#include "liftgym/env/errors.h"
#include "tactile/exploration.h"
#include "tactile/primitives.h"

namespace liftgym::bridge::cell {
namespace {

using tactile::Finger;
using testing::CellRig;
using ::testing::HasSubstr;
using testing::HomePose;
using testing::WaitUntil;

constexpr double kUpper = 1.2218;  // GripperGeometry::proximal_upper

template <typename F>
Error Thrown(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "expected a liftgym::Error";
  return Error(ErrorCode::kInternal, "none thrown");
}

class HardwareCellTest : public ::testing::Test {
 protected:
  void Connect() { Connect(rig_.Config()); }
  void Connect(const CellConfig& config) {
    cell_ = std::make_unique<HardwareCell>(config);
    cell_->set_client_id("agent-1");
    cell_->Connect();
  }
  // Steps until pred holds (a safety net of steps, not a timing claim).
  bool StepUntil(const std::function<bool()>& pred, int max_steps = 1500) {
    for (int i = 0; i < max_steps; ++i) {
      if (pred()) return true;
      cell_->Step();
    }
    return pred();
  }
  std::vector<SafetyEvent> Events() const { return ReadSafetyLog(rig_.log_path()); }

  CellRig rig_;
  std::unique_ptr<HardwareCell> cell_;
};

TEST_F(HardwareCellTest, ConnectStartsTheProgramActivatesTheGripperAndZeroesTheSensors) {
  for (std::size_t i = 0; i < 3; ++i) rig_.daq(i).set_raw({0.2, -0.1, 0.5});  // resting load
  Connect();
  EXPECT_TRUE(cell_->connected());
  EXPECT_FALSE(cell_->fault()) << cell_->fault()->message;
  // The program was started through the dashboard, and its script arms the robot watchdog.
  EXPECT_EQ(rig_.robot().plays(), 1);
  EXPECT_THAT(rig_.dashboard().commands_received(), ::testing::Contains("play"));
  EXPECT_TRUE(rig_.rtde().watchdog_armed());
  EXPECT_EQ(rig_.rtde().client_count(), 1u);
  // The gripper: activated, pinch mode, fingers open at the lowest force, individual control.
  const tactile::RobotiqStatus g = rig_.gripper().status();
  EXPECT_TRUE(g.activated);
  EXPECT_EQ(g.mode, tactile::GripperMode::kPinch);
  EXPECT_EQ(g.init_status, tactile::GripperInitStatus::kReady);
  const tactile::RobotiqCommand c = rig_.gripper().command();
  EXPECT_TRUE(c.activate && c.go_to && c.individual_finger_control);
  EXPECT_FALSE(c.individual_scissor_control);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(c.actuators[i].position, 0);
    EXPECT_EQ(c.actuators[i].force, 0);    // 15 N
    EXPECT_EQ(c.actuators[i].speed, 255);  // (108.7 - 22) x 2.94 = 254.9
  }
  // The sensors: streaming at the configured 100 Hz (10 ms) and 15 Hz filter (index 4), zeroed.
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(rig_.sensor(i).streaming());
    EXPECT_TRUE(rig_.sensor(i).bias_on());
    EXPECT_EQ(rig_.daq(i).biases(), 1);
    EXPECT_EQ(rig_.daq(i).period_ms(), 10);
    EXPECT_EQ(rig_.daq(i).filter_index(), 4);
  }
  cell_->Step();
  for (Finger f : tactile::kFingers) EXPECT_LT(cell_->DomeForceSensor(f).norm(), 1e-3);
  // Timing: the control period, and the controller's clock since Connect.
  EXPECT_DOUBLE_EQ(cell_->config().time_step_s, 0.008);
  EXPECT_GE(cell_->time_s(), 0.0);
  const double t = cell_->time_s();
  cell_->Step();
  EXPECT_NEAR(cell_->time_s() - t, 0.008 * std::round((cell_->time_s() - t) / 0.008), 1e-9);
  EXPECT_GT(cell_->time_s(), t);
  const auto events = Events();
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events.front().type, SafetyEventType::kSessionStart);
  EXPECT_TRUE(std::any_of(events.begin(), events.end(), [](const SafetyEvent& e) {
    return e.type == SafetyEventType::kConnected;
  }));
}

TEST_F(HardwareCellTest, StepServosTheArmTowardTheTargetsWithinTheSpeedLimit) {
  Connect();
  const JointVector home = HomePose();
  EXPECT_TRUE(cell_->ArmJointPositions().isApprox(home, 1e-12));
  JointVector target = home;
  target[0] += 0.05;
  target[2] -= 0.03;
  target[5] += 0.04;
  cell_->SetArmJointTargets(target);
  ASSERT_TRUE(StepUntil([&] { return (cell_->ArmJointPositions() - target).norm() < 1e-9; }));
  EXPECT_TRUE(rig_.robot().q().isApprox(target, 1e-12));
  EXPECT_TRUE(cell_->PalmPose().isApprox(cell_->kinematics().FlangePose(target), 1e-9));

  const std::vector<testing::ReceivedPackage> packages = rig_.robot().received();
  ASSERT_GT(packages.size(), 10u);
  // One sequence for every package, hold or servo, starting at 1 and +1 each.
  EXPECT_EQ(packages.front().sequence, 1);
  for (std::size_t i = 1; i < packages.size(); ++i) {
    ASSERT_EQ(packages[i].sequence, packages[i - 1].sequence + 1) << "package " << i;
  }
  // Servo targets: never more than half the published speed x 8 ms per cycle from the last
  // (0.48 deg for base and shoulder, 0.72 deg for the others), ending exactly at the target.
  const double max_step[6] = {0.48, 0.48, 0.72, 0.72, 0.72, 0.72};
  JointVector previous = home;
  int servo = 0;
  for (const auto& p : packages) {
    if (p.mode != 1) continue;
    ++servo;
    for (int j = 0; j < 6; ++j) {
      EXPECT_LE(std::abs(p.q[j] - previous[j]), max_step[j] * std::numbers::pi / 180.0 + 1e-12)
          << "joint " << j;
    }
    previous = p.q;
  }
  // Joint 1 needs 0.05 rad / 0.0083776 rad per cycle: at least 6 servo packages.
  EXPECT_GE(servo, 6);
  EXPECT_TRUE(previous.isApprox(target, 1e-15));
  EXPECT_EQ(cell_->status().last_sequence, rig_.robot().received().back().sequence);
}

TEST_F(HardwareCellTest, FingerCommandsReachTheGripperRegisters) {
  Connect();
  // Pinch mode: count = angle / 1.2218 x 177 (gripper_calibration.h), force = (N - 15) x 5.7.
  cell_->SetFingerTarget(Finger::kA, kUpper * 100.0 / 177.0, 25.0);  // count 100, force 57
  cell_->SetFingerTarget(Finger::kB, kUpper * 50.0 / 177.0, 100.0);  // force clamped to 60 N
  cell_->SetFingerTarget(Finger::kC, 0.1, 5.0);                      // 14.49 -> 14; 15 N
  ASSERT_TRUE(StepUntil([&] { return rig_.gripper().command().actuators[0].position == 100; }));
  const tactile::RobotiqCommand c = rig_.gripper().command();
  EXPECT_EQ(c.mode, tactile::GripperMode::kPinch);
  EXPECT_TRUE(c.individual_finger_control);
  EXPECT_EQ(c.actuators[0].force, 57);
  EXPECT_EQ(c.actuators[1].position, 50);
  EXPECT_EQ(c.actuators[1].force, 255);  // (60 - 15) x 5.7 = 256.5, the register's top
  EXPECT_EQ(c.actuators[2].position, 14);
  EXPECT_EQ(c.actuators[2].force, 0);
  // The fingers get there; the measured angle comes back from the position counts.
  ASSERT_TRUE(StepUntil([&] {
    return std::abs(cell_->FingerAngle(Finger::kA) - kUpper * 100.0 / 177.0) < 1e-9 &&
           std::abs(cell_->FingerAngle(Finger::kC) - kUpper * 14.0 / 177.0) < 1e-9;
  }));
  EXPECT_GE(cell_->status().gripper_echoes_checked, 1u);
  const double a = cell_->FingerAngle(Finger::kA);
  EXPECT_TRUE(cell_->SensorFrame(Finger::kA)
                  .isApprox(cell_->PalmPose() *
                                cell_->gripper_kinematics().SensorFrameInPalm(Finger::kA, a, false),
                            1e-12));

  // Exploratory: basic mode, A open and straight, B and C closed (curled), the top force.
  cell_->SetExploratoryMode(true);
  ASSERT_TRUE(StepUntil([&] {
    return rig_.gripper().status().mode == tactile::GripperMode::kBasic &&
           rig_.gripper().command().actuators[1].position == 255;
  }));
  const tactile::RobotiqCommand e = rig_.gripper().command();
  EXPECT_EQ(e.actuators[0].position, 0);
  EXPECT_EQ(e.actuators[2].position, 255);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(e.actuators[i].force, 255);
  ASSERT_TRUE(StepUntil([&] { return cell_->FingerAngle(Finger::kB) > kUpper - 1e-9; }));
  EXPECT_TRUE(cell_->SensorFrame(Finger::kB)
                  .isApprox(cell_->PalmPose() * cell_->gripper_kinematics().SensorFrameInPalm(
                                                    Finger::kB, kUpper, /*exploratory=*/true),
                            1e-12));
}

TEST_F(HardwareCellTest, ForcesFollowTheSensorsWithTheSimulationsSigns) {
  Connect();
  rig_.daq(0).set_raw({0.5, -0.2, 3.0});
  rig_.daq(2).set_raw({0.0, 0.0, 1.25});
  ASSERT_TRUE(StepUntil([&] {
    return (cell_->DomeForceSensor(Finger::kA) - Eigen::Vector3d(0.5, -0.2, 3.0)).norm() < 1e-4 &&
           std::abs(cell_->DomeForceSensor(Finger::kC).z() - 1.25) < 1e-4;
  }));
  EXPECT_LT(cell_->DomeForceSensor(Finger::kB).norm(), 1e-4);
  // The palm points down with its x along the world's y (home pose) and finger A is straight:
  // A's sensor z (dome normal) = palm -x = world -y, sensor x (along the finger) = world -z,
  // sensor y = world +x. The force on the dome is the reading's negative in the world:
  // -(0.5 (0,0,-1) - 0.2 (1,0,0) + 3 (0,-1,0)) = (0.2, 3.0, 0.5).
  ASSERT_NEAR(cell_->FingerAngle(Finger::kA), 0.0, 1e-12);
  EXPECT_TRUE(cell_->DomeForceWorld(Finger::kA).isApprox(Eigen::Vector3d(0.2, 3.0, 0.5), 1e-3))
      << cell_->DomeForceWorld(Finger::kA).transpose();
  // And TactileCell's definition, DomeForceSensor = -(R^T DomeForceWorld), holds for every finger.
  for (Finger f : tactile::kFingers) {
    const Eigen::Matrix3d r = cell_->SensorFrame(f).linear();
    EXPECT_TRUE(
        (-(r.transpose() * cell_->DomeForceWorld(f))).isApprox(cell_->DomeForceSensor(f), 1e-9) ||
        cell_->DomeForceSensor(f).norm() < 1e-9);
  }
}

TEST_F(HardwareCellTest, StepsTakeTheWholeSensorStreamStampedAtTheDaqsRate) {
  CellConfig config = rig_.Config();
  config.optoforce.rate_hz = 1000;  // the DAQ's fastest: eight samples per 125 Hz cycle
  Connect(config);
  rig_.daq(0).set_raw({0.0, 0.0, 1.5});
  ASSERT_TRUE(StepUntil([&] { return std::abs(cell_->DomeForceSensor(Finger::kA).z() - 1.5) < 1e-4; }));
  std::vector<tactile::OptoForceSample> stream;
  const double t_begin = cell_->time_s();
  for (int i = 0; i < 60; ++i) {
    cell_->Step();
    const auto& cycle = cell_->LastCycleSamples(Finger::kA);
    stream.insert(stream.end(), cycle.begin(), cycle.end());
    // The cycle's reading is the mean of its samples (all 1.5 N here) and the peak their largest.
    EXPECT_NEAR(cell_->DomeForceSensor(Finger::kA).z(), 1.5, 1e-4);
    EXPECT_NEAR(cell_->DomeForceSensorPeak(Finger::kA).z(), 1.5, 1e-4);
  }
  const double elapsed = cell_->time_s() - t_begin;
  ASSERT_GT(elapsed, 0.2);
  // Every sample of the stream, not one per cycle: loopback loses none, so the DAQ counters run
  // on by one and the count matches 1 kHz over the time stepped (a few may still be in flight).
  ASSERT_GE(stream.size(), static_cast<std::size_t>(0.8 * elapsed * 1000));
  EXPECT_LE(stream.size(), static_cast<std::size_t>(1.1 * elapsed * 1000) + 10);
  std::size_t evenly_spaced = 0;
  for (std::size_t i = 1; i < stream.size(); ++i) {
    EXPECT_EQ(stream[i].counter, stream[i - 1].counter + 1) << "sample " << i;
    ASSERT_GT(stream[i].time, stream[i - 1].time) << "sample " << i << ": stamps strictly increase";
    // Stamped from the counter: 1 ms apart, whenever the datagrams arrived.
    if (std::abs(stream[i].time - stream[i - 1].time - 1e-3) < 1e-9) ++evenly_spaced;
    EXPECT_NEAR(stream[i].force.z(), 1.5, 1e-4);
  }
  EXPECT_GE(evenly_spaced, 9 * (stream.size() - 1) / 10) << "of " << stream.size() - 1 << " gaps";
  // No stamp lies in the future of the cell's clock.
  EXPECT_LE(stream.back().time, cell_->time_s() + 1e-9);
}

TEST_F(HardwareCellTest, ZeroSensorsBiasesEveryDaqAndLogsWhy) {
  Connect();
  const int before = rig_.daq(1).biases();
  for (std::size_t i = 0; i < 3; ++i) rig_.daq(i).set_raw({0.1, 0.0, 0.7});
  ASSERT_TRUE(StepUntil([&] { return std::abs(cell_->DomeForceSensor(Finger::kB).z() - 0.7) < 1e-4; }));
  cell_->ZeroSensors("test reset");
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(rig_.daq(i).biases(), before + 1) << "DAQ " << i;
  // The reading right after is already zeroed: nothing from before the bias is averaged in.
  for (Finger f : tactile::kFingers) EXPECT_LT(cell_->DomeForceSensor(f).norm(), 1e-4) << FingerName(f);
  cell_->Step();
  for (Finger f : tactile::kFingers) EXPECT_LT(cell_->DomeForceSensor(f).norm(), 1e-4) << FingerName(f);
  const auto events = Events();
  EXPECT_TRUE(std::any_of(events.begin(), events.end(), [](const SafetyEvent& e) {
    return e.type == SafetyEventType::kNote && e.subject == "sensors" &&
           e.message.find("test reset") != std::string::npos;
  }));
}

TEST_F(HardwareCellTest, RefusedArmCommandsAreLoggedAndTheArmStays) {
  Connect();
  const JointVector home = HomePose();
  JointVector nan = home;
  nan[1] = std::nan("");
  Error e = Thrown([&] { cell_->SetArmJointTargets(nan); });
  EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
  EXPECT_THAT(e.what(), HasSubstr("joint 2 (shoulder) is NaN"));
  JointVector beyond = home;
  beyond[2] = 3.5;  // the elbow is limited to +-180 deg
  e = Thrown([&] { cell_->SetArmJointTargets(beyond); });
  EXPECT_THAT(e.what(), HasSubstr("joint 3 (elbow)"));
  EXPECT_THAT(e.what(), HasSubstr("outside its limits"));
  JointVector turned = home;
  turned[0] += std::numbers::pi / 2;  // the palm swings out of the box
  e = Thrown([&] { cell_->SetArmJointTargets(turned); });
  EXPECT_THAT(e.what(), HasSubstr("outside the workspace box"));
  for (int i = 0; i < 20; ++i) cell_->Step();
  EXPECT_TRUE(rig_.robot().q().isApprox(home, 1e-15));
  for (const auto& p : rig_.robot().received()) EXPECT_EQ(p.mode, 0);
  EXPECT_EQ(Thrown([&] { cell_->SetFingerTarget(Finger::kB, std::nan(""), 20.0); }).code(),
            ErrorCode::kInvalidArgument);

  const auto events = Events();
  int refused = 0;
  for (const auto& ev : events) {
    if (ev.type != SafetyEventType::kCommandRefused) continue;
    ++refused;
    EXPECT_EQ(ev.client, "agent-1");
    if (refused == 1) {
      ASSERT_EQ(ev.received.size(), 6u);
      EXPECT_TRUE(std::isnan(ev.received[1]));
      EXPECT_THAT(ev.message, HasSubstr("NaN"));
    }
  }
  EXPECT_EQ(refused, 4);
}

TEST_F(HardwareCellTest, IntermediateTargetsLeavingTheBoxAreRefusedAndTheArmHolds) {
  Connect();
  // A full turn of the base ends where it started, inside the box, but the way there leaves it.
  JointVector around = HomePose();
  around[0] += around[0] <= 0.0 ? 2 * std::numbers::pi : -2 * std::numbers::pi;
  cell_->SetArmJointTargets(around);
  bool refused = false;
  for (int i = 0; i < 1000 && !refused; ++i) {
    try {
      cell_->Step();
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
      EXPECT_THAT(e.what(), HasSubstr("the next arm target on the way refused"));
      refused = true;
    }
  }
  ASSERT_TRUE(refused);
  EXPECT_FALSE(cell_->status().servoing);
  const std::size_t before = rig_.robot().received_count();
  for (int i = 0; i < 5; ++i) cell_->Step();  // no fault: the cell steps on, holding
  const auto packages = rig_.robot().received();
  for (std::size_t i = before; i < packages.size(); ++i) EXPECT_EQ(packages[i].mode, 0);
  EXPECT_FALSE(cell_->fault());
}

TEST_F(HardwareCellTest, TheMotionPrimitivesRunOnItUnchanged) {
  Connect();
  tactile::Primitives primitives(*cell_);
  Eigen::Isometry3d target = cell_->PalmPose();
  target.translation() += Eigen::Vector3d(0.03, -0.02, -0.05);
  ASSERT_TRUE(primitives.MovePalmLinear(target, 0.05));
  primitives.Wait(0.1);
  EXPECT_LT((cell_->PalmPose().translation() - target.translation()).norm(), 1e-6);
  EXPECT_TRUE(cell_->PalmPose().linear().isApprox(target.linear(), 1e-6));
  // Exploratory mode as the probes use it: A straight, B and C curled out of the way.
  const Eigen::Isometry3d palm_from_sensor =
      tactile::SettleExploratoryFinger(*cell_, primitives, 3.0);
  EXPECT_TRUE(palm_from_sensor.isApprox(
      cell_->gripper_kinematics().SensorFrameInPalm(Finger::kA, 0.0, true), 1e-9));
  EXPECT_GT(cell_->FingerAngle(Finger::kB), kUpper - 1e-9);
  EXPECT_GT(cell_->FingerAngle(Finger::kC), kUpper - 1e-9);
  EXPECT_FALSE(cell_->fault());
}

TEST_F(HardwareCellTest, ThePrimitivesMoveInTheWorldWhenTheRobotBaseIsNotItsOrigin) {
  // A base 3 cm below the table top, shifted and turned 5 degrees: the primitives plan world
  // poses, the kinematics work in the base frame.
  CellConfig config = rig_.Config();
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translate(Eigen::Vector3d(0.02, -0.01, -0.03));
  base.rotate(Eigen::AngleAxisd(5.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()));
  config.calibration.robot_base = base;
  config.calibration.table_height_m = 0.03;
  Connect(config);
  EXPECT_TRUE(cell_->PalmPose().isApprox(base * cell_->kinematics().FlangePose(cell_->ArmJointPositions()), 1e-9));
  tactile::Primitives primitives(*cell_);
  const Eigen::Isometry3d target = tactile::Primitives::PalmDown(Eigen::Vector2d(0.78, 0.05), 0.2, 0.30);
  ASSERT_TRUE(primitives.MovePalmLinear(target, 0.1));
  primitives.Wait(0.1);
  EXPECT_LT((cell_->PalmPose().translation() - target.translation()).norm(), 1e-6)
      << cell_->PalmPose().translation().transpose();
  EXPECT_TRUE(cell_->PalmPose().linear().isApprox(target.linear(), 1e-6));
  EXPECT_FALSE(cell_->fault());
}

TEST_F(HardwareCellTest, ConnectFailsCleanlyWhenADeviceIsMissing) {
  CellConfig config = rig_.Config();
  config.gripper.port = 1;  // nothing listens there
  cell_ = std::make_unique<HardwareCell>(config);
  const Error e = Thrown([&] { cell_->Connect(); });
  EXPECT_EQ(e.code(), ErrorCode::kUnavailable);
  EXPECT_THAT(e.what(), HasSubstr("Robotiq gripper"));
  EXPECT_FALSE(cell_->connected());
  EXPECT_TRUE(WaitUntil([&] { return rig_.rtde().client_count() == 0; }));
  EXPECT_EQ(Thrown([&] { cell_->Step(); }).code(), ErrorCode::kFailedPrecondition);
  // With the gripper where it is, the same cell connects.
  cell_ = std::make_unique<HardwareCell>(rig_.Config());
  EXPECT_NO_THROW(cell_->Connect());
}

TEST_F(HardwareCellTest, ARateTheControllerCannotGiveIsRefused) {
  CellConfig config = rig_.Config();
  config.control_rate_hz = 500;  // the emulated controller is a CB3 (3.15): 125 Hz at most
  cell_ = std::make_unique<HardwareCell>(config);
  const Error e = Thrown([&] { cell_->Connect(); });
  EXPECT_EQ(e.code(), ErrorCode::kFailedPrecondition);
  EXPECT_THAT(e.what(), HasSubstr("at most 125 Hz"));
  EXPECT_FALSE(cell_->connected());
}

}  // namespace
}  // namespace liftgym::bridge::cell
