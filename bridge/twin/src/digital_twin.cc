#include "liftgym/bridge/twin/digital_twin.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "liftgym/bridge/gripper_calibration.h"
#include "liftgym/bridge/ur_control_registers.h"
#include "liftgym/env/errors.h"
#include "liftgym/env/rng.h"
#include "tactile/object_body.h"
#include "tactile/primitives.h"

namespace liftgym::bridge::twin {

namespace {

using tactile::Finger;
using tactile::GripperActuator;
using tactile::JointVector;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kFingerCount = 3;

// Joint modes as UR controllers report them (Universal_Robots_Client_Library, ur/datatypes.h:
// JointMode): running 253, power off 239, idle 255.
constexpr std::int32_t kJointRunningMode = 253;
constexpr std::int32_t kJointPowerOffMode = 239;
constexpr std::int32_t kJointIdleMode = 255;

// The program the dashboard reports as loaded.
constexpr const char* kProgramName = "liftgym_control.urp";

// The arm's home at start-up: palm down above the middle of the placement range, as the
// simulated env's reset puts it (tactile_envs.cc): 0.35 m above the table at (0.75, 0).
using tactile::layout::kHomeHeight;
using tactile::layout::kHomeX;
using tactile::layout::kHomeY;

// Finger stall detection (chosen): a finger counts as stopped when its proximal angle moved
// less than kStallAngle over the last kStallWindow physics steps; a stopped finger whose
// commanded travel is more than kStallGap away from where it is has been stopped by something
// (gDTx = contact) rather than by reaching its target.
constexpr std::size_t kStallWindow = 20;
constexpr double kStallAngle = 0.002;  // rad over the window: 0.1 rad/s at 1 ms steps
constexpr double kStallGap = 0.02;     // fraction of travel
// gCUx (chosen, as bridge/robotiq's ModelBackedGripper reads it): 0 at rest, 10 moving, and
// 2 per newton of grip force while holding a contact.
constexpr std::uint8_t kMovingCurrent = 10;
constexpr double kContactCurrentPerNewton = 2.0;

Finger FingerAt(std::size_t k) { return static_cast<Finger>(k); }
std::size_t Index(Finger f) { return static_cast<std::size_t>(f); }

std::array<double, 6> ToArray(const JointVector& q) {
  std::array<double, 6> out{};
  for (int i = 0; i < 6; ++i) out[static_cast<std::size_t>(i)] = q[i];
  return out;
}

// UR pose vector: position and rotation vector (axis times angle).
std::array<double, 6> UrPose(const Eigen::Isometry3d& pose) {
  const Eigen::AngleAxisd aa(pose.linear());
  const Eigen::Vector3d r = aa.axis() * aa.angle();
  const Eigen::Vector3d p = pose.translation();
  return {p.x(), p.y(), p.z(), r.x(), r.y(), r.z()};
}

Eigen::Isometry3d ToEigen(const btTransform& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = b[r][c];
  }
  const btVector3& o = t.getOrigin();
  out.translation() = Eigen::Vector3d(o.x(), o.y(), o.z());
  return out;
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void CheckOptions(const DigitalTwinOptions& o) {
  auto bad = [](const std::string& field, double value, const std::string& rule) {
    Fail(ErrorCode::kInvalidArgument,
         "digital twin option " + field + " = " + Num(value) + " " + rule);
  };
  if (!(std::isfinite(o.time_scale) && o.time_scale > 0)) {
    bad("time_scale", o.time_scale, "must be a positive number (1 = real time)");
  }
  if (!(std::isfinite(o.finger_travel_mm) && o.finger_travel_mm > 0)) {
    bad("finger_travel_mm", o.finger_travel_mm, "must be positive");
  }
  if (!(std::isfinite(o.protective_stop_unlock_delay_s) && o.protective_stop_unlock_delay_s >= 0)) {
    bad("protective_stop_unlock_delay_s", o.protective_stop_unlock_delay_s, "must be >= 0");
  }
  if (!(std::isfinite(o.stop_deceleration) && o.stop_deceleration > 0)) {
    bad("stop_deceleration", o.stop_deceleration, "must be positive (rad/s^2)");
  }
  if (!(std::isfinite(o.program_stop_deceleration) && o.program_stop_deceleration > 0)) {
    bad("program_stop_deceleration", o.program_stop_deceleration, "must be positive (rad/s^2)");
  }
  if (!(std::isfinite(o.settle_s) && o.settle_s >= 0 && o.settle_s <= 10)) {
    bad("settle_s", o.settle_s, "must be within 0..10 s");
  }
  const PlacementRange& r = o.placement_range;
  if (!(r.x_min <= r.x_max && r.y_min <= r.y_max && r.theta_max >= 0)) {
    Fail(ErrorCode::kInvalidArgument,
         "digital twin option placement_range is empty (x " + Num(r.x_min) + ".." + Num(r.x_max) +
             ", y " + Num(r.y_min) + ".." + Num(r.y_max) + ", theta +-" + Num(r.theta_max) + ")");
  }
}

}  // namespace

std::string Endpoint(const std::string& address, std::uint16_t port) {
  return address + ":" + std::to_string(port);
}

// ---------------------------------------------------------------------------------------------

class DigitalTwin::Impl {
 public:
  explicit Impl(DigitalTwinOptions options);
  ~Impl();

  const DigitalTwinOptions& options() const { return options_; }
  TwinPorts ports() const;
  double sim_time_s() const;
  bool WaitForSimTime(double time_s, std::chrono::milliseconds timeout) const;

  void PlaceObject(const tactile::ObjectDescription& description,
                   std::optional<ObjectPlacement> pose);
  void InjectProtectiveStop();
  void InjectEmergencyStop();
  void ReleaseEmergencyStop();
  void InjectGripperFault(std::uint8_t code);
  void SetSensorFaults(Finger finger, const optoforce::OptoForceUdpFaults& faults);
  void DropRtdeConnections() { rtde_->DropAllConnections(); }

