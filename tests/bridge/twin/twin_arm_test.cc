// The twin's UR10 through the real RtdeClient and DashboardClient: the control script's
// semantics (servo within the published joint speed limits, hold), the robot-side watchdog,
// protective and emergency stops and their recovery through the dashboard.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "liftgym/bridge/rtde/dashboard.h"
#include "liftgym/env/errors.h"
#include "twin_test_support.h"

namespace liftgym::bridge::twin {
namespace {

using namespace testing;
using rtde::RtdeState;
using rtde::Vector6d;

// UR10 joint speed limits, published (shared/reference/hardware.md): 120 deg/s base and
// shoulder, 180 deg/s elbow and wrists.
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::array<double, 6> kPublishedSpeedLimit{120 * kDeg, 120 * kDeg, 180 * kDeg,
                                                     180 * kDeg, 180 * kDeg, 180 * kDeg};

// safety_status_bits as the RTDE guide numbers them: bit 0 normal, 2 protective stopped,
// 6 robot emergency stopped, 7 emergency stopped, 10 stopped due to safety.
constexpr std::uint32_t kBitsNormal = 0x001;
constexpr std::uint32_t kBitsProtectiveStop = 0x404;
constexpr std::uint32_t kBitsEmergencyStop = 0x4C0;
// safety_mode and robot_mode numbers (RTDE guide / UR client library).
constexpr std::int32_t kSafetyModeNormal = 1, kSafetyModeProtectiveStop = 3,
                       kSafetyModeRobotEmergencyStop = 7;
constexpr std::int32_t kRobotModePowerOff = 3, kRobotModeRunning = 7;
// runtime_state: 1 stopped, 2 playing, 4 paused.
constexpr std::uint32_t kRuntimeStopped = 1, kRuntimePlaying = 2, kRuntimePaused = 4;
// output_int_register_1: the script state (ur_control_registers.h): 0 not running, 1 holding,
// 2 servoing.
constexpr std::int32_t kNotRunning = 0, kHolding = 1, kServoing = 2;

std::int32_t ScriptState(const RtdeState& s) {
  return s.Get<std::int32_t>("output_int_register_1");
}
bool ScriptIs(const RtdeState& s, std::int32_t state) { return ScriptState(s) == state; }

std::unique_ptr<rtde::DashboardClient> ConnectDashboard(const DigitalTwin& twin) {
  rtde::DashboardClientOptions o;
  o.port = twin.ports().dashboard;
  auto c = std::make_unique<rtde::DashboardClient>(o);
  c->Connect();
  return c;
}

TEST(TwinArm, ServoFollowsTheRegistersWithinThePublishedSpeedLimits) {
  DigitalTwin twin(TestOptions());
  ArmDriver arm(twin.ports().rtde);
  RtdeState s;
  // The first input package starts the program (the script's watchdog then armed).
  ASSERT_TRUE(arm.WaitForState([](const RtdeState& x) { return ScriptIs(x, kHolding); }, &s));
  EXPECT_TRUE(twin.rtde_emulator().watchdog_armed());

  const Vector6d q0 = s.Get<Vector6d>("actual_q");
  // Steps of 10 degrees (5 on the shoulder): several cycles' worth at the speed limits.
  const std::array<double, 6> step{10 * kDeg,  -5 * kDeg, 10 * kDeg,
                                   -10 * kDeg, 10 * kDeg, 10 * kDeg};
  Joints goal{};
  for (std::size_t i = 0; i < 6; ++i) goal[i] = q0[i] + step[i];
  arm.Servo(goal);

  std::vector<RtdeState> trace;
  ASSERT_TRUE(arm.WaitForState(
      [&](const RtdeState& x) {
        trace.push_back(x);
        const auto& a = x.Get<Vector6d>("actual_q");
        for (std::size_t i = 0; i < 6; ++i) {
          if (std::abs(a[i] - goal[i]) > 2e-3) return false;
        }
        return true;
      },
      &s));
  EXPECT_TRUE(ScriptIs(s, kServoing));
  EXPECT_EQ(s.Get<std::int32_t>("output_int_register_0") > 0, true);  // the echoed sequence
  ASSERT_GE(trace.size(), 3u);

  std::array<bool, 6> at_limit{};
  double max_lag = 0;
  for (std::size_t k = 1; k < trace.size(); ++k) {
    const double dt = trace[k].Get<double>("timestamp") - trace[k - 1].Get<double>("timestamp");
    const double packages = static_cast<double>(trace[k].counter - trace[k - 1].counter);
    // CB3: one package every 8 ms of controller time.
    EXPECT_NEAR(dt, 0.008 * packages, 1e-6);
    const auto& t1 = trace[k].Get<Vector6d>("target_q");
    const auto& t0 = trace[k - 1].Get<Vector6d>("target_q");
    const auto& a1 = trace[k].Get<Vector6d>("actual_q");
    for (std::size_t i = 0; i < 6; ++i) {
      const double moved = std::abs(t1[i] - t0[i]);
      EXPECT_LE(moved, kPublishedSpeedLimit[i] * dt + 1e-9) << "joint " << i << " at package " << k;
      if (moved >= 0.99 * kPublishedSpeedLimit[i] * dt) at_limit[i] = true;
      max_lag = std::max(max_lag, std::abs(a1[i] - t1[i]));
    }
  }
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_TRUE(at_limit[i]) << "joint " << i << " never moved at its speed limit";
  }
  // The arm tracks its targets closely and arrives no sooner than the limit allows.
  EXPECT_LT(max_lag, 0.05);
  const double elapsed = s.Get<double>("timestamp") - trace.front().Get<double>("timestamp");
  EXPECT_GE(elapsed, 10 * kDeg / kPublishedSpeedLimit[0] - 0.016);
  const auto& a = s.Get<Vector6d>("actual_q");
  const auto& a_first = trace.front().Get<Vector6d>("actual_q");
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_LE(std::abs(a[i] - a_first[i]) / elapsed, kPublishedSpeedLimit[i] * 1.05)
        << "joint " << i;
  }

