#include "liftgym/bridge/cell/hardware_cell.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "gripper_worker.h"
#include "liftgym/bridge/cell/safety_log.h"
#include "liftgym/bridge/gripper_calibration.h"
#include "liftgym/bridge/optoforce/optoforce_udp_client.h"
#include "liftgym/bridge/robotiq/robotiq_faults.h"
#include "liftgym/bridge/robotiq/robotiq_modbus_client.h"
#include "liftgym/bridge/rtde/dashboard.h"
#include "liftgym/bridge/rtde/rtde_client.h"
#include "liftgym/bridge/ur_control_registers.h"
#include "liftgym/env/errors.h"

namespace liftgym::bridge::cell {

namespace {

using Clock = std::chrono::steady_clock;
using tactile::Finger;
using tactile::GripperMode;
using tactile::RobotiqCommand;
using tactile::RobotiqStatus;

constexpr std::size_t Index(Finger f) { return static_cast<std::size_t>(f); }

std::string FingerLabel(Finger f) { return std::string("finger ") + tactile::FingerName(f); }

const std::vector<std::string>& OutputNames() {
  static const std::vector<std::string> names = {"timestamp",
                                                 "actual_q",
                                                 "actual_qd",
                                                 "actual_TCP_pose",
                                                 "robot_mode",
                                                 "safety_mode",
                                                 "safety_status_bits",
                                                 "runtime_state",
                                                 "output_int_register_0",
                                                 "output_int_register_1"};
  return names;
}

std::string DoubleRegister(int i) { return "input_double_register_" + std::to_string(i); }

const std::vector<std::string>& InputNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"input_int_register_" + std::to_string(ur::kSequenceRegister),
                                  "input_int_register_" + std::to_string(ur::kModeRegister)};
    for (int i = 0; i < 6; ++i) n.push_back(DoubleRegister(ur::kFirstJointTargetRegister + i));
    return n;
  }();
  return names;
}

std::vector<double> ToStd(const JointVector& q) { return {q.data(), q.data() + 6}; }

JointVector FromArray(const std::array<double, 6>& a) {
  JointVector q;
  for (int i = 0; i < 6; ++i) q[i] = a[static_cast<std::size_t>(i)];
  return q;
}

// The robot state the cell uses, decoded from one RTDE output package.
struct RobotSnapshot {
  std::uint64_t counter = 0;
  double timestamp = 0.0;
  JointVector q = JointVector::Zero();
  JointVector qd = JointVector::Zero();
  RobotSafetyState safety;
  std::int32_t echo = 0;
};

RobotSnapshot Decode(const rtde::RtdeState& s) {
  RobotSnapshot r;
  r.counter = s.counter;
  r.timestamp = s.Get<double>("timestamp");
  r.q = FromArray(s.Get<rtde::Vector6d>("actual_q"));
  r.qd = FromArray(s.Get<rtde::Vector6d>("actual_qd"));
  r.safety.robot_mode = s.Get<std::int32_t>("robot_mode");
  r.safety.safety_mode = s.Get<std::int32_t>("safety_mode");
  r.safety.safety_status_bits = s.Get<std::uint32_t>("safety_status_bits");
  r.safety.runtime_state = s.Get<std::uint32_t>("runtime_state");
  r.echo = s.Get<std::int32_t>("output_int_register_" + std::to_string(ur::kEchoRegister));
  r.safety.script_state =
      s.Get<std::int32_t>("output_int_register_" + std::to_string(ur::kScriptStateRegister));
  return r;
}

std::string Millis(std::chrono::milliseconds ms) { return std::to_string(ms.count()) + " ms"; }

}  // namespace

// ---------------------------------------------------------------------------------------------

class HardwareCell::Impl {
 public:
  explicit Impl(const CellConfig& config);
  ~Impl();

  void Connect();
  void Disconnect();
  void Recover(const std::string& operator_name);
  void Hold(const std::string& reason);
  void ZeroSensors(const std::string& reason);
  void SetSpeedScale(double scale);
  void Step();
  void SetArmJointTargets(const JointVector& q);
  void SetFingerTarget(Finger finger, double angle, double force_n);
  void SetExploratoryMode(bool exploratory);
  HardwareCellStatus status() const;

  double FingerAngle(Finger finger) const;
  Eigen::Isometry3d PalmPose() const;
  Eigen::Isometry3d SensorFrame(Finger finger) const;

  bool connected() const {
    std::lock_guard lock(mu_);
    return connected_;
  }
  std::optional<SafetyFault> fault() const {
    std::lock_guard lock(mu_);
    return latch_.fault();
  }
  void set_client_id(const std::string& id) {
    std::lock_guard lock(mu_);
    client_id_ = id;
  }
  std::string client_id() const {
    std::lock_guard lock(mu_);
    return client_id_;
  }

  const CellConfig config_;
  tactile::TactileCellConfig cell_config_;
  tactile::Ur10Kinematics kinematics_;
  GripperKinematics gripper_kinematics_;