  rtde::RtdeEmulator& rtde_emulator() { return *rtde_; }
  rtde::DashboardEmulator& dashboard_emulator() { return *dashboard_; }
  robotiq::RobotiqModbusEmulator& modbus_emulator() { return *modbus_; }
  optoforce::OptoForceUdpEmulator& optoforce_emulator(Finger f) { return *daq_[Index(f)]; }

  TwinTruth Truth() const;
  TwinRobotState RobotState() const;

 private:
  // --- the backends the emulators call (each forwards to the twin) -------------------------
  class RtdeBackend final : public rtde::RtdeRobotBackend {
   public:
    explicit RtdeBackend(Impl& twin) : twin_(twin) {}
    rtde::RtdeRobotOutputs Outputs() override { return twin_.RtdeOutputs(); }
    void OnInputs(const rtde::RtdeRobotInputs& inputs) override { twin_.RtdeInputs(inputs); }
    void OnWatchdogTimeout() override { twin_.RtdeWatchdogTimeout(); }

   private:
    Impl& twin_;
  };

  class DashboardBackend final : public rtde::DashboardBackend {
   public:
    explicit DashboardBackend(Impl& twin) : twin_(twin) {}
    rtde::RobotMode robot_mode() override;
    rtde::SafetyMode safety_mode() override;
    rtde::ProgramStatus program_status() override;
    bool UnlockProtectiveStop() override;
    void CloseSafetyPopup() override {}
    void PowerOn() override;
    void PowerOff() override;
    void BrakeRelease() override;
    bool Play() override;
    bool Stop() override;
    bool Pause() override;

   private:
    Impl& twin_;
  };

  class GripperBackend final : public robotiq::RobotiqRegisterBackend {
   public:
    explicit GripperBackend(Impl& twin) : twin_(twin) {}
    void WriteCommandRegisters(std::size_t first, std::span<const std::uint16_t> values) override {
      std::lock_guard lock(twin_.mu_);
      twin_.controller_.WriteCommandRegisters(first, values);
    }
    tactile::RobotiqRegisters CommandRegisters() override {
      std::lock_guard lock(twin_.mu_);
      return twin_.controller_.CommandRegisters();
    }
    tactile::RobotiqRegisters StatusRegisters() override {
      std::lock_guard lock(twin_.mu_);
      return twin_.controller_.StatusRegisters();
    }

   private:
    Impl& twin_;
  };

  class DaqBackend final : public optoforce::OptoForceDaqBackend {
   public:
    DaqBackend(Impl& twin, std::size_t finger) : twin_(twin), k_(finger) {}
    std::array<double, 3> ReadForceN() override {
      std::lock_guard lock(twin_.mu_);
      const auto& latest = twin_.sensors_[k_].LatestSample();
      if (!latest) return {0.0, 0.0, 0.0};
      return {latest->force.x(), latest->force.y(), latest->force.z()};
    }
    void OnBias() override {
      std::lock_guard lock(twin_.mu_);
      twin_.sensors_[k_].Zero();
    }
    void OnClearBias() override {
      std::lock_guard lock(twin_.mu_);
      twin_.sensors_[k_].ClearZero();
    }
    void OnFilter(int filter_index) override {
      std::lock_guard lock(twin_.mu_);
      twin_.sensors_[k_].SetFilterCutoff(
          tactile::kOptoForceFilterCutoffsHz[static_cast<std::size_t>(filter_index)]);
    }
    void OnRate(int period_ms) override {
      std::lock_guard lock(twin_.mu_);
      // The DAQ's rate list against its period in whole ms (tactile::OptoForceSamplePeriodMs).
      for (int rate : tactile::kOptoForceSampleRatesHz) {
        if (tactile::OptoForceSamplePeriodMs(rate) == period_ms) {
          twin_.sensors_[k_].SetSampleRate(rate);
          return;
        }
      }
    }

   private:
    Impl& twin_;
    std::size_t k_;
  };

  enum class Safety { kNormal, kProtectiveStop, kEmergencyStop };
  enum class WatchdogRequest { kNone, kArm, kDisarm };

  // What one physics step asks of the simulation thread once the lock is released.
  struct StepOutcome {
    bool rtde_cycle = false;
    std::array<bool, kFingerCount> new_sample{};
    WatchdogRequest watchdog = WatchdogRequest::kNone;
    std::vector<rtde::TextMessage> messages;
  };

  // RTDE backend.
  rtde::RtdeRobotOutputs RtdeOutputs();
  void RtdeInputs(const rtde::RtdeRobotInputs& inputs);
  void RtdeWatchdogTimeout();

  void Run();
  StepOutcome StepLocked();
  void ScriptCycleLocked();
  void UpdateArmLocked(double dt);
  void DriveFingersLocked(double dt);
  void MeasureFingersLocked(double dt);
  void StartProgramLocked();
  void StopProgramLocked(const std::string& why);
  bool ProgramMayRunLocked() const {
    return safety_ == Safety::kNormal && robot_mode_ == rtde::RobotMode::kRunning;
  }
  rtde::SafetyMode SafetyModeLocked() const;
  TwinRobotState RobotStateLocked() const;
  std::uint32_t SafetyBitsLocked() const;
  void PlaceObjectLocked(const tactile::ObjectDescription& description, const ObjectPlacement& p);
  ObjectPlacement DrawPlacementLocked();
  void CheckPlacement(const ObjectPlacement& p) const;

  const DigitalTwinOptions options_;
  const double dt_;
  const int steps_per_cycle_;

  mutable std::mutex mu_;
  mutable std::condition_variable sim_cv_;  // signalled after every physics step

  // --- simulation (guarded by mu_) ---
  Rng rng_;
  std::unique_ptr<tactile::TactileCell> cell_;
  tactile::ObjectDescription object_description_;
  std::optional<tactile::ObjectBody> object_;
  std::uint64_t step_count_ = 0;
  std::string simulation_error_;