  // Hold: the arm stands still where it is.
  arm.Hold();
  ASSERT_TRUE(arm.WaitForState([](const RtdeState& x) {
    if (!ScriptIs(x, kHolding)) return false;
    for (double v : x.Get<Vector6d>("target_qd")) {
      if (v != 0.0) return false;
    }
    return true;
  }));
}

TEST(TwinArm, ServojSpreadsAStepOverTheCycle) {
  // servoj(q, t = 8 ms): a step smaller than the speed limit allows in a cycle is spread over
  // the cycle at a constant rate, not taken at full speed in the first millisecond.
  DigitalTwin twin(TestOptions());
  ArmDriver arm(twin.ports().rtde);
  RtdeState s;
  ASSERT_TRUE(arm.WaitForState([](const RtdeState& x) { return ScriptIs(x, kHolding); }, &s));
  const Vector6d q0 = s.Get<Vector6d>("target_q");  // where the controller holds the joints
  Joints goal{};
  for (std::size_t i = 0; i < 6; ++i) goal[i] = q0[i];
  const double step = 0.2 * kDeg;  // a fifth of what joint 0 may move in 8 ms
  goal[0] += step;
  arm.Servo(goal);
  ASSERT_TRUE(arm.WaitForState(
      [&](const RtdeState& x) { return std::abs(x.Get<Vector6d>("target_q")[0] - goal[0]) < 1e-9; }, &s));
  // The package that shows the target reached was published at the end of the cycle that moved
  // there: the joint still moves at step / 8 ms (the old jump read 0 here).
  EXPECT_NEAR(s.Get<Vector6d>("target_qd")[0], step / 0.008, 0.01 * step / 0.008);
  for (std::size_t i = 1; i < 6; ++i) EXPECT_NEAR(s.Get<Vector6d>("target_qd")[i], 0.0, 1e-12) << "joint " << i;
}

TEST(TwinArm, ESeriesPublishesEveryTwoMilliseconds) {
  DigitalTwinOptions o = TestOptions();
  o.e_series = true;
  DigitalTwin twin(o);
  ArmDriver arm(twin.ports().rtde, rtde::kESeriesFrequencyHz);
  EXPECT_EQ(arm.client().controller_version().major, 5u);
  RtdeState prev = arm.State();
  int consecutive = 0;
  for (int k = 0; k < 50; ++k) {
    const RtdeState s = arm.State();
    const double packages = static_cast<double>(s.counter - prev.counter);
    EXPECT_NEAR(s.Get<double>("timestamp") - prev.Get<double>("timestamp"), 0.002 * packages, 1e-6);
    if (s.counter == prev.counter + 1) ++consecutive;
    prev = s;
  }
  EXPECT_GT(consecutive, 0);
}