  // Control-thread snapshot of the devices (written by Step, Connect and Recover only).
  RobotSnapshot robot_;
  std::optional<RobotiqStatus> gripper_status_;
  std::array<Eigen::Vector3d, 3> readings_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                           Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 3> peaks_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                        Eigen::Vector3d::Zero()};
  std::array<std::vector<tactile::OptoForceSample>, 3> cycle_samples_;
  // Each DAQ's samples are stamped from its counter at its rate, not by arrival: datagrams
  // arrive in bursts (a descheduled receive thread), which would make force rates meaningless.
  struct StreamClock {
    bool anchored = false;
    std::uint32_t counter0 = 0;
    double t0 = 0.0;     // time_s() of sample counter0
    double last = -1e9;  // the last stamp given
  };
  std::array<StreamClock, 3> stream_clocks_{};
  // The time_s() stamp of a sample that arrived at `arrival` (time_s() clock), strictly after
  // the stream's previous one.
  double StampSample(Finger finger, std::uint32_t counter, double arrival);
  Clock::time_point last_sensor_refresh_{};
  std::uint64_t sensor_cycle_ = 0;
  double t0_ = 0.0;

 private:
  void RequireConnected(const char* action) const;
  void Log(SafetyEventType type, std::string subject, std::string message,
           std::vector<double> received = {}, std::vector<double> applied = {},
           std::int64_t seq = -1, std::string client = {});
  // Caller holds mu_. Sends one input package; on failure latches a connection loss and returns
  // false. With latch_on_failure false it throws instead.
  bool SendLocked(ur::ControlMode mode, const JointVector& q, bool latch_on_failure = true);
  // Caller holds mu_. What is wrong with the devices now, without latching.
  std::optional<SafetyFault> EvaluateDevicesLocked();
  // Caller holds mu_. Evaluates and latches; true if a fault is latched (new or old).
  bool CheckDevicesLocked();
  // Caller holds mu_.
  void LatchLocked(SafetyFault fault);
  void KeepaliveLoop();
  void StartKeepalive();
  void StopKeepalive();
  void TearDown();
  RobotiqCommand DesiredGripperCommandLocked() const;
  void RefreshSnapshot(const rtde::RtdeState& state);
  void RefreshSensorsAndGripper();
  rtde::DashboardClient& Dashboard();
  // Waits (without mu_) until the robot program plays, the script runs and acts on our
  // packages; false on timeout.
  bool WaitForScript(std::chrono::milliseconds timeout);
  void StartSensors(bool bias);
  // Zeroes one running DAQ: the bias command, then waits until the stream is zeroed and
  // discards what came before.
  void BiasSensor(Finger finger);
  void RestartSensor(Finger finger);

  SafetyFilter filter_;
  SafetyLog log_;

  // Devices, created by Connect(). The pointers change only while the keepalive is stopped.
  std::unique_ptr<rtde::RtdeClient> rtde_;
  std::unique_ptr<rtde::DashboardClient> dashboard_;
  std::unique_ptr<robotiq::RobotiqModbusClient> gripper_client_;
  std::unique_ptr<internal::GripperWorker> gripper_worker_;
  std::array<std::unique_ptr<optoforce::OptoForceUdpClient>, 3> sensors_;

  // Shared with the keepalive thread.
  mutable std::mutex mu_;
  bool connected_ = false;  // every device connected: the keepalive checks them
  FaultLatch latch_;
  std::string client_id_;
  bool servo_requested_ = false;
  bool servoing_ = false;
  JointVector requested_ = JointVector::Zero();
  JointVector reference_ = JointVector::Zero();  // the last target sent
  std::uint32_t sequence_ = 0;
  bool script_seen_ = false;  // the script has acted on our packages since (re)starting
  Clock::time_point last_step_{};
  std::uint64_t watchdog_trips_ = 0;
  // Gripper command state (the filtered finger targets and the mode).
  std::array<FilteredFingerCommand, 3> fingers_{};
  bool exploratory_ = false;
  bool gripper_dirty_ = false;

  std::thread keepalive_;
  std::condition_variable keepalive_cv_;
  bool keepalive_stop_ = false;
};

HardwareCell::Impl::Impl(const CellConfig& config)
    : config_([&] {
        ValidateCellConfig(config);
        return config;
      }()),
      kinematics_([&] {
        tactile::Ur10Parameters p;
        for (int i = 0; i < 6; ++i) {
          const auto k = static_cast<std::size_t>(i);
          // IK stays inside the joint limits the safety layer enforces.
          p.position_lower[k] = config.safety.joint_lower[i];
          p.position_upper[k] = config.safety.joint_upper[i];
          p.velocity_limit[k] = config.safety.SpeedLimits()[i];
        }
        try {
          return tactile::Ur10Kinematics(p);
        } catch (const std::invalid_argument& e) {
          Fail(ErrorCode::kInvalidArgument,
               std::string("cell config: the safety joint limits do not make valid UR10 "
                           "kinematics: ") +
                   e.what());
        }
      }()),
      filter_(config.safety, kinematics_, config.calibration.robot_base, config.period_s(),
              tactile::GripperGeometry{}.proximal_upper),
      log_(config.log_path, "liftgym hardware cell: robot " + config.robot.host + ", gripper " +
                                config.gripper.host + ", control rate " +
                                std::to_string(static_cast<int>(config.control_rate_hz)) + " Hz") {
  cell_config_.time_step_s = config_.period_s();
  cell_config_.robot_base = config_.calibration.robot_base;
  gripper_kinematics_ = GripperKinematics(cell_config_.gripper);
  for (auto& f : fingers_) f = {0.0, config_.safety.grip_force_min_n, false, false};
}

HardwareCell::Impl::~Impl() { Disconnect(); }

void HardwareCell::Impl::Log(SafetyEventType type, std::string subject, std::string message,
                             std::vector<double> received, std::vector<double> applied,
                             std::int64_t seq, std::string client) {
  SafetyEvent e;
  e.type = type;
  e.client = std::move(client);
  e.subject = std::move(subject);
  e.message = std::move(message);
  e.received = std::move(received);
  e.applied = std::move(applied);
  e.seq = seq;
  log_.Write(std::move(e));
}

void HardwareCell::Impl::RequireConnected(const char* action) const {
  std::lock_guard lock(mu_);
  if (!connected_) {
    Fail(ErrorCode::kFailedPrecondition,
         std::string("cannot ") + action + ": the hardware cell is not connected (call Connect())");
  }
}

bool HardwareCell::Impl::SendLocked(ur::ControlMode mode, const JointVector& q,
                                    bool latch_on_failure) {
  ++sequence_;
  std::map<std::string, rtde::RtdeValue> values;
  const auto& names = InputNames();
  values[names[0]] = static_cast<std::int32_t>(sequence_);
  values[names[1]] = static_cast<std::int32_t>(mode);
  for (int i = 0; i < 6; ++i) values[names[static_cast<std::size_t>(2 + i)]] = q[i];
  try {
    rtde_->SendInputs(values);
    return true;
  } catch (const Error& e) {
    if (!latch_on_failure) throw;
    LatchLocked({SafetyFaultKind::kRobotConnectionLost, "robot",
                 std::string("cannot send commands to the robot: ") + e.what()});
    return false;
  }
}

