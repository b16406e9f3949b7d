// A loopback tactile cell for HardwareCell's tests: the real device emulators (RTDE + dashboard,
// Modbus TCP, three OptoForce DAQs) with simple backends of the test's own:
//  * FakeUr10: a UR10 running the liftgym control script: actual_q moves toward the servo
//    targets at the published joint speeds, the script echoes the sequence number, the
//    robot-side watchdog (armed when the program starts) stops it; safety states on demand;
//  * ModelBackedGripper on the wall clock (the Robotiq helper's controller model);
//  * SettableForceDaq: a fingertip sensor whose reading the test sets, with zeroing.
#pragma once

#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "support/poll.h"
#include "liftgym/bridge/cell/cell_config.h"
#include "liftgym/bridge/optoforce/optoforce_udp_emulator.h"
#include "liftgym/bridge/robotiq/model_backed_gripper.h"
#include "liftgym/bridge/robotiq/robotiq_modbus_emulator.h"
#include "liftgym/bridge/rtde/dashboard.h"
#include "liftgym/bridge/rtde/rtde_emulator.h"
#include "liftgym/bridge/ur_control_registers.h"
#include "tactile/ur10_kinematics.h"

namespace liftgym::bridge::cell::testing {

using namespace std::chrono_literals;
using tactile::JointVector;

/// Safety net for waits; never a statement about speed.
inline constexpr auto kSafetyNet = std::chrono::milliseconds(10000);

inline bool WaitUntil(const std::function<bool()>& pred,
                      std::chrono::milliseconds timeout = kSafetyNet) {
  return liftgym::testing::PollUntil(pred, timeout);
}

/// Palm down above (0.75, 0) at 0.35 m, as the simulated envs' home pose: inside the default box.
inline JointVector HomePose() {
  JointVector seed;
  seed << 0, -1.2, 1.6, -1.97, -1.57, 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = Eigen::Vector3d(0, 1, 0);
  pose.linear().col(1) = Eigen::Vector3d(1, 0, 0);
  pose.linear().col(2) = Eigen::Vector3d(0, 0, -1);
  pose.translation() = Eigen::Vector3d(0.75, 0.0, 0.35);
  return *tactile::Ur10Kinematics().SolveIkClosestToSeed(pose, seed).q;
}

/// One input package as the fake robot received it.
struct ReceivedPackage {
  std::int32_t sequence = 0;
  std::int32_t mode = 0;
  JointVector q = JointVector::Zero();
};

class FakeUr10 final : public rtde::RtdeRobotBackend, public rtde::DashboardBackend {
 public:
  static constexpr double kPeriod = 1.0 / 125.0;
  /// The script arms rtde_set_watchdog at ur::kWatchdogMinFrequencyHz (10 Hz); the fake arms a
  /// lenient 2 Hz, so that a test on this shared machine does not depend on the keepalive thread
  /// being scheduled every 100 ms. The mechanism is the same.
  static constexpr double kWatchdogHz = 2.0;

  explicit FakeUr10(const JointVector& q0) : q_(q0), target_(q0) {}
  void set_emulator(rtde::RtdeEmulator* emulator) { emulator_ = emulator; }

  // --- RTDE: one call per controller cycle ---
  rtde::RtdeRobotOutputs Outputs() override {
    std::lock_guard lock(mu_);
    const JointVector limits = tactile::Ur10Parameters{}.VelocityLimits();
    JointVector qd = JointVector::Zero();
    if (running_ && safety_mode_ == 1 && mode_ == static_cast<int>(ur::ControlMode::kServoJoints)) {
      for (int i = 0; i < 6; ++i) {
        const double step =
            std::clamp(target_[i] - q_[i], -limits[i] * kPeriod, limits[i] * kPeriod);
        q_[i] += step;
        qd[i] = step / kPeriod;
      }
    }
    time_ += kPeriod;
    rtde::RtdeRobotOutputs o;
    o.timestamp = time_;
    for (int i = 0; i < 6; ++i) {
      o.actual_q[static_cast<std::size_t>(i)] = q_[i];
      o.actual_qd[static_cast<std::size_t>(i)] = qd[i];
    }
    o.safety_mode = safety_mode_;
    o.safety_status_bits = safety_bits_;
    o.runtime_state = static_cast<std::uint32_t>(running_ ? rtde::RuntimeState::kPlaying
                                                          : rtde::RuntimeState::kStopped);
    o.output_int_register[ur::kEchoRegister] = echo_;
    o.output_int_register[ur::kScriptStateRegister] = static_cast<std::int32_t>(
        !running_ ? ur::ScriptState::kNotRunning
                  : (mode_ == 1 ? ur::ScriptState::kServoing : ur::ScriptState::kHolding));
    return o;
  }
  void OnInputs(const rtde::RtdeRobotInputs& in) override {
    std::lock_guard lock(mu_);
    ReceivedPackage p;
    p.sequence = in.input_int_register[ur::kSequenceRegister];
    p.mode = in.input_int_register[ur::kModeRegister];
    for (int i = 0; i < 6; ++i) {
      p.q[i] =
          in.input_double_register[static_cast<std::size_t>(ur::kFirstJointTargetRegister + i)];
    }
    received_.push_back(p);
    if (!running_) return;  // no script reads the registers
    echo_ = p.sequence;
    mode_ = p.mode;
    if (p.mode == static_cast<int>(ur::ControlMode::kServoJoints)) target_ = p.q;
  }
  void OnWatchdogTimeout() override {
    std::lock_guard lock(mu_);
    running_ = false;  // rtde_set_watchdog(..., "stop")
    mode_ = 0;
    ++watchdog_stops_;
  }

