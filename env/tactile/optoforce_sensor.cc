#include "tactile/optoforce_sensor.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "liftgym/env/errors.h"

namespace liftgym::tactile {
namespace {

// Slack when comparing a sample instant with the update time: physics time accumulated step by
// step lands a few ulps either side of the exact instant.
constexpr double kTimeEpsilon = 1e-9;

// Largest full scale accepted, so that counts minus a zeroing offset stay inside int32.
constexpr double kMaxFullScaleCounts = 1073741824.0;  // 2^30

void ValidateRate(int sample_rate_hz) { (void)OptoForceSamplePeriodMs(sample_rate_hz); }
void ValidateFilter(double cutoff_hz) { (void)OptoForceFilterIndex(cutoff_hz); }

double TimeConstant(double cutoff_hz) {
  return cutoff_hz == 0.0 ? 0.0 : 1.0 / (2.0 * std::numbers::pi * cutoff_hz);
}

void ValidateConfig(const OptoForceConfig& c) {
  ValidateRate(c.sample_rate_hz);
  ValidateFilter(c.filter_cutoff_hz);
  if (!(std::isfinite(c.range_n) && c.range_n > 0.0)) {
    Fail(ErrorCode::kInvalidArgument,
         "OptoForceConfig.range_n must be positive, got " + std::to_string(c.range_n));
  }
  if (!(std::isfinite(c.newtons_per_count) && c.newtons_per_count > 0.0)) {
    Fail(ErrorCode::kInvalidArgument, "OptoForceConfig.newtons_per_count must be positive, got " +
                                          std::to_string(c.newtons_per_count));
  }
  if (c.range_n / c.newtons_per_count > kMaxFullScaleCounts) {
    Fail(ErrorCode::kInvalidArgument,
         "OptoForceConfig: range_n / newtons_per_count exceeds 2^30 counts");
  }
  if (!(std::isfinite(c.noise_std_n) && c.noise_std_n >= 0.0)) {
    Fail(ErrorCode::kInvalidArgument,
         "OptoForceConfig.noise_std_n must be >= 0, got " + std::to_string(c.noise_std_n));
  }
  if (!(std::isfinite(c.bias_std_n) && c.bias_std_n >= 0.0)) {
    Fail(ErrorCode::kInvalidArgument,
         "OptoForceConfig.bias_std_n must be >= 0, got " + std::to_string(c.bias_std_n));
  }
  if (c.max_buffered_samples == 0) {
    Fail(ErrorCode::kInvalidArgument, "OptoForceConfig.max_buffered_samples must be positive");
  }
}

void CheckRotation(const Eigen::Matrix3d& r) {
  if (!r.allFinite() || (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      std::abs(r.determinant() - 1.0) > 1e-6) {
    Fail(ErrorCode::kInvalidArgument, "world_R_sensor is not a rotation matrix");
  }
}

Eigen::Matrix3d ToRotation(const Eigen::Quaterniond& q) {
  const double norm = q.norm();
  if (!std::isfinite(norm) || norm < 1e-12) {
    Fail(ErrorCode::kInvalidArgument, "world_q_sensor must be a non-zero finite quaternion");
  }
  return q.normalized().toRotationMatrix();
}

}  // namespace

int OptoForceSamplePeriodMs(int sample_rate_hz) {
  switch (sample_rate_hz) {
    case 1000:
      return 1;
    case 333:
      return 3;
    case 100:
      return 10;
    case 30:
      return 33;
    case 10:
      return 100;
    default:
      Fail(ErrorCode::kInvalidArgument,
           "OptoForce sample rate must be 1000, 333, 100, 30 or 10 Hz, got " +
               std::to_string(sample_rate_hz));
  }
}

int OptoForceFilterIndex(double filter_cutoff_hz) {
  for (std::size_t i = 0; i < kOptoForceFilterCutoffsHz.size(); ++i) {
    if (filter_cutoff_hz == kOptoForceFilterCutoffsHz[i]) return static_cast<int>(i);
  }
  Fail(ErrorCode::kInvalidArgument,
       "OptoForce filter must be 0 (none), 500, 150, 50, 15, 5 or 1.5 Hz, got " +
           std::to_string(filter_cutoff_hz));
}

OptoForceSensor::OptoForceSensor(const OptoForceConfig& config) : config_(config) {
  ValidateConfig(config_);
  tau_ = TimeConstant(config_.filter_cutoff_hz);
  period_ = OptoForceSamplePeriodMs(config_.sample_rate_hz) / 1000.0;
  full_scale_counts_ =
      static_cast<std::int32_t>(std::llround(config_.range_n / config_.newtons_per_count));
  // Initial state: as a Reset with zero offset and noise stream 0, without touching any Rng.
  noise_rng_.Seed(0);
}

void OptoForceSensor::Reset(Rng& rng, double start_time) {
  if (!std::isfinite(start_time)) {
    Fail(ErrorCode::kInvalidArgument, "OptoForceSensor::Reset: start_time must be finite");
  }
  for (int i = 0; i < 3; ++i) bias_(i) = rng.Normal(0.0, config_.bias_std_n);
  noise_rng_.Seed(rng.NextU64());
  filtered_ = bias_;  // unloaded steady state
  time_ = start_time;
  grid_origin_ = start_time;
  grid_index_ = 0;
  counter_ = 0;
  dropped_ = 0;
  zero_counts_ = {0, 0, 0};
  latest_raw_counts_ = {0, 0, 0};
  pending_.clear();
  latest_.reset();
}

void OptoForceSensor::AdvanceFilter(double dt, const Eigen::Vector3d& input) {
  if (tau_ == 0.0) {
    filtered_ = input;
    return;
  }
  // Exact solution of tau y' = u - y over dt with u held constant.
  const double decay = std::exp(-dt / tau_);
  filtered_ = input + (filtered_ - input) * decay;
}

std::array<std::int32_t, 3> OptoForceSensor::QuantiseAndClip(const Eigen::Vector3d& value,
                                                             bool* saturated) const {
  std::array<std::int32_t, 3> counts{};
  const double full_scale = full_scale_counts_;
  for (int i = 0; i < 3; ++i) {
    double c = std::round(value(i) / config_.newtons_per_count);
    if (c > full_scale) {
      c = full_scale;
      *saturated = true;
    } else if (c < -full_scale) {
      c = -full_scale;
      *saturated = true;
    }
    counts[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(c);
  }
  return counts;
}

void OptoForceSensor::EmitSample(double sample_time) {
  Eigen::Vector3d noisy = filtered_;
  // Three draws per sample whatever the noise level, so the stream stays aligned.
  for (int i = 0; i < 3; ++i) noisy(i) += noise_rng_.Normal(0.0, config_.noise_std_n);

  OptoForceSample sample;
  sample.time = sample_time;
  sample.counter = ++counter_;
  latest_raw_counts_ = QuantiseAndClip(noisy, &sample.saturated);
  for (std::size_t i = 0; i < 3; ++i) {
    sample.counts[i] = latest_raw_counts_[i] - zero_counts_[i];
    sample.force(static_cast<Eigen::Index>(i)) = sample.counts[i] * config_.newtons_per_count;
  }

  latest_ = sample;
  if (pending_.size() >= config_.max_buffered_samples) {
    pending_.pop_front();
    ++dropped_;
  }
  pending_.push_back(sample);
}

void OptoForceSensor::Update(double time, const Eigen::Vector3d& force_sensor_frame) {
  if (!std::isfinite(time)) {
    Fail(ErrorCode::kInvalidArgument, "OptoForceSensor::Update: time must be finite");
  }
  if (time < time_ - kTimeEpsilon) {
    Fail(ErrorCode::kInvalidArgument, "OptoForceSensor::Update: time went backwards from " +
                                          std::to_string(time_) + " to " + std::to_string(time));
  }
  if (!force_sensor_frame.allFinite()) {
    Fail(ErrorCode::kInvalidArgument, "OptoForceSensor::Update: force must be finite");
  }
  const Eigen::Vector3d input = force_sensor_frame + bias_;
  for (;;) {
    const double instant = grid_origin_ + static_cast<double>(grid_index_ + 1) * period_;
    if (instant > time + kTimeEpsilon) break;
    AdvanceFilter(std::max(0.0, instant - time_), input);
    time_ = std::max(time_, instant);
    ++grid_index_;
    EmitSample(instant);
  }
  AdvanceFilter(std::max(0.0, time - time_), input);
  time_ = std::max(time_, time);
}

std::vector<OptoForceSample> OptoForceSensor::TakeSamples() {
  std::vector<OptoForceSample> out(pending_.begin(), pending_.end());
  pending_.clear();
  return out;
}

void OptoForceSensor::Zero() {
  if (latest_.has_value()) {
    zero_counts_ = latest_raw_counts_;
  } else {
    bool saturated = false;
    zero_counts_ = QuantiseAndClip(filtered_, &saturated);
  }
}

void OptoForceSensor::ClearZero() { zero_counts_ = {0, 0, 0}; }

void OptoForceSensor::SetSampleRate(int sample_rate_hz) {
  ValidateRate(sample_rate_hz);
  config_.sample_rate_hz = sample_rate_hz;
  period_ = OptoForceSamplePeriodMs(sample_rate_hz) / 1000.0;
  grid_origin_ = time_;
  grid_index_ = 0;
}

void OptoForceSensor::SetFilterCutoff(double filter_cutoff_hz) {
  ValidateFilter(filter_cutoff_hz);
  config_.filter_cutoff_hz = filter_cutoff_hz;
  tau_ = TimeConstant(filter_cutoff_hz);
}

Eigen::Vector3d RotateWorldToSensor(const Eigen::Matrix3d& world_R_sensor,
                                    const Eigen::Vector3d& v_world) {
  CheckRotation(world_R_sensor);
  return world_R_sensor.transpose() * v_world;
}

Eigen::Vector3d RotateWorldToSensor(const Eigen::Quaterniond& world_q_sensor,
                                    const Eigen::Vector3d& v_world) {
  return ToRotation(world_q_sensor).transpose() * v_world;
}

Eigen::Vector3d SensorForceFromForceOnObject(const Eigen::Matrix3d& world_R_sensor,
                                             const Eigen::Vector3d& force_on_object_world) {
  return RotateWorldToSensor(world_R_sensor, force_on_object_world);
}

Eigen::Vector3d SensorForceFromForceOnDome(const Eigen::Matrix3d& world_R_sensor,
                                           const Eigen::Vector3d& force_on_dome_world) {
  // Action and reaction: the fingertip pushes on the object with minus what it receives.
  return RotateWorldToSensor(world_R_sensor, -force_on_dome_world);
}

ContactForceDecomposition DecomposeContactForce(const Eigen::Vector3d& force_sensor_frame,
                                                const Eigen::Matrix3d& world_R_sensor) {
  CheckRotation(world_R_sensor);
  ContactForceDecomposition d;
  d.normal = force_sensor_frame.z();
  d.tangential_sensor = Eigen::Vector3d(force_sensor_frame.x(), force_sensor_frame.y(), 0.0);
  d.tangential_world = world_R_sensor * d.tangential_sensor;
  d.lifting = d.tangential_world.z();
  return d;
}

ContactForceDecomposition DecomposeContactForce(const Eigen::Vector3d& force_sensor_frame,
                                                const Eigen::Quaterniond& world_q_sensor) {
  return DecomposeContactForce(force_sensor_frame, ToRotation(world_q_sensor));
}

}  // namespace liftgym::tactile