std::optional<SafetyFault> HardwareCell::Impl::EvaluateDevicesLocked() {
  const std::string where = config_.robot.host + ":" + std::to_string(config_.robot.rtde_port);
  if (!rtde_ || !rtde_->connected()) {
    const std::string reason = rtde_ ? rtde_->disconnect_reason() : std::string("not connected");
    return SafetyFault{SafetyFaultKind::kRobotConnectionLost, "robot",
                       "the RTDE connection to the robot at " + where + " is lost (" + reason +
                           "); the robot-side watchdog stops the arm. Check the network, then "
                           "call Recover()"};
  }
  const rtde::RtdeState state = rtde_->LatestState();
  if (state.counter > 0) {
    const RobotSnapshot r = Decode(state);
    if (auto fault = EvaluateRobotState(r.safety)) return fault;
    // The script echoes the sequence number it acted on; a script that stopped acting is as bad
    // as one that is not running.
    const auto lag = static_cast<std::int32_t>(sequence_ - static_cast<std::uint32_t>(r.echo));
    const double max_lag = config_.robot.max_script_lag_s * config_.control_rate_hz;
    if (lag >= 0 && lag <= max_lag) {
      script_seen_ = true;
    } else if (script_seen_) {
      return SafetyFault{SafetyFaultKind::kRobotNotRunning, "robot",
                         "the liftgym control script has not acted on the bridge's last " +
                             std::to_string(lag) + " commands (more than " +
                             std::to_string(config_.robot.max_script_lag_s) +
                             " s): the robot program may hang. Stop it on the teach pendant, then "
                             "call Recover()"};
    }
  }
  if (gripper_worker_) {
    if (auto f = gripper_worker_->fault()) return f;
  }
  for (Finger f : tactile::kFingers) {
    const auto& sensor = sensors_[Index(f)];
    if (!sensor || sensor->healthy()) continue;
    const auto& e = config_.optoforce.sensors[Index(f)];
    const auto latest = sensor->Latest();
    std::string why;
    if (latest && optoforce::StatusHasError(latest->status)) {
      why = "it reports " + optoforce::DescribeStatus(latest->status);
    } else {
      why = "no sample for more than " + Millis(config_.optoforce.stale_after);
    }
    return SafetyFault{SafetyFaultKind::kSensorLoss, FingerLabel(f) + " sensor",
                       "the " + FingerLabel(f) + " fingertip sensor (OptoForce DAQ at " + e.host +
                           ":" + std::to_string(e.port) + ") is lost: " + why +
                           ". Check its cable and power, then call Recover()"};
  }
  return std::nullopt;
}

void HardwareCell::Impl::LatchLocked(SafetyFault fault) {
  const std::string kind(SafetyFaultKindName(fault.kind));
  const std::string message = fault.device + ": " + fault.message;
  if (!latch_.Latch(std::move(fault))) return;
  servo_requested_ = false;
  const bool was_servoing = servoing_;
  servoing_ = false;
  Log(SafetyEventType::kFaultLatched, kind, message, {}, {}, static_cast<std::int64_t>(sequence_));
  if (was_servoing) Log(SafetyEventType::kHold, "arm", "safety fault: " + kind);
  // Stop the arm now rather than at the next keepalive tick (a send failure latches nothing
  // further: the latch is taken).
  if (rtde_ && rtde_->connected()) SendLocked(ur::ControlMode::kHold, reference_);
}

bool HardwareCell::Impl::CheckDevicesLocked() {
  if (latch_.latched()) return true;
  if (auto fault = EvaluateDevicesLocked()) {
    LatchLocked(std::move(*fault));
    return true;
  }
  return false;
}

void HardwareCell::Impl::StartKeepalive() {
  {
    std::lock_guard lock(mu_);
    keepalive_stop_ = false;
  }
  keepalive_ = std::thread([this] { KeepaliveLoop(); });
}

void HardwareCell::Impl::StopKeepalive() {
  {
    std::lock_guard lock(mu_);
    keepalive_stop_ = true;
  }
  keepalive_cv_.notify_all();
  if (keepalive_.joinable()) keepalive_.join();
}

void HardwareCell::Impl::KeepaliveLoop() {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.period_s()));
  const auto watchdog = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.safety.step_watchdog_s));
  std::unique_lock lock(mu_);
  auto next = Clock::now() + period;
  while (!keepalive_stop_) {
    keepalive_cv_.wait_until(lock, next, [this] { return keepalive_stop_; });
    if (keepalive_stop_) break;
    const auto now = Clock::now();
    next += period;
    if (now - next > 5 * period) next = now + period;  // after a stall, no burst
    if (connected_) CheckDevicesLocked();
    if (servoing_ && now - last_step_ > watchdog) {
      servoing_ = false;
      ++watchdog_trips_;
      Log(SafetyEventType::kWatchdogTrip, "arm",
          "no Step() for " +
              std::to_string(
                  std::chrono::duration_cast<std::chrono::milliseconds>(now - last_step_).count()) +
              " ms (step watchdog " + std::to_string(config_.safety.step_watchdog_s) +
              " s): the arm holds until the next Step()",
          {}, {}, static_cast<std::int64_t>(sequence_));
    }
    if (!servoing_ && rtde_ && rtde_->connected()) SendLocked(ur::ControlMode::kHold, reference_);
  }
}

RobotiqCommand HardwareCell::Impl::DesiredGripperCommandLocked() const {
  const tactile::GripperGeometry& g = cell_config_.gripper;
  RobotiqCommand c;
  c.activate = true;
  c.mode = gripper::ModeFor(exploratory_);
  c.go_to = true;
  c.individual_finger_control = true;
  c.individual_scissor_control = false;
  const std::uint8_t speed = tactile::MmPerSToSpeedCount(config_.gripper.speed_mm_s);
  for (Finger f : tactile::kFingers) {
    const FilteredFingerCommand& cmd = fingers_[Index(f)];
    auto& a = c.actuators[Index(f)];
    a.position =
        exploratory_ && f != Finger::kA
            ? gripper::kExploratoryCurledCount
            : tactile::FingerTravelToPositionCount(gripper::TravelFromAngle(cmd.angle, g), c.mode);
    a.speed = speed;
    a.force = tactile::NewtonToForceCount(cmd.force_n);
  }
  return c;
}

void HardwareCell::Impl::RefreshSnapshot(const rtde::RtdeState& state) { robot_ = Decode(state); }

double HardwareCell::Impl::StampSample(Finger finger, std::uint32_t counter, double arrival) {
  StreamClock& c = stream_clocks_[Index(finger)];
  const double period = 1.0 / config_.optoforce.rate_hz;
  // Sample counters only grow while a stream runs; one that went back is a restarted stream.
  const bool restarted = c.anchored && static_cast<std::int32_t>(counter - c.counter0) < 0;
  double t = c.t0 + static_cast<double>(static_cast<std::uint32_t>(counter - c.counter0)) * period;
  // A stamp far behind the arrival: the DAQ's clock runs slow against the robot's, or samples
  // were lost in a long gap; start again from the arrival.
  constexpr double kMaxLag = 0.05;  // s
  if (!c.anchored || restarted || arrival - t > kMaxLag) {
    c.anchored = true;
    c.counter0 = counter;
    c.t0 = arrival;
    t = arrival;
  } else if (t > arrival) {
    // A sample cannot be taken after it arrived: the path is faster now than when the clock
    // was anchored (or the DAQ's clock runs fast). Move the anchor back.
    c.t0 -= t - arrival;
    t = arrival;
  }
  t = std::max(t, c.last + 1e-6);
  c.last = t;
  return t;
}