  // Arm: the joint targets the motors track and their rate of change.
  JointVector q_cmd_ = JointVector::Zero();
  JointVector qd_cmd_ = JointVector::Zero();
  JointVector q_lower_, q_upper_, qd_limit_;
  bool stop_at_once_ = false;  // protective or emergency stop: no deceleration ramp
  std::array<double, 6> tcp_speed_{};
  std::optional<Eigen::Isometry3d> last_cycle_tcp_;

  // Robot and program state.
  rtde::RobotMode robot_mode_ = rtde::RobotMode::kRunning;
  Safety safety_ = Safety::kNormal;
  double protective_stop_time_ = 0.0;
  bool paused_by_protective_stop_ = false;
  rtde::ProgramState program_ = rtde::ProgramState::kStopped;
  ur::ScriptState script_state_ = ur::ScriptState::kNotRunning;
  bool autostart_pending_ = false;
  std::uint64_t watchdog_trips_ = 0;
  WatchdogRequest watchdog_request_ = WatchdogRequest::kNone;
  std::vector<rtde::TextMessage> pending_messages_;

  // The control script: the inputs as last received and what the script latched this cycle.
  rtde::RtdeRobotInputs inputs_;
  bool servoing_ = false;
  JointVector servo_target_ = JointVector::Zero();
  JointVector servo_speed_ = JointVector::Zero();  // rad/s toward servo_target_ this cycle
  std::int32_t acted_sequence_ = 0;

  // Gripper.
  tactile::RobotiqGripperController controller_;
  std::optional<bool> exploratory_;  // the cell's finger geometry as last set
  std::array<double, kFingerCount> commanded_travel_{};
  std::array<double, kFingerCount> finger_force_{15.0, 15.0, 15.0};
  std::array<bool, kFingerCount> drive_enabled_{};
  std::array<bool, kFingerCount> contact_{};
  std::array<std::deque<double>, kFingerCount> angle_history_;
  double scissor_travel_ = 0.0;

  // Fingertip DAQ models.
  std::array<tactile::OptoForceSensor, kFingerCount> sensors_;

  // --- backends, then the emulators that call them (declared after: destroyed first) ---
  RtdeBackend rtde_backend_{*this};
  DashboardBackend dashboard_backend_{*this};
  GripperBackend gripper_backend_{*this};
  std::array<DaqBackend, kFingerCount> daq_backends_{DaqBackend(*this, 0), DaqBackend(*this, 1),
                                                     DaqBackend(*this, 2)};
  std::unique_ptr<rtde::RtdeEmulator> rtde_;
  std::unique_ptr<rtde::DashboardEmulator> dashboard_;
  std::unique_ptr<robotiq::RobotiqModbusEmulator> modbus_;
  std::array<std::unique_ptr<optoforce::OptoForceUdpEmulator>, kFingerCount> daq_;

  std::atomic<bool> stop_{false};
  std::thread thread_;
};

DigitalTwin::Impl::Impl(DigitalTwinOptions options)
    : options_((CheckOptions(options), std::move(options))),
      dt_(options_.cell.time_step_s),
      steps_per_cycle_(static_cast<int>(std::lround(
          (1.0 / (options_.e_series ? rtde::kESeriesFrequencyHz : rtde::kCb3FrequencyHz)) /
          options_.cell.time_step_s))),
      rng_(options_.seed),
      controller_(options_.gripper) {
  if (!(dt_ > 0 && steps_per_cycle_ >= 1 &&
        std::abs(steps_per_cycle_ * dt_ *
                     (options_.e_series ? rtde::kESeriesFrequencyHz : rtde::kCb3FrequencyHz) -
                 1.0) < 1e-6)) {
    Fail(ErrorCode::kInvalidArgument,
         "digital twin option cell.time_step_s = " + Num(dt_) +
             " must divide the RTDE cycle (8 ms CB3, 2 ms e-Series) into whole steps");
  }
  autostart_pending_ = options_.start_program_on_first_input;
  tactile::ObjectDescription description = options_.object_description
                                               ? *options_.object_description
                                               : tactile::LoadBuiltinObject(options_.object);
  tactile::ValidateObjectDescription(description);
  // Always draw, so the generator advances alike whether or not a pose is given.
  ObjectPlacement drawn = DrawPlacementLocked();
  const ObjectPlacement placement = options_.object_pose ? *options_.object_pose : drawn;
  CheckPlacement(placement);
  for (auto& s : sensors_) s = tactile::OptoForceSensor(options_.sensor);  // checks rate/filter

  cell_ = std::make_unique<tactile::TactileCell>(options_.cell);
  const tactile::Ur10Kinematics& kin = cell_->kinematics();
  q_lower_ = kin.parameters().LowerLimits();
  q_upper_ = kin.parameters().UpperLimits();
  qd_limit_ = kin.parameters().VelocityLimits();
  PlaceObjectLocked(description, placement);

  JointVector seed_q;
  seed_q << 0, -1.2, 1.6, -1.97, -1.57, 0;
  const auto home = cell_->SolvePalmIk(
      tactile::Primitives::PalmDown(Eigen::Vector2d(kHomeX, kHomeY), 0.0, kHomeHeight), seed_q);
  if (!home.ok()) Fail(ErrorCode::kInternal, "the twin's home pose is unreachable: " + home.reason);
  // Fingers open, the gripper powered but not activated (basic mode, as after power-on).
  exploratory_ = gripper::ModeFor(true) == controller_.drive().mode;
  cell_->SetExploratoryMode(*exploratory_);
  for (std::size_t k = 0; k < kFingerCount; ++k) {
    cell_->SetFingerTarget(FingerAt(k), 0.0, finger_force_[k]);
  }
  cell_->SetArmJointsNow(*home.q);
  q_cmd_ = *home.q;
  for (auto& s : sensors_) s.Reset(rng_, cell_->time_s());

  // Let the object settle on the table before any device answers (no other thread runs yet).
  const auto settle_steps = static_cast<std::uint64_t>(std::lround(options_.settle_s / dt_));
  for (std::uint64_t i = 0; i < settle_steps; ++i) StepLocked();

  rtde::RtdeEmulatorOptions ro;
  ro.bind_address = options_.bind_address;
  ro.port = options_.rtde_port;
  ro.controller_version = options_.e_series ? rtde::ControllerVersion{5, 11, 0, 0}
                                            : rtde::ControllerVersion{3, 15, 7, 0};
  ro.max_frequency_hz = ro.controller_version.MaxFrequencyHz();
  ro.pacing = rtde::RtdePacing::kExternal;
  rtde_ = std::make_unique<rtde::RtdeEmulator>(rtde_backend_, ro);

  rtde::DashboardEmulatorOptions dop;
  dop.bind_address = options_.bind_address;
  dop.port = options_.dashboard_port;
  dop.polyscope_version = options_.e_series ? "5.11.0" : "3.15.7";
  dashboard_ = std::make_unique<rtde::DashboardEmulator>(dashboard_backend_, dop);

  robotiq::RobotiqModbusEmulatorOptions mo;
  mo.host = options_.bind_address;
  mo.port = options_.modbus_port;
  mo.unit_id = options_.modbus_unit_id;
  modbus_ = std::make_unique<robotiq::RobotiqModbusEmulator>(gripper_backend_, mo);

  for (std::size_t k = 0; k < kFingerCount; ++k) {
    optoforce::OptoForceUdpEmulatorOptions oo;
    oo.name = std::string("OptoForce DAQ of finger ") + tactile::FingerName(FingerAt(k));
    oo.bind_host = options_.bind_address;
    oo.port = options_.optoforce_ports[k];
    oo.pacing = optoforce::OptoForcePacing::kExternal;
    oo.sample_period_ms = tactile::OptoForceSamplePeriodMs(options_.sensor.sample_rate_hz);
    oo.filter_index = tactile::OptoForceFilterIndex(options_.sensor.filter_cutoff_hz);
    oo.overload_n = options_.sensor.range_n;
    daq_[k] = std::make_unique<optoforce::OptoForceUdpEmulator>(daq_backends_[k], oo);
  }

  thread_ = std::thread([this] { Run(); });
}

DigitalTwin::Impl::~Impl() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  // The emulators' threads call the backends: stop them before anything they touch goes.
  for (auto& d : daq_) d.reset();
  modbus_.reset();
  dashboard_.reset();
  rtde_.reset();
}