  // --- dashboard ---
  rtde::RobotMode robot_mode() override { return rtde::RobotMode::kRunning; }
  rtde::SafetyMode safety_mode() override {
    std::lock_guard lock(mu_);
    return static_cast<rtde::SafetyMode>(safety_mode_);
  }
  rtde::ProgramStatus program_status() override {
    std::lock_guard lock(mu_);
    return {running_ ? rtde::ProgramState::kPlaying : rtde::ProgramState::kStopped, "liftgym.urp"};
  }
  bool UnlockProtectiveStop() override {
    std::lock_guard lock(mu_);
    if (safety_mode_ != static_cast<int>(rtde::SafetyMode::kProtectiveStop)) return false;
    SetNormalLocked();
    ++unlocks_;
    return true;
  }
  void CloseSafetyPopup() override {}
  void PowerOn() override {}
  void PowerOff() override {}
  void BrakeRelease() override {}
  bool Play() override {
    {
      std::lock_guard lock(mu_);
      if (safety_mode_ != 1) return false;
      running_ = true;
      mode_ = 0;
      ++plays_;
    }
    // The script's first line arms the robot-side watchdog.
    if (emulator_) emulator_->ArmWatchdog("input_int_register_0", kWatchdogHz);
    return true;
  }
  bool Stop() override {
    std::lock_guard lock(mu_);
    running_ = false;
    return true;
  }
  bool Pause() override { return false; }

  // --- what the test does to the robot ---
  void ProtectiveStop() {
    std::lock_guard lock(mu_);
    safety_mode_ = static_cast<int>(rtde::SafetyMode::kProtectiveStop);
    safety_bits_ = rtde::kSafetyProtectiveStopped;
  }
  void EmergencyStop() {
    std::lock_guard lock(mu_);
    safety_mode_ = static_cast<int>(rtde::SafetyMode::kRobotEmergencyStop);
    safety_bits_ = rtde::kSafetyRobotEmergencyStopped | rtde::kSafetyEmergencyStopped;
    running_ = false;  // an emergency stop ends the program
  }
  /// The robot's safety state back to normal by itself (the bridge must not clear on that).
  void ClearSafety() {
    std::lock_guard lock(mu_);
    SetNormalLocked();
  }

  JointVector q() const {
    std::lock_guard lock(mu_);
    return q_;
  }
  bool running() const {
    std::lock_guard lock(mu_);
    return running_;
  }
  int mode() const {
    std::lock_guard lock(mu_);
    return mode_;
  }
  int plays() const {
    std::lock_guard lock(mu_);
    return plays_;
  }
  int unlocks() const {
    std::lock_guard lock(mu_);
    return unlocks_;
  }
  int watchdog_stops() const {
    std::lock_guard lock(mu_);
    return watchdog_stops_;
  }
  std::vector<ReceivedPackage> received() const {
    std::lock_guard lock(mu_);
    return received_;
  }
  std::size_t received_count() const {
    std::lock_guard lock(mu_);
    return received_.size();
  }

 private:
  void SetNormalLocked() {
    safety_mode_ = static_cast<int>(rtde::SafetyMode::kNormal);
    safety_bits_ = rtde::kSafetyNormal;
  }

  mutable std::mutex mu_;
  rtde::RtdeEmulator* emulator_ = nullptr;
  JointVector q_, target_;
  double time_ = 100.0;  // the controller has been up for a while
  bool running_ = false;
  int mode_ = 0;
  std::int32_t echo_ = 0;
  int safety_mode_ = 1;
  std::uint32_t safety_bits_ = rtde::kSafetyNormal;
  int plays_ = 0;
  int unlocks_ = 0;
  int watchdog_stops_ = 0;
  std::vector<ReceivedPackage> received_;
};

/// A fingertip sensor whose raw reading the test sets; zeroing subtracts the reading at the bias.
class SettableForceDaq final : public optoforce::OptoForceDaqBackend {
 public:
  std::array<double, 3> ReadForceN() override {
    std::lock_guard lock(mu_);
    return {raw_[0] - offset_[0], raw_[1] - offset_[1], raw_[2] - offset_[2]};
  }
  void OnBias() override {
    std::lock_guard lock(mu_);
    offset_ = raw_;
    ++biases_;
  }
  void OnClearBias() override {
    std::lock_guard lock(mu_);
    offset_ = {0, 0, 0};
  }
  void OnFilter(int index) override {
    std::lock_guard lock(mu_);
    filter_index_ = index;
  }
  void OnRate(int period_ms) override {
    std::lock_guard lock(mu_);
    period_ms_ = period_ms;
  }
  void set_raw(const std::array<double, 3>& f) {
    std::lock_guard lock(mu_);
    raw_ = f;
  }
  int biases() const {
    std::lock_guard lock(mu_);
    return biases_;
  }
  int period_ms() const {
    std::lock_guard lock(mu_);
    return period_ms_;
  }
  int filter_index() const {
    std::lock_guard lock(mu_);
    return filter_index_;
  }