void HardwareCell::Impl::RefreshSensorsAndGripper() {
  if (gripper_worker_) {
    if (auto s = gripper_worker_->status()) gripper_status_ = s;
  }
  // The DAQs stream faster than the control cycle: take every sample. The cycle's reading is the
  // mean of the samples that arrived within it (the impulse over the cycle, as the simulation's
  // contact force is over its step); samples older than one period (the cell stood idle between
  // steps) go to the stream only.
  const auto now = Clock::now();
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.period_s()));
  const auto window_start = std::max(last_sensor_refresh_, now - period);
  last_sensor_refresh_ = now;
  ++sensor_cycle_;
  const double t_now = robot_.timestamp - t0_;
  for (Finger f : tactile::kFingers) {
    const std::size_t k = Index(f);
    const auto& sensor = sensors_[k];
    cycle_samples_[k].clear();
    if (!sensor) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d peak = Eigen::Vector3d::Zero();
    int in_cycle = 0;
    for (const optoforce::OptoForceReading& r : sensor->Drain()) {
      const Eigen::Vector3d force(r.force_n[0], r.force_n[1], r.force_n[2]);
      const double age = std::chrono::duration<double>(now - r.received_at).count();
      tactile::OptoForceSample s;
      s.time = StampSample(f, r.counter, t_now - age);
      s.counter = r.counter;
      s.force = force;
      cycle_samples_[k].push_back(s);
      if (r.received_at >= window_start) {
        sum += force;
        if (force.norm() > peak.norm()) peak = force;
        ++in_cycle;
      }
    }
    if (in_cycle > 0) {
      readings_[k] = sum / in_cycle;
      peaks_[k] = peak;
    } else if (const auto r = sensor->Latest()) {
      readings_[k] = peaks_[k] = Eigen::Vector3d(r->force_n[0], r->force_n[1], r->force_n[2]);
    }
  }
}

rtde::DashboardClient& HardwareCell::Impl::Dashboard() {
  if (dashboard_ && !dashboard_->connected()) dashboard_.reset();
  if (!dashboard_) {
    rtde::DashboardClientOptions o;
    o.host = config_.robot.host;
    o.port = config_.robot.dashboard_port;
    auto d = std::make_unique<rtde::DashboardClient>(o);
    d->Connect();
    dashboard_ = std::move(d);
  }
  return *dashboard_;
}

bool HardwareCell::Impl::WaitForScript(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  std::uint64_t after = rtde_->LatestState().counter;
  while (Clock::now() < deadline) {
    rtde::RtdeState s;
    try {
      s = rtde_->WaitForState(after, config_.robot.state_timeout);
    } catch (const Error& e) {
      if (e.code() == ErrorCode::kUnavailable) return false;
      continue;
    }
    after = s.counter;
    const RobotSnapshot r = Decode(s);
    std::lock_guard lock(mu_);
    if (r.safety.runtime_state != static_cast<std::uint32_t>(rtde::RuntimeState::kPlaying) ||
        r.safety.script_state == static_cast<std::int32_t>(ur::ScriptState::kNotRunning)) {
      continue;
    }
    const auto lag = static_cast<std::int32_t>(sequence_ - static_cast<std::uint32_t>(r.echo));
    if (lag >= 0 && lag <= config_.robot.max_script_lag_s * config_.control_rate_hz) {
      script_seen_ = true;
      return true;
    }
  }
  return false;
}

void HardwareCell::Impl::StartSensors(bool bias) {
  const OptoForceConfig& o = config_.optoforce;
  for (Finger f : tactile::kFingers) {
    auto& sensor = sensors_[Index(f)];
    if (!sensor) {
      optoforce::OptoForceUdpClientOptions opts;
      opts.name = FingerLabel(f) + " sensor";
      opts.host = o.sensors[Index(f)].host;
      opts.port = o.sensors[Index(f)].port;
      opts.stale_after = o.stale_after;
      opts.response_timeout = o.start_timeout;
      auto client = std::make_unique<optoforce::OptoForceUdpClient>(opts);
      std::lock_guard lock(mu_);
      sensor = std::move(client);
    }
    sensor->SetRate(o.rate_hz);
    sensor->SetFilter(o.filter_hz);
    sensor->Start();
  }
  for (Finger f : tactile::kFingers) {
    auto& sensor = sensors_[Index(f)];
    const auto& e = o.sensors[Index(f)];
    try {
      sensor->WaitForNextSample(o.start_timeout);
      if (bias) BiasSensor(f);
    } catch (const Error& err) {
      Fail(ErrorCode::kUnavailable,
           "the " + FingerLabel(f) + " fingertip sensor (OptoForce DAQ at " + e.host + ":" +
               std::to_string(e.port) + ") sends no samples after the start command: " +
               err.what() + ". Check its address, cable and power");
    }
  }
}

void HardwareCell::Impl::BiasSensor(Finger f) {
  auto& sensor = sensors_[Index(f)];
  const auto timeout = config_.optoforce.start_timeout;
  // The DAQ zeroes on the next sample it takes; two samples later the stream is zeroed.
  sensor->Bias();
  const auto first = sensor->WaitForNextSample(timeout);
  sensor->WaitForSample(first.counter, timeout);
  sensor->Drain();  // the samples before the zeroing belong to no cycle
}

void HardwareCell::Impl::ZeroSensors(const std::string& reason) {
  RequireConnected("zero the fingertip sensors");
  {
    std::lock_guard lock(mu_);
    latch_.ThrowIfLatched("zero the fingertip sensors");
  }
  for (Finger f : tactile::kFingers) {
    try {
      BiasSensor(f);
    } catch (const Error& err) {
      const auto& e = config_.optoforce.sensors[Index(f)];
      Fail(ErrorCode::kUnavailable, "the " + FingerLabel(f) + " fingertip sensor (OptoForce DAQ at " +
                                        e.host + ":" + std::to_string(e.port) +
                                        ") did not zero: " + err.what());
    }
  }
  RefreshSensorsAndGripper();
  std::lock_guard lock(mu_);
  Log(SafetyEventType::kNote, "sensors", "fingertip sensors zeroed: " + reason, {}, {}, -1, client_id_);
}