TEST(TwinArm, WatchdogStopsTheProgramAndTheArmWhenTheBridgeGoesSilent) {
  DigitalTwin twin(TestOptions());
  ArmDriver arm(twin.ports().rtde);
  RtdeState s;
  ASSERT_TRUE(arm.WaitForState([](const RtdeState& x) { return ScriptIs(x, kHolding); }, &s));
  const Vector6d q0 = s.Get<Vector6d>("actual_q");
  Joints goal{q0[0] + 2.0, q0[1], q0[2], q0[3], q0[4], q0[5]};  // a long swing of the base
  arm.Servo(goal);
  ASSERT_TRUE(
      arm.WaitForState([](const RtdeState& x) { return x.Get<Vector6d>("target_qd")[0] > 1.0; }));

  arm.SetSending(false);  // the bridge dies
  ASSERT_TRUE(arm.WaitForState(
      [](const RtdeState& x) {
        return ScriptIs(x, kNotRunning) && x.Get<std::uint32_t>("runtime_state") == kRuntimeStopped;
      },
      &s));
  EXPECT_TRUE(twin.rtde_emulator().watchdog_tripped());
  EXPECT_EQ(twin.RobotState().watchdog_trips, 1u);
  // The arm decelerates to a stand-still well short of the goal.
  ASSERT_TRUE(arm.WaitForState(
      [](const RtdeState& x) {
        for (double v : x.Get<Vector6d>("target_qd")) {
          if (v != 0.0) return false;
        }
        return true;
      },
      &s));
  const double stopped_at = s.Get<Vector6d>("target_q")[0];
  EXPECT_LT(stopped_at - q0[0], 1.2);

  // The bridge comes back: nothing moves until the operator plays the program again.
  arm.SetSending(true);
  const double t = twin.sim_time_s();
  ASSERT_TRUE(twin.WaitForSimTime(t + 0.3, kSafetyNet));
  s = arm.State();
  EXPECT_TRUE(ScriptIs(s, kNotRunning));
  EXPECT_NEAR(s.Get<Vector6d>("target_q")[0], stopped_at, 1e-9);

  auto dashboard = ConnectDashboard(twin);
  EXPECT_EQ(dashboard->GetProgramState().state, rtde::ProgramState::kStopped);
  dashboard->Play();
  EXPECT_TRUE(arm.WaitForState([](const RtdeState& x) { return ScriptIs(x, kServoing); }));
  EXPECT_FALSE(twin.rtde_emulator().watchdog_tripped());  // armed again by the program
  EXPECT_TRUE(arm.MoveTo(goal));
}

TEST(TwinArm, ProtectiveStopIgnoresServoUntilUnlockedThroughTheDashboard) {
  // The documented rule is 5 s (the default); 2 s here keeps the time the test's keepalive must
  // not stall (the robot-side watchdog would stop the program) short on a loaded machine.
  EXPECT_EQ(DigitalTwinOptions{}.protective_stop_unlock_delay_s, 5.0);
  DigitalTwinOptions options = TestOptions();
  options.protective_stop_unlock_delay_s = 2.0;
  DigitalTwin twin(options);
  ArmDriver arm(twin.ports().rtde);
  RtdeState s;
  ASSERT_TRUE(arm.WaitForState([](const RtdeState& x) { return ScriptIs(x, kHolding); }, &s));
  const Vector6d q0 = s.Get<Vector6d>("actual_q");

  twin.InjectProtectiveStop();
  const double stop_time = twin.sim_time_s();
  ASSERT_TRUE(arm.WaitForState(
      [](const RtdeState& x) {
        return x.Get<std::uint32_t>("safety_status_bits") == kBitsProtectiveStop;
      },
      &s));
  EXPECT_EQ(s.Get<std::int32_t>("safety_mode"), kSafetyModeProtectiveStop);
  EXPECT_EQ(s.Get<std::uint32_t>("runtime_state"), kRuntimePaused);
  const Vector6d held = s.Get<Vector6d>("target_q");

  Joints goal{q0[0] + 0.1, q0[1], q0[2], q0[3], q0[4], q0[5]};
  arm.Servo(goal);
  ASSERT_TRUE(twin.WaitForSimTime(twin.sim_time_s() + 0.3, kSafetyNet));
  s = arm.State();
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(s.Get<Vector6d>("target_q")[i], held[i]);

  auto dashboard = ConnectDashboard(twin);
  EXPECT_EQ(dashboard->GetSafetyMode(), rtde::SafetyMode::kProtectiveStop);
  // Not within the delay of the stop.
  try {
    dashboard->UnlockProtectiveStop();
    ADD_FAILURE() << "unlock within 5 s of the stop was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kFailedPrecondition) << e.what();
  }
  ASSERT_TRUE(twin.WaitForSimTime(stop_time + 2.05, kSafetyNet));
  dashboard->UnlockProtectiveStop();
  ASSERT_TRUE(arm.WaitForState(
      [](const RtdeState& x) {
        return x.Get<std::uint32_t>("safety_status_bits") == kBitsNormal &&
               x.Get<std::uint32_t>("runtime_state") == kRuntimePlaying;
      },
      &s))
      << "watchdog trips " << twin.RobotState().watchdog_trips << ", program state "
      << static_cast<int>(twin.RobotState().program_state) << ", safety bits "
      << twin.RobotState().safety_status_bits;
  EXPECT_EQ(s.Get<std::int32_t>("safety_mode"), kSafetyModeNormal);
  EXPECT_TRUE(arm.MoveTo(goal));
  const std::vector<std::string> log = twin.dashboard_emulator().commands_received();
  EXPECT_EQ(std::count(log.begin(), log.end(), "unlock protective stop"), 2);
}