TwinPorts DigitalTwin::Impl::ports() const {
  TwinPorts p;
  p.rtde = rtde_->port();
  p.dashboard = dashboard_->port();
  p.modbus = modbus_->port();
  for (std::size_t k = 0; k < kFingerCount; ++k) p.optoforce[k] = daq_[k]->port();
  return p;
}

double DigitalTwin::Impl::sim_time_s() const {
  std::lock_guard lock(mu_);
  return cell_->time_s();
}

bool DigitalTwin::Impl::WaitForSimTime(double time_s, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mu_);
  return sim_cv_.wait_for(lock, timeout, [&] { return cell_->time_s() >= time_s - 1e-9; });
}

// --- simulation thread -----------------------------------------------------------------------

void DigitalTwin::Impl::Run() {
  // Wall-clock pacing: sim time advances time_scale times as fast as the wall clock. When the
  // machine falls behind by more than kMaxLag the reference restarts, so that it does not
  // burst through the backlog.
  constexpr auto kMaxLag = std::chrono::milliseconds(100);
  constexpr auto kMinSleep = std::chrono::microseconds(500);
  Clock::time_point wall0 = Clock::now();
  std::uint64_t step0;
  {
    std::lock_guard lock(mu_);
    step0 = step_count_;
  }
  const double wall_per_step = dt_ / options_.time_scale;
  while (!stop_) {
    for (auto& d : daq_) d->ApplyPendingCommands();  // bias, filter, rate: between samples
    StepOutcome out;
    std::uint64_t steps = 0;
    try {
      std::lock_guard lock(mu_);
      out = StepLocked();
      steps = step_count_;
    } catch (const std::exception& e) {
      // Nothing steps any more: the devices freeze, and the truth says why.
      {
        std::lock_guard lock(mu_);
        simulation_error_ = e.what();
      }
      sim_cv_.notify_all();
      while (!stop_) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      return;
    }
    sim_cv_.notify_all();
    if (out.watchdog == WatchdogRequest::kArm) {
      rtde_->ArmWatchdog("input_int_register_" + std::to_string(ur::kSequenceRegister),
                         ur::kWatchdogMinFrequencyHz);
    } else if (out.watchdog == WatchdogRequest::kDisarm) {
      rtde_->DisarmWatchdog();
    }
    if (out.rtde_cycle) rtde_->Publish();
    for (const auto& m : out.messages) rtde_->BroadcastTextMessage(m);
    for (std::size_t k = 0; k < kFingerCount; ++k) {
      if (out.new_sample[k]) daq_[k]->PublishSample();
    }

    const auto due =
        wall0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                    static_cast<double>(steps - step0) * wall_per_step));
    const auto now = Clock::now();
    if (now - due > kMaxLag) {
      wall0 = now;
      step0 = steps;
    } else if (due - now > kMinSleep) {
      std::this_thread::sleep_until(due);
    }
  }
}