void HardwareCell::Impl::RestartSensor(Finger f) {
  auto& sensor = sensors_[Index(f)];
  sensor->Stop();
  sensor->Start();
  sensor->WaitForNextSample(config_.optoforce.start_timeout);
  stream_clocks_[Index(f)].anchored = false;
}

void HardwareCell::Impl::Connect() {
  {
    std::lock_guard lock(mu_);
    if (connected_ || rtde_) {
      Fail(ErrorCode::kFailedPrecondition, "the hardware cell is already connected");
    }
  }
  Log(SafetyEventType::kNote, "connect", "connecting to the devices");
  try {
    // --- UR10 over RTDE ---
    rtde::RtdeClientOptions o;
    o.host = config_.robot.host;
    o.port = config_.robot.rtde_port;
    o.frequency_hz = config_.control_rate_hz;
    o.output_names = OutputNames();
    o.input_names = InputNames();
    o.silence_timeout = config_.robot.silence_timeout;
    o.on_message = [this](const rtde::TextMessage& m) {
      Log(SafetyEventType::kNote, "robot message",
          std::string(rtde::MessageLevelName(m.level)) + " from " + m.source + ": " + m.message);
    };
    {
      auto client = std::make_unique<rtde::RtdeClient>(o);
      std::lock_guard lock(mu_);
      rtde_ = std::move(client);
    }
    rtde_->Connect();
    if (rtde_->frequency_hz() < config_.control_rate_hz - 1e-6) {
      Fail(ErrorCode::kFailedPrecondition,
           "control_rate_hz is " + std::to_string(static_cast<int>(config_.control_rate_hz)) +
               " Hz but the controller (software " + rtde_->controller_version().ToString() +
               ") publishes at most " + std::to_string(static_cast<int>(rtde_->frequency_hz())) +
               " Hz: set control_rate_hz to 125 for a CB3");
    }
    RefreshSnapshot(rtde_->WaitForState(0, config_.robot.script_start_timeout));
    t0_ = robot_.timestamp;
    stream_clocks_ = {};
    {
      std::lock_guard lock(mu_);
      reference_ = requested_ = robot_.q;
      servo_requested_ = servoing_ = false;
      script_seen_ = false;
      SendLocked(ur::ControlMode::kHold, reference_, /*latch_on_failure=*/false);
    }
    StartKeepalive();
    const bool playing =
        robot_.safety.runtime_state == static_cast<std::uint32_t>(rtde::RuntimeState::kPlaying);
    const auto robot_fault = EvaluateRobotState(robot_.safety);
    const bool blocked = robot_fault && robot_fault->kind != SafetyFaultKind::kRobotNotRunning;
    const bool powered =
        robot_.safety.robot_mode == static_cast<std::int32_t>(rtde::RobotMode::kRunning);
    if (!playing && config_.robot.play_program_on_connect && !blocked && powered) {
      Log(SafetyEventType::kNote, "robot", "starting the robot program (dashboard play)");
      Dashboard().Play();
    }
    WaitForScript(config_.robot.script_start_timeout);  // if not, the check below latches it

    // --- Robotiq 3-Finger over Modbus TCP ---
    robotiq::RobotiqModbusClientOptions g;
    g.host = config_.gripper.host;
    g.port = config_.gripper.port;
    g.unit_id = config_.gripper.unit_id;
    g.response_timeout = config_.gripper.response_timeout;
    g.poll_period = config_.gripper.poll_period;
    {
      auto client = std::make_unique<robotiq::RobotiqModbusClient>(g);
      std::lock_guard lock(mu_);
      gripper_client_ = std::move(client);
    }
    gripper_client_->Connect();
    const RobotiqStatus status = gripper_client_->ReadStatus();
    RobotiqCommand initial;
    {
      std::lock_guard lock(mu_);
      exploratory_ = false;
      for (auto& f : fingers_) f = {0.0, config_.safety.grip_force_min_n, false, false};
      initial = DesiredGripperCommandLocked();
      gripper_dirty_ = false;
    }
    if (!gripper_client_->latched_fault()) {
      if (!(status.activated && status.init_status == tactile::GripperInitStatus::kReady)) {
        gripper_client_->Activate(config_.gripper.activation_timeout);
      }
      if (gripper_client_->last_status()->mode != initial.mode) {
        gripper_client_->SetMode(initial.mode, config_.gripper.activation_timeout);
      }
      gripper_client_->Command(initial);
    }
    {
      auto worker = std::make_unique<internal::GripperWorker>(
          *gripper_client_,
          internal::GripperWorkerOptions{config_.gripper.poll_period, config_.gripper.echo_timeout,
                                         config_.gripper.activation_timeout});
      std::lock_guard lock(mu_);
      gripper_worker_ = std::move(worker);
    }
    if (const auto code = gripper_client_->latched_fault()) {
      std::lock_guard lock(mu_);
      LatchLocked({SafetyFaultKind::kGripperFault, "gripper",
                   "at connection the gripper reports " + robotiq::DescribeRobotiqFault(*code) +
                       "; call Recover() to reset it"});
    }
    gripper_worker_->Start(gripper_client_->last_command());
    gripper_worker_->SetDesired(initial);

    // --- OptoForce DAQs over UDP ---
    StartSensors(/*bias=*/true);
    RefreshSensorsAndGripper();
    {
      std::lock_guard lock(mu_);
      connected_ = true;
      CheckDevicesLocked();
    }
    const auto f = fault();
    Log(SafetyEventType::kConnected, "cell",
        f ? "connected with a latched fault: " + std::string(SafetyFaultKindName(f->kind))
          : "connected; robot controller " + rtde_->controller_version().ToString());
  } catch (const std::exception& e) {
    Log(SafetyEventType::kNote, "connect", std::string("connection failed: ") + e.what());
    TearDown();
    throw;
  }
}

void HardwareCell::Impl::TearDown() {
  StopKeepalive();
  // Under mu_: status() reads these pointers from other threads. None of the threads joined
  // here (gripper, sensors, RTDE receive) ever takes mu_.
  std::lock_guard lock(mu_);
  if (rtde_ && rtde_->connected()) {
    servoing_ = servo_requested_ = false;
    try {
      SendLocked(ur::ControlMode::kHold, reference_, /*latch_on_failure=*/false);
    } catch (const Error&) {
      // Going anyway; the robot-side watchdog stops the program.
    }
  }
  connected_ = false;
  if (gripper_worker_) gripper_worker_->Stop();
  gripper_worker_.reset();
  gripper_client_.reset();
  for (auto& s : sensors_) s.reset();
  if (rtde_) rtde_->Disconnect();
  rtde_.reset();
  dashboard_.reset();
}