 private:
  mutable std::mutex mu_;
  std::array<double, 3> raw_{0, 0, 0}, offset_{0, 0, 0};
  int biases_ = 0;
  int period_ms_ = 0;
  int filter_index_ = -1;
};

/// Every emulated device of the cell on loopback, ephemeral ports.
class CellRig {
 public:
  CellRig() : robot_(HomePose()) {
    rtde_ = std::make_unique<rtde::RtdeEmulator>(robot_);
    robot_.set_emulator(rtde_.get());
    dashboard_ = std::make_unique<rtde::DashboardEmulator>(robot_);
    robotiq::ModelBackedGripperOptions g;
    g.controller.activation_duration_s = 0.05;  // the real one takes seconds
    g.controller.mode_change_duration_s = 0.05;
    g.run_on_wall_clock = true;
    gripper_ = std::make_unique<robotiq::ModelBackedGripper>(g);
    robotiq::RobotiqModbusEmulatorOptions m;
    modbus_ = std::make_unique<robotiq::RobotiqModbusEmulator>(*gripper_, m);
    for (std::size_t i = 0; i < 3; ++i) {
      daqs_[i] = std::make_unique<SettableForceDaq>();
      optoforce::OptoForceUdpEmulatorOptions o;
      o.name = std::string("DAQ ") + "ABC"[i];
      o.sample_period_ms = 10;
      sensors_[i] = std::make_unique<optoforce::OptoForceUdpEmulator>(*daqs_[i], o);
    }
    static std::atomic<int> counter{0};
    log_path_ = ::testing::TempDir() + "/hardware_cell_" + std::to_string(::getpid()) + "_" +
                std::to_string(counter++) + ".jsonl";
    std::remove(log_path_.c_str());
  }
  ~CellRig() { std::remove(log_path_.c_str()); }

  /// The cell's config for this rig: loopback ports, sensors at 100 Hz, the program started on
  /// connect. The step watchdog gets 80 ms (of the robot-side watchdog's 100): this machine is
  /// shared, and the tests step from one thread.
  CellConfig Config() const {
    CellConfig c;
    c.log_path = log_path_;
    c.robot.host = "127.0.0.1";
    c.robot.rtde_port = rtde_->port();
    c.robot.dashboard_port = dashboard_->port();
    c.robot.play_program_on_connect = true;
    c.robot.silence_timeout = 1000ms;
    c.robot.state_timeout = 1000ms;
    c.gripper.port = modbus_->port();
    c.gripper.activation_timeout = 5000ms;
    c.gripper.echo_timeout = 500ms;
    c.optoforce.rate_hz = 100;
    c.optoforce.stale_after = 300ms;
    for (std::size_t i = 0; i < 3; ++i) c.optoforce.sensors[i].port = sensors_[i]->port();
    c.safety.step_watchdog_s = 0.08;
    return c;
  }

  FakeUr10& robot() { return robot_; }
  rtde::RtdeEmulator& rtde() { return *rtde_; }
  rtde::DashboardEmulator& dashboard() { return *dashboard_; }
  robotiq::ModelBackedGripper& gripper() { return *gripper_; }
  robotiq::RobotiqModbusEmulator& modbus() { return *modbus_; }
  SettableForceDaq& daq(std::size_t i) { return *daqs_[i]; }
  optoforce::OptoForceUdpEmulator& sensor(std::size_t i) { return *sensors_[i]; }
  const std::string& log_path() const { return log_path_; }

 private:
  FakeUr10 robot_;
  std::unique_ptr<rtde::RtdeEmulator> rtde_;
  std::unique_ptr<rtde::DashboardEmulator> dashboard_;
  std::unique_ptr<robotiq::ModelBackedGripper> gripper_;
  std::unique_ptr<robotiq::RobotiqModbusEmulator> modbus_;
  std::array<std::unique_ptr<SettableForceDaq>, 3> daqs_;
  std::array<std::unique_ptr<optoforce::OptoForceUdpEmulator>, 3> sensors_;
  std::string log_path_;
};

}  // namespace liftgym::bridge::cell::testing