DigitalTwin::Impl::StepOutcome DigitalTwin::Impl::StepLocked() {
  StepOutcome out;
  UpdateArmLocked(dt_);
  DriveFingersLocked(dt_);
  cell_->Step();
  ++step_count_;
  MeasureFingersLocked(dt_);

  const double t = cell_->time_s();
  for (std::size_t k = 0; k < kFingerCount; ++k) {
    const std::uint64_t before = sensors_[k].sample_count();
    sensors_[k].Update(t, cell_->DomeForceSensor(FingerAt(k)));
    out.new_sample[k] = sensors_[k].sample_count() != before;
    sensors_[k].TakeSamples();  // the emulator reads LatestSample(); nothing else keeps them
  }

  if (step_count_ % static_cast<std::uint64_t>(steps_per_cycle_) == 0) {
    // A controller cycle: the script reads its registers, the TCP speed is sampled, and the
    // simulation thread publishes the outputs.
    ScriptCycleLocked();
    const Eigen::Isometry3d base_from_palm = options_.cell.robot_base.inverse() * cell_->PalmPose();
    if (last_cycle_tcp_) {
      const double period = steps_per_cycle_ * dt_;
      const Eigen::Vector3d v =
          (base_from_palm.translation() - last_cycle_tcp_->translation()) / period;
      const Eigen::AngleAxisd turn(base_from_palm.linear() * last_cycle_tcp_->linear().transpose());
      const Eigen::Vector3d w = turn.axis() * (turn.angle() / period);
      tcp_speed_ = {v.x(), v.y(), v.z(), w.x(), w.y(), w.z()};
    }
    last_cycle_tcp_ = base_from_palm;
    out.rtde_cycle = true;
  }
  out.watchdog = std::exchange(watchdog_request_, WatchdogRequest::kNone);
  out.messages = std::exchange(pending_messages_, {});
  return out;
}

void DigitalTwin::Impl::ScriptCycleLocked() {
  if (program_ != rtde::ProgramState::kPlaying) return;
  const std::int32_t mode = inputs_.input_int_register[ur::kModeRegister];
  if (mode == static_cast<std::int32_t>(ur::ControlMode::kServoJoints)) {
    JointVector q;
    for (int i = 0; i < 6; ++i) {
      q[i] =
          inputs_
              .input_double_register[static_cast<std::size_t>(ur::kFirstJointTargetRegister + i)];
      const std::string reg =
          "input_double_register_" + std::to_string(ur::kFirstJointTargetRegister + i);
      if (!std::isfinite(q[i])) {
        StopProgramLocked("servoj: joint " + std::to_string(i) + " target (" + reg +
                          ") is not a finite number");
        return;
      }
      if (q[i] < q_lower_[i] || q[i] > q_upper_[i]) {
        StopProgramLocked("servoj: joint " + std::to_string(i) + " target " + Num(q[i]) + " rad (" +
                          reg + ") is outside the joint limits " + Num(q_lower_[i]) + ".." +
                          Num(q_upper_[i]) + " rad");
        return;
      }
    }
    // servoj(q, t = one controller cycle): the controller moves to q at a constant rate that
    // gets there as the next cycle begins (no faster than the joints' published speeds), not
    // in a jump; its lookahead smoothing is not modelled.
    const double servo_time = steps_per_cycle_ * dt_;
    for (int i = 0; i < 6; ++i) servo_speed_[i] = std::abs(q[i] - q_cmd_[i]) / servo_time;
    servo_target_ = q;
    servoing_ = true;
    script_state_ = ur::ScriptState::kServoing;
  } else {
    servoing_ = false;
    script_state_ = ur::ScriptState::kHolding;
  }
  acted_sequence_ = inputs_.input_int_register[ur::kSequenceRegister];
}

void DigitalTwin::Impl::UpdateArmLocked(double dt) {
  const bool servo = program_ == rtde::ProgramState::kPlaying && servoing_ && ProgramMayRunLocked();
  for (int i = 0; i < 6; ++i) {
    if (servo) {
      // servoj toward the latched target at the cycle's rate.
      const double max_step = std::min(qd_limit_[i], servo_speed_[i]) * dt;
      const double step = std::clamp(servo_target_[i] - q_cmd_[i], -max_step, max_step);
      q_cmd_[i] += step;
      qd_cmd_[i] = step / dt;
    } else if (stop_at_once_) {
      qd_cmd_[i] = 0.0;
    } else {
      // The script's stopj while it runs; the controller's own stop once the program is not
      // playing (stopped, paused, watchdog).
      const double a = program_ == rtde::ProgramState::kPlaying
                           ? options_.stop_deceleration
                           : options_.program_stop_deceleration;
      const double dv = a * dt;
      double& v = qd_cmd_[i];
      v = std::abs(v) <= dv ? 0.0 : v - std::copysign(dv, v);
      q_cmd_[i] += v * dt;
    }
    q_cmd_[i] = std::clamp(q_cmd_[i], q_lower_[i], q_upper_[i]);
  }
  cell_->SetArmJointTargets(q_cmd_);
}

void DigitalTwin::Impl::DriveFingersLocked(double dt) {
  const tactile::GripperDrive drive = controller_.drive();
  // Basic mode is the cell's exploratory geometry, every other mode its pinch geometry.
  const bool exploratory = drive.mode == gripper::ModeFor(true);
  if (exploratory_ != exploratory) {
    cell_->SetExploratoryMode(exploratory);
    exploratory_ = exploratory;
  }
  const tactile::GripperGeometry& g = options_.cell.gripper;
  for (std::size_t k = 0; k < kFingerCount; ++k) {
    const tactile::GripperActuatorDrive& a = drive.actuators[k];
    const double measured = gripper::TravelFromAngle(cell_->FingerAngle(FingerAt(k)), g);
    double& cmd = commanded_travel_[k];
    if (a.enabled) {
      // A finger held back by a contact lags its command; a new target back toward it starts
      // from where the finger is, not from where the command got to.
      if ((a.target_travel - cmd) * (measured - cmd) > 0 && std::abs(measured - cmd) > kStallGap) {
        cmd = measured;
      }
      const double max_step = a.speed_mm_per_s / options_.finger_travel_mm * dt;
      cmd += std::clamp(a.target_travel - cmd, -max_step, max_step);
      finger_force_[k] = a.force_n;
    } else if (drive_enabled_[k] && !contact_[k]) {
      // Stopped: stay where it is. A finger holding a contact keeps its grip (the 3-Finger's
      // drives are not back-drivable).
      cmd = measured;
    }
    drive_enabled_[k] = a.enabled;
    cell_->SetFingerTarget(FingerAt(k), gripper::AngleFromTravel(cmd, g), finger_force_[k]);
  }
  const auto& scissor = drive.actuators[tactile::ActuatorIndex(GripperActuator::kScissor)];
  // The cell has no scissor joint (its pinch geometry is fixed): the axis reads as at its target.
  if (scissor.enabled) scissor_travel_ = scissor.target_travel;
}