void HardwareCell::Impl::Disconnect() {
  bool was_connected;
  {
    std::lock_guard lock(mu_);
    was_connected = connected_ || rtde_ != nullptr;
  }
  if (!was_connected) return;
  TearDown();
  Log(SafetyEventType::kDisconnected, "cell",
      "disconnected; the robot-side watchdog stops the program");
}

void HardwareCell::Impl::Step() {
  RequireConnected("step the cell");
  std::uint64_t after = 0;
  {
    std::lock_guard lock(mu_);
    latch_.ThrowIfLatched("step the cell");
    if (CheckDevicesLocked()) latch_.ThrowIfLatched("step the cell");
    last_step_ = Clock::now();
    if (servo_requested_) {
      if (!servoing_) {
        // Start (or resume after a hold) from where the arm is now: it may have moved on while
        // stopping since the last Step().
        const rtde::RtdeState latest = rtde_->LatestState();
        reference_ = latest.counter > robot_.counter ? Decode(latest).q : robot_.q;
        servoing_ = true;
        Log(SafetyEventType::kServoStarted, "arm", "the arm follows the targets", {}, {}, -1,
            client_id_);
      }
      const ClampedJointTarget next = filter_.ClampStep(reference_, requested_);
      try {
        filter_.CheckArmTarget(next.q, "the next arm target on the way");
      } catch (const Error& e) {
        servo_requested_ = servoing_ = false;
        Log(SafetyEventType::kCommandRefused, "arm", e.what(), ToStd(requested_), ToStd(next.q), -1,
            client_id_);
        Log(SafetyEventType::kHold, "arm", "refused target");
        SendLocked(ur::ControlMode::kHold, reference_);
        throw;
      }
      if (!SendLocked(ur::ControlMode::kServoJoints, next.q))
        latch_.ThrowIfLatched("step the cell");
      reference_ = next.q;
      std::string clamped;
      for (int i = 0; i < 6; ++i) {
        if (next.clamped[static_cast<std::size_t>(i)]) {
          clamped += (clamped.empty() ? "speed-clamped: " : ", ") + std::string(JointName(i));
        }
      }
      Log(SafetyEventType::kCommandApplied, "arm", clamped, ToStd(requested_), ToStd(next.q),
          static_cast<std::int64_t>(sequence_), client_id_);
    } else if (!SendLocked(ur::ControlMode::kHold, reference_)) {
      latch_.ThrowIfLatched("step the cell");
    }
    if (gripper_dirty_) {
      gripper_worker_->SetDesired(DesiredGripperCommandLocked());
      gripper_dirty_ = false;
    }
    after = robot_.counter;
  }
  rtde::RtdeState state;
  try {
    state = rtde_->WaitForState(after, config_.robot.state_timeout);
  } catch (const Error& e) {
    std::lock_guard lock(mu_);
    LatchLocked({SafetyFaultKind::kRobotConnectionLost, "robot",
                 std::string("no state from the robot: ") + e.what()});
    latch_.ThrowIfLatched("step the cell");
  }
  RefreshSnapshot(state);
  RefreshSensorsAndGripper();
  std::lock_guard lock(mu_);
  if (CheckDevicesLocked()) latch_.ThrowIfLatched("step the cell");
}

void HardwareCell::Impl::SetArmJointTargets(const JointVector& q) {
  RequireConnected("command the arm");
  std::lock_guard lock(mu_);
  Log(SafetyEventType::kCommandReceived, "arm", "", ToStd(q), {}, -1, client_id_);
  try {
    latch_.ThrowIfLatched("command the arm");
    filter_.CheckArmTarget(q);
  } catch (const Error& e) {
    Log(SafetyEventType::kCommandRefused, "arm", e.what(), ToStd(q), {}, -1, client_id_);
    throw;
  }
  requested_ = q;
  servo_requested_ = true;
}

void HardwareCell::Impl::SetFingerTarget(Finger finger, double angle, double force_n) {
  RequireConnected("command the gripper");
  std::lock_guard lock(mu_);
  const std::string subject = FingerLabel(finger);
  Log(SafetyEventType::kCommandReceived, subject, "", {angle, force_n}, {}, -1, client_id_);
  FilteredFingerCommand filtered;
  try {
    latch_.ThrowIfLatched("command the gripper");
    filtered = filter_.FilterFinger(finger, angle, force_n);
  } catch (const Error& e) {
    Log(SafetyEventType::kCommandRefused, subject, e.what(), {angle, force_n}, {}, -1, client_id_);
    throw;
  }
  std::string note;
  if (filtered.angle_clamped) note += "angle clamped to the finger's travel";
  if (filtered.force_clamped) {
    note += std::string(note.empty() ? "" : "; ") + "force clamped to the grip force range";
  }
  Log(SafetyEventType::kCommandApplied, subject, note, {angle, force_n},
      {filtered.angle, filtered.force_n}, -1, client_id_);
  fingers_[Index(finger)] = filtered;
  gripper_dirty_ = true;
}

void HardwareCell::Impl::SetExploratoryMode(bool exploratory) {
  RequireConnected("change the finger mode");
  std::lock_guard lock(mu_);
  const std::string mode = exploratory ? "exploratory" : "pinch";
  Log(SafetyEventType::kCommandReceived, "mode", mode, {exploratory ? 1.0 : 0.0}, {}, -1,
      client_id_);
  try {
    latch_.ThrowIfLatched("change the finger mode");
  } catch (const Error& e) {
    Log(SafetyEventType::kCommandRefused, "mode", e.what(), {exploratory ? 1.0 : 0.0}, {}, -1,
        client_id_);
    throw;
  }
  exploratory_ = exploratory;
  if (exploratory) {
    // As the simulation: A straight, B and C curled, all at the highest force allowed.
    const double force = config_.safety.grip_force_max_n;
    fingers_[Index(Finger::kA)] = {0.0, force, false, false};
    for (Finger f : {Finger::kB, Finger::kC}) {
      fingers_[Index(f)] = {GripperKinematics::kCurledProximalAngle, force, false, false};
    }
  }
  Log(SafetyEventType::kCommandApplied, "mode", mode, {exploratory ? 1.0 : 0.0},
      {exploratory ? 1.0 : 0.0}, -1, client_id_);
  gripper_dirty_ = true;
}

