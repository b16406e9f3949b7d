#pragma once

// Test helpers for the digital twin: a twin on loopback at 4x real time, and an arm driver that
// speaks the control script's register contract through the real RtdeClient, sending an input
// package every couple of milliseconds from its own thread (as the bridge's keepalive does), so
// that the robot-side watchdog only trips when a test stops it on purpose.

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "support/poll.h"
#include "liftgym/bridge/rtde/rtde_client.h"
#include "liftgym/bridge/twin/digital_twin.h"
#include "liftgym/bridge/ur_control_registers.h"
#include "tactile/primitives.h"
#include "tactile/ur10_kinematics.h"

namespace liftgym::bridge::twin::testing {

using namespace std::chrono_literals;

/// Safety net for waits; never a statement about speed.
inline constexpr auto kSafetyNet = std::chrono::milliseconds(20000);

inline bool WaitUntil(const std::function<bool()>& pred,
                      std::chrono::milliseconds timeout = kSafetyNet) {
  return liftgym::testing::PollUntil(pred, timeout);
}

/// object01 at a fixed pose (centre (0.75, 0), axis along world x), seed 1, 2x real time.
inline DigitalTwinOptions TestOptions() {
  DigitalTwinOptions o;
  o.object = "object01";
  o.object_pose = ObjectPlacement{0.75, 0.0, 0.0};
  o.seed = 1;
  o.time_scale = 2.0;  // the robot-side watchdog then allows 50 ms of wall time: safe on a loaded machine
  return o;
}

inline const std::vector<std::string>& OutputNames() {
  static const std::vector<std::string> names = {"timestamp",
                                                 "target_q",
                                                 "target_qd",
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

inline std::vector<std::string> InputNames() {
  std::vector<std::string> names = {"input_int_register_0", "input_int_register_1"};
  for (int i = 0; i < 6; ++i) names.push_back("input_double_register_" + std::to_string(i));
  return names;
}

using Joints = std::array<double, 6>;

/// The bridge's side of the control script, reduced to what the tests need.
class ArmDriver {
 public:
  ArmDriver(std::uint16_t port, double frequency_hz = rtde::kCb3FrequencyHz) {
    rtde::RtdeClientOptions o;
    o.port = port;
    o.frequency_hz = frequency_hz;
    o.output_names = OutputNames();
    o.input_names = InputNames();
    client_ = std::make_unique<rtde::RtdeClient>(o);
    client_->Connect();
    // The first state gives the pose to hold.
    target_ = State().Get<rtde::Vector6d>("actual_q");
    sender_ = std::thread([this] { SendLoop(); });
  }
  ~ArmDriver() {
    stop_ = true;
    sender_.join();
    client_->Disconnect();
  }

  rtde::RtdeClient& client() { return *client_; }

  /// The next state package (newer than any seen before).
  rtde::RtdeState State() {
    const rtde::RtdeState s = client_->WaitForState(last_counter_, 5000ms);
    last_counter_ = s.counter;
    return s;
  }

  void Servo(const Joints& q) {
    std::lock_guard lock(mu_);
    target_ = q;
    mode_ = ur::ControlMode::kServoJoints;
  }
  void Hold() {
    std::lock_guard lock(mu_);
    mode_ = ur::ControlMode::kHold;
  }
  /// Stops / resumes the keepalive (the bridge dying, or coming back).
  void SetSending(bool sending) { sending_ = sending; }

  /// Waits for a state satisfying pred; returns it (fails the caller's expectation if none).
  bool WaitForState(const std::function<bool(const rtde::RtdeState&)>& pred,
                    rtde::RtdeState* out = nullptr,
                    std::chrono::milliseconds timeout = kSafetyNet) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      const rtde::RtdeState s = State();
      if (pred(s)) {
        if (out) *out = s;
        return true;
      }
    }
    return false;
  }

  /// Servos to q and waits until actual_q is within tol of it.
  bool MoveTo(const Joints& q, double tol = 2e-3) {
    Servo(q);
    return WaitForState([&](const rtde::RtdeState& s) {
      const auto& a = s.Get<rtde::Vector6d>("actual_q");
      for (std::size_t i = 0; i < 6; ++i) {
        if (std::abs(a[i] - q[i]) > tol) return false;
      }
      return true;
    });
  }

  /// Moves the palm along a straight line to `target` at `speed` (m/s), solving IK for every
  /// state package on the way, as the bridge's motion primitives do.
  bool MovePalmLinear(const Eigen::Isometry3d& target, double speed) {
    const tactile::Ur10Kinematics kin;
    rtde::RtdeState s = State();
    tactile::JointVector q;
    const auto a = s.Get<rtde::Vector6d>("target_q");
    for (int i = 0; i < 6; ++i) q[i] = a[static_cast<std::size_t>(i)];
    const Eigen::Isometry3d start = kin.FlangePose(q);
    const double distance = (target.translation() - start.translation()).norm();
    const double t0 = s.Get<double>("timestamp");
    const Eigen::Quaterniond r0(start.linear()), r1(target.linear());
    for (;;) {
      const double t = s.Get<double>("timestamp") - t0;
      const double f = distance > 0 ? std::min(1.0, t * speed / distance) : 1.0;
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.translation() = start.translation() + f * (target.translation() - start.translation());
      pose.linear() = r0.slerp(f, r1).toRotationMatrix();
      const auto ik = kin.SolveIkClosestToSeed(pose, q);
      if (!ik.ok()) return false;
      q = *ik.q;
      Servo(Joints{q[0], q[1], q[2], q[3], q[4], q[5]});
      if (f >= 1.0) break;
      s = State();
    }
    return MoveTo(Joints{q[0], q[1], q[2], q[3], q[4], q[5]});
  }

  std::int32_t sequence() const { return sequence_; }

 private:
  void SendLoop() {
    while (!stop_) {
      if (sending_) {
        std::map<std::string, rtde::RtdeValue> in;
        {
          std::lock_guard lock(mu_);
          in["input_int_register_0"] = ++sequence_;
          in["input_int_register_1"] = static_cast<std::int32_t>(mode_);
          for (std::size_t i = 0; i < 6; ++i) {
            in["input_double_register_" + std::to_string(i)] = target_[i];
          }
        }
        try {
          client_->SendInputs(in);
        } catch (const Error&) {
          // A test that drops the connection sees it through the client.
        }
      }
      std::this_thread::sleep_for(2ms);
    }
  }

  std::unique_ptr<rtde::RtdeClient> client_;
  std::uint64_t last_counter_ = 0;
  std::mutex mu_;
  Joints target_{};
  ur::ControlMode mode_ = ur::ControlMode::kHold;
  std::atomic<std::int32_t> sequence_{0};
  std::atomic<bool> sending_{true};
  std::atomic<bool> stop_{false};
  std::thread sender_;
};

/// Palm height for a pinch at grasp_height (world z of the fingertip contacts) on an object of
/// half width `half_width`, fingers closed to touch it: the cell's geometry
/// (tactile::GripperGeometry; same closed form as tactile::Primitives::PalmHeightForGrasp).
inline double PalmHeightForGrasp(double grasp_height, double half_width) {
  const tactile::GripperGeometry g;
  const double reach = g.finger_base_x - half_width - g.link_half_thickness - g.dome_radius;
  const double theta = std::asin(reach / g.proximal_length);
  return grasp_height + g.finger_base_z + g.proximal_length * std::cos(theta) + g.distal_length -
         g.dome_radius;
}

}  // namespace liftgym::bridge::twin::testing