void DigitalTwin::Impl::MeasureFingersLocked(double dt) {
  const tactile::GripperGeometry& g = options_.cell.gripper;
  std::array<tactile::GripperActuatorMeasurement, tactile::kGripperActuatorCount> m{};
  for (std::size_t k = 0; k < kFingerCount; ++k) {
    const double angle = cell_->FingerAngle(FingerAt(k));
    auto& history = angle_history_[k];
    if (history.empty()) history.assign(kStallWindow, angle);
    history.push_back(angle);
    history.pop_front();
    const bool moving = std::abs(history.back() - history.front()) > kStallAngle;
    m[k].travel = gripper::TravelFromAngle(angle, g);
    const bool blocked =
        drive_enabled_[k] && !moving && std::abs(commanded_travel_[k] - m[k].travel) > kStallGap;
    contact_[k] = blocked;
    m[k].stopped_by_contact = blocked;
    m[k].current = moving    ? kMovingCurrent
                   : blocked ? static_cast<std::uint8_t>(std::clamp(
                                   finger_force_[k] * kContactCurrentPerNewton, 0.0, 255.0))
                             : std::uint8_t{0};
  }
  m[tactile::ActuatorIndex(GripperActuator::kScissor)].travel = scissor_travel_;
  controller_.Update(dt, m);
}

void DigitalTwin::Impl::StartProgramLocked() {
  autostart_pending_ = false;
  program_ = rtde::ProgramState::kPlaying;
  script_state_ = ur::ScriptState::kHolding;
  servoing_ = false;
  stop_at_once_ = false;
  paused_by_protective_stop_ = false;
  watchdog_request_ = WatchdogRequest::kArm;  // the script's rtde_set_watchdog, first thing
}

void DigitalTwin::Impl::StopProgramLocked(const std::string& why) {
  autostart_pending_ = false;
  program_ = rtde::ProgramState::kStopped;
  script_state_ = ur::ScriptState::kNotRunning;
  servoing_ = false;
  paused_by_protective_stop_ = false;
  if (!why.empty()) {
    pending_messages_.push_back(
        {"liftgym_control stopped: " + why, "Controller", rtde::MessageLevel::kError});
  }
}

// --- RTDE backend ----------------------------------------------------------------------------

rtde::RtdeRobotOutputs DigitalTwin::Impl::RtdeOutputs() {
  std::lock_guard lock(mu_);
  rtde::RtdeRobotOutputs o;
  o.timestamp = cell_->time_s();
  o.target_q = ToArray(q_cmd_);
  o.target_qd = ToArray(qd_cmd_);
  o.actual_q = ToArray(cell_->ArmJointPositions());
  o.actual_qd = ToArray(cell_->ArmJointVelocities());
  const Eigen::Isometry3d base_inv = options_.cell.robot_base.inverse();
  o.actual_TCP_pose = UrPose(base_inv * cell_->PalmPose());
  o.target_TCP_pose = UrPose(cell_->kinematics().FlangePose(q_cmd_));
  o.actual_TCP_speed = tcp_speed_;
  const std::int32_t joint_mode = robot_mode_ == rtde::RobotMode::kRunning ? kJointRunningMode
                                  : robot_mode_ == rtde::RobotMode::kIdle  ? kJointIdleMode
                                                                           : kJointPowerOffMode;
  o.joint_mode.fill(joint_mode);
  o.robot_mode = static_cast<std::int32_t>(robot_mode_);
  o.safety_mode = static_cast<std::int32_t>(SafetyModeLocked());
  o.safety_status_bits = SafetyBitsLocked();
  o.robot_status_bits =
      (robot_mode_ != rtde::RobotMode::kPowerOff ? rtde::kRobotPowerOn : 0u) |
      (program_ == rtde::ProgramState::kPlaying ? rtde::kRobotProgramRunning : 0u);
  o.runtime_state = static_cast<std::uint32_t>(
      program_ == rtde::ProgramState::kPlaying  ? rtde::RuntimeState::kPlaying
      : program_ == rtde::ProgramState::kPaused ? rtde::RuntimeState::kPaused
                                                : rtde::RuntimeState::kStopped);
  o.speed_scaling = 1.0;
  o.output_int_register[ur::kEchoRegister] = acted_sequence_;
  o.output_int_register[ur::kScriptStateRegister] = static_cast<std::int32_t>(script_state_);
  return o;
}

void DigitalTwin::Impl::RtdeInputs(const rtde::RtdeRobotInputs& inputs) {
  std::lock_guard lock(mu_);
  inputs_ = inputs;
  if (autostart_pending_ && program_ == rtde::ProgramState::kStopped && ProgramMayRunLocked()) {
    StartProgramLocked();
  }
}

void DigitalTwin::Impl::RtdeWatchdogTimeout() {
  std::lock_guard lock(mu_);
  ++watchdog_trips_;
  if (program_ != rtde::ProgramState::kStopped) {
    StopProgramLocked("RTDE input watchdog: input_int_register_" +
                      std::to_string(ur::kSequenceRegister) + " not received at " +
                      Num(ur::kWatchdogMinFrequencyHz) + " Hz");
  }
}

rtde::SafetyMode DigitalTwin::Impl::SafetyModeLocked() const {
  switch (safety_) {
    case Safety::kNormal:
      return rtde::SafetyMode::kNormal;
    case Safety::kProtectiveStop:
      return rtde::SafetyMode::kProtectiveStop;
    case Safety::kEmergencyStop:
      return rtde::SafetyMode::kRobotEmergencyStop;
  }
  return rtde::SafetyMode::kNormal;
}

std::uint32_t DigitalTwin::Impl::SafetyBitsLocked() const {
  switch (safety_) {
    case Safety::kNormal:
      return rtde::kSafetyNormal;
    case Safety::kProtectiveStop:
      return rtde::kSafetyProtectiveStopped | rtde::kSafetyStoppedDueToSafety;
    case Safety::kEmergencyStop:
      return rtde::kSafetyRobotEmergencyStopped | rtde::kSafetyEmergencyStopped |
             rtde::kSafetyStoppedDueToSafety;
  }
  return rtde::kSafetyNormal;
}