void HardwareCell::Impl::Hold(const std::string& reason) {
  RequireConnected("hold the arm");
  std::lock_guard lock(mu_);
  servo_requested_ = false;
  if (servoing_) {
    servoing_ = false;
    Log(SafetyEventType::kHold, "arm", reason, {}, {}, -1, client_id_);
  }
}

void HardwareCell::Impl::SetSpeedScale(double scale) {
  std::lock_guard lock(mu_);
  filter_.set_speed_scale(scale);
  Log(SafetyEventType::kNote, "speed scale",
      "joint speed limits scaled by " + std::to_string(scale), {scale}, {scale}, -1, client_id_);
}

void HardwareCell::Impl::Recover(const std::string& operator_name) {
  RequireConnected("recover");
  if (operator_name.empty()) {
    Fail(ErrorCode::kInvalidArgument, "Recover() needs the operator's name for the safety log");
  }
  auto action = [&](const std::string& subject, const std::string& what) {
    Log(SafetyEventType::kRecoveryAction, subject, what, {}, {}, -1, operator_name);
  };
  {
    std::lock_guard lock(mu_);
    if (!latch_.latched()) {
      Log(SafetyEventType::kRecoveryRequested, "none", "nothing to recover: no fault is latched",
          {}, {}, -1, operator_name);
      return;
    }
    const SafetyFault& f = *latch_.fault();
    Log(SafetyEventType::kRecoveryRequested, std::string(SafetyFaultKindName(f.kind)),
        f.device + ": " + f.message, {}, {}, -1, operator_name);
  }
  try {
    // 1. The RTDE connection (the recipes go again with the handshake).
    if (!rtde_->connected()) {
      action("robot", "reconnecting RTDE");
      rtde_->Reconnect();
    }
    RefreshSnapshot(rtde_->WaitForState(rtde_->LatestState().counter, config_.robot.state_timeout));

    // 2. The robot's safety state.
    auto robot = EvaluateRobotState(robot_.safety);
    if (robot && robot->kind == SafetyFaultKind::kProtectiveStop) {
      action("robot", "closing the safety popup and unlocking the protective stop (dashboard)");
      Dashboard().CloseSafetyPopup();
      Dashboard().UnlockProtectiveStop();
      const auto deadline = Clock::now() + config_.robot.script_start_timeout;
      do {
        RefreshSnapshot(rtde_->WaitForState(robot_.counter, config_.robot.state_timeout));
        robot = EvaluateRobotState(robot_.safety);
      } while (robot && robot->kind == SafetyFaultKind::kProtectiveStop && Clock::now() < deadline);
    }
    if (robot && robot->kind != SafetyFaultKind::kRobotNotRunning) {
      Fail(ErrorCode::kFailedPrecondition,
           "cannot recover from here: " + robot->message + " (the fault stays latched)");
    }
    if (robot) {
      // Not running: the program stopped (e.g. the robot-side watchdog after a lost connection).
      if (robot_.safety.robot_mode != static_cast<std::int32_t>(rtde::RobotMode::kRunning)) {
        Fail(ErrorCode::kFailedPrecondition,
             "cannot recover from here: " + robot->message + " (the fault stays latched)");
      }
      {
        std::lock_guard lock(mu_);
        script_seen_ = false;  // the echo must catch up afresh
      }
      action("robot", "starting the robot program (dashboard play)");
      Dashboard().Play();
      if (!WaitForScript(config_.robot.script_start_timeout)) {
        Fail(ErrorCode::kDeadlineExceeded,
             "the robot program was started but the liftgym control script did not act on the "
             "bridge's commands within " +
                 Millis(config_.robot.script_start_timeout) +
                 ": check that the loaded program runs liftgym_control.script");
      }
    } else {
      {
        std::lock_guard lock(mu_);
        script_seen_ = false;
      }
      const auto wait = std::chrono::milliseconds(
          static_cast<std::int64_t>(1000.0 * config_.robot.max_script_lag_s) + 100);
      if (!WaitForScript(wait)) {
        Fail(ErrorCode::kFailedPrecondition,
             "the robot program plays but the liftgym control script does not act on the "
             "bridge's commands: stop the program on the teach pendant, then call Recover() "
             "(the fault stays latched)");
      }
    }

    // 3. The gripper. Its thread owns the client: stop it before looking.
    gripper_worker_->Stop();
    if (gripper_worker_->fault() || gripper_client_->latched_fault() ||
        !gripper_client_->connected()) {
      if (!gripper_client_->connected()) {
        action("gripper", "reconnecting Modbus TCP");
        gripper_client_->Reconnect();
      }
      const RobotiqStatus s = gripper_client_->ReadStatus();
      if (gripper_client_->latched_fault()) {
        action("gripper", "resetting the gripper (rACT = 0, then activation)");
        gripper_client_->ResetFaults(config_.gripper.activation_timeout);
      } else if (!(s.activated && s.init_status == tactile::GripperInitStatus::kReady)) {
        action("gripper", "activating the gripper");
        gripper_client_->Activate(config_.gripper.activation_timeout);
      }
      RobotiqCommand open;
      {
        // The reset opened the fingers; keep them so, in the current mode.
        std::lock_guard lock(mu_);
        for (auto& f : fingers_) f = {0.0, config_.safety.grip_force_min_n, false, false};
        if (exploratory_) {
          fingers_[Index(Finger::kB)].angle = fingers_[Index(Finger::kC)].angle =
              GripperKinematics::kCurledProximalAngle;
        }
        open = DesiredGripperCommandLocked();
        gripper_dirty_ = false;
      }
      if (gripper_client_->last_status()->mode != open.mode) {
        gripper_client_->SetMode(open.mode, config_.gripper.activation_timeout);
      }
      gripper_client_->Command(open);
      gripper_client_->WaitForEcho(config_.gripper.echo_timeout);
      gripper_worker_->ClearFault();
      gripper_worker_->SetDesired(open);
    }
    gripper_worker_->Start(gripper_client_->last_command());

    // 4. The fingertip sensors (not re-biased: the fingers may be loaded).
    for (Finger f : tactile::kFingers) {
      if (sensors_[Index(f)]->healthy()) continue;
      action(FingerLabel(f) + " sensor", "restarting the stream");
      try {
        RestartSensor(f);
      } catch (const Error& e) {
        Fail(ErrorCode::kUnavailable,
             "the " + FingerLabel(f) +
                 " fingertip sensor sends no samples after a restart: " + e.what());
      }
    }

    // 5. Everything again, on a fresh state.
    RefreshSnapshot(rtde_->WaitForState(rtde_->LatestState().counter, config_.robot.state_timeout));
    RefreshSensorsAndGripper();
    std::lock_guard lock(mu_);
    if (auto problem = EvaluateDevicesLocked()) {
      Fail(ErrorCode::kFailedPrecondition, "recovery incomplete, the fault stays latched: " +
                                               problem->device + ": " + problem->message);
    }
    // 6. Clear. The arm holds until new targets arrive.
    latch_.Clear();
    servo_requested_ = servoing_ = false;
    reference_ = requested_ = robot_.q;
    Log(SafetyEventType::kRecovered, "cell", "fault cleared by the operator", {}, {}, -1,
        operator_name);
  } catch (const std::exception& e) {
    Log(SafetyEventType::kRecoveryFailed, "cell", e.what(), {}, {}, -1, operator_name);
    throw;
  }
}