TEST(TwinArm, EmergencyStopNeedsReleasePowerOnBrakeReleaseAndPlay) {
  DigitalTwin twin(TestOptions());
  ArmDriver arm(twin.ports().rtde);
  RtdeState s;
  ASSERT_TRUE(arm.WaitForState([](const RtdeState& x) { return ScriptIs(x, kHolding); }, &s));

  twin.InjectEmergencyStop();
  ASSERT_TRUE(arm.WaitForState(
      [](const RtdeState& x) {
        return x.Get<std::uint32_t>("safety_status_bits") == kBitsEmergencyStop;
      },
      &s));
  EXPECT_EQ(s.Get<std::int32_t>("safety_mode"), kSafetyModeRobotEmergencyStop);
  EXPECT_EQ(s.Get<std::int32_t>("robot_mode"), kRobotModePowerOff);
  EXPECT_TRUE(ScriptIs(s, kNotRunning));

  auto dashboard = ConnectDashboard(twin);
  EXPECT_THROW(dashboard->Play(), Error);
  dashboard->PowerOn();  // refused by the controller while the button is pressed
  EXPECT_EQ(dashboard->GetRobotMode(), rtde::RobotMode::kPowerOff);

  twin.ReleaseEmergencyStop();
  EXPECT_EQ(dashboard->GetSafetyMode(), rtde::SafetyMode::kNormal);
  EXPECT_THROW(dashboard->Play(), Error);  // still powered off
  dashboard->PowerOn();
  EXPECT_EQ(dashboard->GetRobotMode(), rtde::RobotMode::kIdle);
  dashboard->BrakeRelease();
  EXPECT_EQ(dashboard->GetRobotMode(), rtde::RobotMode::kRunning);
  dashboard->Play();
  ASSERT_TRUE(arm.WaitForState([](const RtdeState& x) {
    return ScriptIs(x, kHolding) && x.Get<std::int32_t>("robot_mode") == kRobotModeRunning &&
           x.Get<std::uint32_t>("safety_status_bits") == kBitsNormal;
  }));
}

TEST(TwinArm, ReportsTheFlangePoseAsUrAxisAngle) {
  DigitalTwin twin(TestOptions());
  ArmDriver arm(twin.ports().rtde);
  const RtdeState s = arm.State();
  const Vector6d pose = s.Get<Vector6d>("actual_TCP_pose");
  // Home: palm down 0.35 m above (0.75, 0): z of the palm along world -z, y along world +x, so
  // the rotation is a half turn about (1, 1, 0) / sqrt(2): rotation vector pi (0.7071, 0.7071, 0).
  EXPECT_NEAR(pose[0], 0.75, 2e-3);
  EXPECT_NEAR(pose[1], 0.0, 2e-3);
  EXPECT_NEAR(pose[2], 0.35, 2e-3);
  const double r = std::numbers::pi / std::sqrt(2.0);
  // A half turn's axis has no sign: accept both.
  const double sign = pose[3] >= 0 ? 1.0 : -1.0;
  EXPECT_NEAR(pose[3], sign * r, 1e-2);
  EXPECT_NEAR(pose[4], sign * r, 1e-2);
  EXPECT_NEAR(pose[5], 0.0, 1e-2);
}

TEST(TwinArm, RtdeDropClosesTheConnectionAndTheClientReconnects) {
  DigitalTwin twin(TestOptions());
  ArmDriver arm(twin.ports().rtde);
  ASSERT_TRUE(arm.WaitForState([](const RtdeState& x) { return ScriptIs(x, kHolding); }));
  twin.DropRtdeConnections();
  ASSERT_TRUE(WaitUntil([&] { return !arm.client().connected(); }));
  arm.client().Reconnect();
  EXPECT_NO_THROW(arm.State());
}

}  // namespace
}  // namespace liftgym::bridge::twin