// --- dashboard backend -----------------------------------------------------------------------

rtde::RobotMode DigitalTwin::Impl::DashboardBackend::robot_mode() {
  std::lock_guard lock(twin_.mu_);
  return twin_.robot_mode_;
}

rtde::SafetyMode DigitalTwin::Impl::DashboardBackend::safety_mode() {
  std::lock_guard lock(twin_.mu_);
  return twin_.SafetyModeLocked();
}

rtde::ProgramStatus DigitalTwin::Impl::DashboardBackend::program_status() {
  std::lock_guard lock(twin_.mu_);
  return {twin_.program_, kProgramName};
}

bool DigitalTwin::Impl::DashboardBackend::UnlockProtectiveStop() {
  std::lock_guard lock(twin_.mu_);
  if (twin_.safety_ != Safety::kProtectiveStop) return false;
  if (twin_.cell_->time_s() - twin_.protective_stop_time_ <
      twin_.options_.protective_stop_unlock_delay_s) {
    return false;
  }
  twin_.safety_ = Safety::kNormal;
  twin_.stop_at_once_ = false;
  if (twin_.paused_by_protective_stop_ && twin_.options_.resume_program_after_unlock &&
      twin_.program_ == rtde::ProgramState::kPaused) {
    twin_.program_ = rtde::ProgramState::kPlaying;
  }
  twin_.paused_by_protective_stop_ = false;
  return true;
}

void DigitalTwin::Impl::DashboardBackend::PowerOn() {
  std::lock_guard lock(twin_.mu_);
  if (twin_.safety_ != Safety::kEmergencyStop && twin_.robot_mode_ == rtde::RobotMode::kPowerOff) {
    twin_.robot_mode_ = rtde::RobotMode::kIdle;
  }
}

void DigitalTwin::Impl::DashboardBackend::PowerOff() {
  std::lock_guard lock(twin_.mu_);
  if (twin_.program_ != rtde::ProgramState::kStopped) {
    twin_.StopProgramLocked("");
    twin_.watchdog_request_ = WatchdogRequest::kDisarm;
  }
  twin_.robot_mode_ = rtde::RobotMode::kPowerOff;
  twin_.stop_at_once_ = true;
}

void DigitalTwin::Impl::DashboardBackend::BrakeRelease() {
  std::lock_guard lock(twin_.mu_);
  if (twin_.safety_ != Safety::kEmergencyStop && twin_.robot_mode_ == rtde::RobotMode::kIdle) {
    twin_.robot_mode_ = rtde::RobotMode::kRunning;
    twin_.stop_at_once_ = false;
  }
}

bool DigitalTwin::Impl::DashboardBackend::Play() {
  std::lock_guard lock(twin_.mu_);
  if (!twin_.ProgramMayRunLocked()) return false;
  if (twin_.program_ == rtde::ProgramState::kPaused) {
    twin_.program_ = rtde::ProgramState::kPlaying;
    twin_.watchdog_request_ = WatchdogRequest::kArm;  // restart its clock: it did not run
    return true;
  }
  if (twin_.program_ == rtde::ProgramState::kStopped) twin_.StartProgramLocked();
  return true;
}

bool DigitalTwin::Impl::DashboardBackend::Stop() {
  std::lock_guard lock(twin_.mu_);
  if (twin_.program_ != rtde::ProgramState::kStopped) {
    twin_.StopProgramLocked("");
    twin_.watchdog_request_ = WatchdogRequest::kDisarm;
  }
  return true;
}

bool DigitalTwin::Impl::DashboardBackend::Pause() {
  std::lock_guard lock(twin_.mu_);
  if (twin_.program_ != rtde::ProgramState::kPlaying) return false;
  twin_.program_ = rtde::ProgramState::kPaused;
  return true;
}

// --- operator and faults ---------------------------------------------------------------------

void DigitalTwin::Impl::InjectProtectiveStop() {
  std::lock_guard lock(mu_);
  if (safety_ != Safety::kNormal) return;  // an emergency stop outranks it
  safety_ = Safety::kProtectiveStop;
  protective_stop_time_ = cell_->time_s();
  stop_at_once_ = true;
  if (program_ == rtde::ProgramState::kPlaying) {
    program_ = rtde::ProgramState::kPaused;
    paused_by_protective_stop_ = true;
  }
}

void DigitalTwin::Impl::InjectEmergencyStop() {
  std::lock_guard lock(mu_);
  safety_ = Safety::kEmergencyStop;
  stop_at_once_ = true;
  if (program_ != rtde::ProgramState::kStopped) {
    StopProgramLocked("emergency stop");
    watchdog_request_ = WatchdogRequest::kDisarm;
  }
  robot_mode_ = rtde::RobotMode::kPowerOff;
}

void DigitalTwin::Impl::ReleaseEmergencyStop() {
  std::lock_guard lock(mu_);
  if (safety_ == Safety::kEmergencyStop) safety_ = Safety::kNormal;
}

void DigitalTwin::Impl::InjectGripperFault(std::uint8_t code) {
  std::lock_guard lock(mu_);
  controller_.InjectFault(code);
}

void DigitalTwin::Impl::SetSensorFaults(Finger finger,
                                        const optoforce::OptoForceUdpFaults& faults) {
  daq_[Index(finger)]->SetFaults(faults);
}

ObjectPlacement DigitalTwin::Impl::DrawPlacementLocked() {
  const PlacementRange& r = options_.placement_range;
  ObjectPlacement p;
  p.x = rng_.Uniform(r.x_min, r.x_max);
  p.y = rng_.Uniform(r.y_min, r.y_max);
  p.theta = rng_.Uniform(-r.theta_max, r.theta_max);
  return p;
}