HardwareCellStatus HardwareCell::Impl::status() const {
  std::lock_guard lock(mu_);
  HardwareCellStatus s;
  s.connected = connected_;
  s.servoing = servoing_;
  s.fault = latch_.fault();
  s.last_sequence = static_cast<std::int32_t>(sequence_);
  s.watchdog_trips = watchdog_trips_;
  if (rtde_) s.state_packages = rtde_->LatestState().counter;
  if (gripper_worker_) {
    s.gripper = gripper_worker_->status();
    s.gripper_echoes_checked = gripper_worker_->echoes_checked();
  }
  return s;
}

double HardwareCell::Impl::FingerAngle(Finger finger) const {
  if (!gripper_status_) return 0.0;
  const std::uint8_t count = gripper_status_->actuators[Index(finger)].position;
  const double travel = tactile::FingerPositionCountToTravel(count, gripper_status_->mode);
  return gripper::AngleFromTravel(travel, cell_config_.gripper);
}

Eigen::Isometry3d HardwareCell::Impl::PalmPose() const {
  return cell_config_.robot_base * kinematics_.FlangePose(robot_.q);
}

Eigen::Isometry3d HardwareCell::Impl::SensorFrame(Finger finger) const {
  // The finger geometry follows the mode the gripper is in (gMOD), not the one asked for.
  const bool exploratory = gripper_status_ ? gripper_status_->mode != GripperMode::kPinch : false;
  return PalmPose() *
         gripper_kinematics_.SensorFrameInPalm(finger, FingerAngle(finger), exploratory) *
         config_.calibration.sensor_frame_correction[Index(finger)];
}

// ---------------------------------------------------------------------------------------------

HardwareCell::HardwareCell(const CellConfig& config) : impl_(std::make_unique<Impl>(config)) {}
HardwareCell::~HardwareCell() = default;

void HardwareCell::Connect() { impl_->Connect(); }
void HardwareCell::Disconnect() { impl_->Disconnect(); }
bool HardwareCell::connected() const { return impl_->connected(); }
void HardwareCell::set_client_id(const std::string& client_id) { impl_->set_client_id(client_id); }
std::string HardwareCell::client_id() const { return impl_->client_id(); }
std::optional<SafetyFault> HardwareCell::fault() const { return impl_->fault(); }
void HardwareCell::Recover(const std::string& operator_name) { impl_->Recover(operator_name); }
void HardwareCell::Hold(const std::string& reason) { impl_->Hold(reason); }
void HardwareCell::ZeroSensors(const std::string& reason) { impl_->ZeroSensors(reason); }
void HardwareCell::SetSpeedScale(double scale) { impl_->SetSpeedScale(scale); }
HardwareCellStatus HardwareCell::status() const { return impl_->status(); }
const CellConfig& HardwareCell::cell_config() const { return impl_->config_; }
const GripperKinematics& HardwareCell::gripper_kinematics() const {
  return impl_->gripper_kinematics_;
}
JointVector HardwareCell::ArmJointVelocities() const { return impl_->robot_.qd; }

const tactile::TactileCellConfig& HardwareCell::config() const { return impl_->cell_config_; }
const tactile::Ur10Kinematics& HardwareCell::kinematics() const { return impl_->kinematics_; }
tactile::JointVector HardwareCell::ArmJointPositions() const { return impl_->robot_.q; }
void HardwareCell::SetArmJointTargets(const tactile::JointVector& q) {
  impl_->SetArmJointTargets(q);
}
Eigen::Isometry3d HardwareCell::PalmPose() const { return impl_->PalmPose(); }
void HardwareCell::SetFingerTarget(Finger finger, double proximal_angle, double max_force_n) {
  impl_->SetFingerTarget(finger, proximal_angle, max_force_n);
}
void HardwareCell::SetExploratoryMode(bool exploratory) { impl_->SetExploratoryMode(exploratory); }
double HardwareCell::FingerAngle(Finger finger) const { return impl_->FingerAngle(finger); }
double HardwareCell::FingerAngleResolution() const {
  return config().gripper.proximal_upper / static_cast<double>(tactile::kPinchFullTravelCount);
}
double HardwareCell::PinchAngleForGap(Finger finger, double half_gap) const {
  return impl_->gripper_kinematics_.PinchAngleForGap(finger, half_gap);
}
Eigen::Isometry3d HardwareCell::SensorFrame(Finger finger) const {
  return impl_->SensorFrame(finger);
}
Eigen::Vector3d HardwareCell::DomeForceWorld(Finger finger) const {
  // The reading is the force the dome exerts on what it touches (pressing: +z); the world force
  // is the one on the dome, its negative (tactile_cell.h).
  return -(SensorFrame(finger).linear() * impl_->readings_[Index(finger)]);
}
Eigen::Vector3d HardwareCell::DomeForceSensor(Finger finger) const {
  return impl_->readings_[Index(finger)];
}
Eigen::Vector3d HardwareCell::DomeForceSensorPeak(Finger finger) const {
  return impl_->peaks_[Index(finger)];
}
std::uint64_t HardwareCell::sensor_cycle() const { return impl_->sensor_cycle_; }
const std::vector<tactile::OptoForceSample>& HardwareCell::LastCycleSamples(Finger finger) const {
  return impl_->cycle_samples_[Index(finger)];
}
void HardwareCell::Step() { impl_->Step(); }
double HardwareCell::time_s() const { return impl_->robot_.timestamp - impl_->t0_; }

}  // namespace liftgym::bridge::cell