void DigitalTwin::Impl::CheckPlacement(const ObjectPlacement& p) const {
  const PlacementRange& r = options_.placement_range;
  auto check = [](const char* field, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi)) {
      Fail(ErrorCode::kInvalidArgument, std::string("object pose ") + field + " = " + Num(v) +
                                            " is outside the table area " + Num(lo) + ".." +
                                            Num(hi));
    }
  };
  check("x", p.x, r.x_min, r.x_max);
  check("y", p.y, r.y_min, r.y_max);
  check("theta", p.theta, -r.theta_max, r.theta_max);
}

void DigitalTwin::Impl::PlaceObjectLocked(const tactile::ObjectDescription& description,
                                          const ObjectPlacement& p) {
  if (object_) {
    // The old body leaves the simulation; PhysicsWorld keeps owning it until the end.
    cell_->world().world().removeRigidBody(object_->body);
    object_.reset();
  }
  object_description_ = description;
  object_ = tactile::AddObjectBody(cell_->world(), description,
                                   tactile::PoseOnSurface(description, 0.0, p.x, p.y, p.theta));
}

void DigitalTwin::Impl::PlaceObject(const tactile::ObjectDescription& description,
                                    std::optional<ObjectPlacement> pose) {
  tactile::ValidateObjectDescription(description);
  if (pose) CheckPlacement(*pose);
  std::lock_guard lock(mu_);
  const ObjectPlacement drawn = DrawPlacementLocked();
  PlaceObjectLocked(description, pose ? *pose : drawn);
}

// --- truth -----------------------------------------------------------------------------------

TwinRobotState DigitalTwin::Impl::RobotState() const {
  std::lock_guard lock(mu_);
  return RobotStateLocked();
}

TwinRobotState DigitalTwin::Impl::RobotStateLocked() const {
  TwinRobotState s;
  s.robot_mode = robot_mode_;
  s.safety_mode = SafetyModeLocked();
  s.safety_status_bits = SafetyBitsLocked();
  s.program_state = program_;
  s.script_state = static_cast<std::int32_t>(script_state_);
  s.acted_sequence = acted_sequence_;
  s.emergency_stop_pressed = safety_ == Safety::kEmergencyStop;
  s.watchdog_trips = watchdog_trips_;
  return s;
}

TwinTruth DigitalTwin::Impl::Truth() const {
  TwinTruth t;
  std::lock_guard lock(mu_);
  t.robot = RobotStateLocked();
  t.sim_time_s = cell_->time_s();
  t.object_name = object_description_.name;
  const Eigen::Isometry3d pose = ToEigen(object_->ObjectPose());
  t.object_position = pose.translation();
  t.object_theta = std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
  const btVector3 com = object_->CentreOfMassWorld();
  t.com_world = Eigen::Vector3d(com.x(), com.y(), com.z());
  t.com_object = object_description_.CentreOfMass();
  t.lambda = object_description_.ComFeature();
  t.arm_q = cell_->ArmJointPositions();
  t.arm_target_q = q_cmd_;
  t.palm_pose = cell_->PalmPose();
  for (std::size_t k = 0; k < kFingerCount; ++k) {
    t.finger_angles[k] = cell_->FingerAngle(FingerAt(k));
    t.dome_force_sensor[k] = cell_->DomeForceSensor(FingerAt(k));
    t.sensor_frame[k] = cell_->SensorFrame(FingerAt(k));
    t.sensor_offset[k] = sensors_[k].bias();
  }
  t.gripper = controller_.status();
  t.simulation_error = simulation_error_;
  return t;
}

// ---------------------------------------------------------------------------------------------

DigitalTwin::DigitalTwin(DigitalTwinOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}
DigitalTwin::~DigitalTwin() = default;

const DigitalTwinOptions& DigitalTwin::options() const { return impl_->options(); }
TwinPorts DigitalTwin::ports() const { return impl_->ports(); }
double DigitalTwin::sim_time_s() const { return impl_->sim_time_s(); }
bool DigitalTwin::WaitForSimTime(double time_s, std::chrono::milliseconds timeout) const {
  return impl_->WaitForSimTime(time_s, timeout);
}

void DigitalTwin::PlaceObject(const std::string& catalogue_name,
                              std::optional<ObjectPlacement> pose) {
  impl_->PlaceObject(tactile::LoadBuiltinObject(catalogue_name), pose);
}
void DigitalTwin::PlaceObject(const tactile::ObjectDescription& description,
                              std::optional<ObjectPlacement> pose) {
  impl_->PlaceObject(description, pose);
}

void DigitalTwin::InjectProtectiveStop() { impl_->InjectProtectiveStop(); }
void DigitalTwin::InjectEmergencyStop() { impl_->InjectEmergencyStop(); }
void DigitalTwin::ReleaseEmergencyStop() { impl_->ReleaseEmergencyStop(); }
void DigitalTwin::InjectGripperFault(std::uint8_t code) { impl_->InjectGripperFault(code); }
void DigitalTwin::SetSensorFaults(Finger finger, const optoforce::OptoForceUdpFaults& faults) {
  impl_->SetSensorFaults(finger, faults);
}
void DigitalTwin::SetSensorLoss(Finger finger, bool lost) {
  optoforce::OptoForceUdpFaults faults;
  faults.paused = lost;
  impl_->SetSensorFaults(finger, faults);
}
void DigitalTwin::DropRtdeConnections() { impl_->DropRtdeConnections(); }

rtde::RtdeEmulator& DigitalTwin::rtde_emulator() { return impl_->rtde_emulator(); }
rtde::DashboardEmulator& DigitalTwin::dashboard_emulator() { return impl_->dashboard_emulator(); }
robotiq::RobotiqModbusEmulator& DigitalTwin::modbus_emulator() { return impl_->modbus_emulator(); }
optoforce::OptoForceUdpEmulator& DigitalTwin::optoforce_emulator(Finger finger) {
  return impl_->optoforce_emulator(finger);
}

TwinTruth DigitalTwin::Truth() const { return impl_->Truth(); }
TwinRobotState DigitalTwin::RobotState() const { return impl_->RobotState(); }

}  // namespace liftgym::bridge::twin
