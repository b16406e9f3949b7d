// OptoForce OMD-20-SE-40N 3D fingertip force sensor behind its DAQ: sample clock, low-pass
// filter, per-episode offset, white noise, count quantisation, range saturation and the DAQ's
// zeroing (bias) command. Plus the frame helpers that turn a simulated contact force into what
// the sensor reads and split a reading the way the paper does.
//
// Include as "tactile/optoforce_sensor.h" with <project>/env on the include path.
// Depends on Eigen 3 and liftgym::Rng; independent of Bullet.
//
// Sign convention (all forces in newtons):
//  * Sensor frame (the paper's SCF): origin at the vertex of the dome, +z along the dome's
//    outward normal at the vertex, i.e. pointing from the fingertip towards whatever it touches.
//    x and y span the tangent plane; they are fixed to the sensor body (the OptoForce housing
//    marks them), any right-handed choice works as long as world_R_sensor describes it.
//  * The input force, and every reading, is the force THE FINGERTIP APPLIES TO THE OBJECT,
//    expressed in the sensor frame: the negative of the contact force the object applies to the
//    dome. With this choice
//      - a fingertip pressing on an object reads a positive z ("normal force = grasping force,
//        positive", paper Sec. II), and
//      - a fingertip that carries part of an object's weight reads a tangential component along
//        world +Z, so the paper's lifting force is positive while the finger supports the object
//        (the statics in paper-results.md, f_A = m g / 2 > 0, hold with this sign).
//    SensorForceFromForceOnDome() converts a contact force on the dome (e.g. the impulse Bullet
//    applies to the fingertip body, divided by the time step) into this convention.
//
// What is published and what is chosen (figures from /work/shared/reference/hardware.md):
//  * published: 40 N nominal range; DAQ rates 1000 / 333 / 100 / 30 / 10 Hz; filter settings
//    none / 500 / 150 / 50 / 15 / 5 / 1.5 Hz; the 0x0042 bias (zeroing) command.
//  * unverified: 40 N = 16037 counts (~2.494 mN per count), from one third-party decoder; the
//    Ethernet DAQ command coding (speed data = 1000 / rate, filter data = index in the list
//    above) is documented for the 6-axis DAQ and assumed for the 3D one.
//  * chosen, not published: the filter type (first-order low-pass, see OptoForceSensor), the
//    noise level, the per-episode offset spread, the default filter setting, and the sample
//    periods of the 333 Hz and 30 Hz settings (3 ms and 33 ms, i.e. 1000 / data Hz with integer
//    data, as the Ethernet DAQ's speed command defines the rate).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "liftgym/env/rng.h"

namespace liftgym::tactile {

/// Output rates the DAQ offers (Hz).
inline constexpr std::array<int, 5> kOptoForceSampleRatesHz{1000, 333, 100, 30, 10};
/// Filter settings the DAQ offers (Hz); 0 stands for "no filter".
inline constexpr std::array<double, 7> kOptoForceFilterCutoffsHz{0.0,  500.0, 150.0, 50.0,
                                                                 15.0, 5.0,   1.5};
/// Nominal range of the OMD-20-SE-40N (N), published.
inline constexpr double kOptoForceNominalRangeN = 40.0;
/// Counts at the nominal range. UNVERIFIED: one third-party decoder lists 40 N at 16037 counts.
inline constexpr int kOptoForceCountsAtNominalRange = 16037;

/// Sample period in whole milliseconds for a DAQ rate (1, 3, 10, 33, 100), which is also the
/// data word of the Ethernet DAQ's 0x0082 speed command (rate = 1000 / data Hz). Throws
/// kInvalidArgument for any other rate.
int OptoForceSamplePeriodMs(int sample_rate_hz);
/// Position of a filter setting in kOptoForceFilterCutoffsHz (0 = none ... 6 = 1.5 Hz), the data
/// word of the 0x0081 filter command as documented for the 6-axis DAQ (unverified for the 3D
/// DAQ). Throws kInvalidArgument for any other cutoff.
int OptoForceFilterIndex(double filter_cutoff_hz);

/// Sensor and DAQ settings. Validated by the OptoForceSensor constructor.
struct OptoForceConfig {
  /// DAQ output rate (Hz); one of kOptoForceSampleRatesHz.
  int sample_rate_hz = 1000;
  /// DAQ low-pass filter cutoff (Hz); one of kOptoForceFilterCutoffsHz, 0 = no filter.
  /// 15 Hz is a chosen default (time constant 10.6 ms: quiet, yet fast against a 0.6 s lift).
  double filter_cutoff_hz = 15.0;
  /// Saturation limit per axis (N): a reading clips at +-range and is flagged. Published
  /// nominal figure: 40 N. (The data sheet may rate the tangential axes lower; hardware.md
  /// gives one figure, so one figure is used for all three axes.)
  double range_n = kOptoForceNominalRangeN;
  /// Size of one count (N). Default 40 N / 16037 counts (unverified, see above).
  double newtons_per_count = kOptoForceNominalRangeN / kOptoForceCountsAtNominalRange;
  /// Standard deviation of the white noise on each axis of each delivered sample (N), before
  /// quantisation. Chosen: 5 mN, about two counts.
  double noise_std_n = 0.005;
  /// Standard deviation of the per-episode offset drawn on each axis at Reset (N): the unloaded
  /// sensor does not read zero until it is zeroed. Chosen: 0.1 N.
  double bias_std_n = 0.1;
  /// Samples kept for TakeSamples(); older ones are dropped (counted in dropped_samples()),
  /// as a DAQ that is not read loses packets. The sample counter shows the gap.
  std::size_t max_buffered_samples = 10000;
};

/// One DAQ sample.
struct OptoForceSample {
  /// Simulation time of the sample instant (s): start time + k * period exactly.
  double time = 0.0;
  /// Samples since Reset, the first being 1 (the DAQ's sample counter).
  std::uint64_t counter = 0;
  /// Reading (N) in the sensor frame, force applied by the fingertip to the object (see the
  /// file comment); always counts * newtons_per_count.
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  /// Reading in counts, after zeroing.
  std::array<std::int32_t, 3> counts{0, 0, 0};
  /// True if any axis clipped at the range limit (before zeroing).
  bool saturated = false;
};

/// Simulated sensor plus DAQ. Feed the true contact force at every physics step with Update();
/// samples appear only at the DAQ's sample instants.
///
/// Signal chain, per axis:
///   true force + episode offset -> low-pass filter (continuous time, see below)
///   -> at each sample instant: + white noise -> round to counts -> clip at +-range (flag)
///   -> minus the zeroing offset (counts) -> reading.
///
/// Filter: a first-order low-pass y' = (u - y) / tau with tau = 1 / (2 pi f_c), f_c the DAQ
/// setting, so the -3 dB point is exactly the setting and a step settles without overshoot.
/// The maker does not publish the filter's order or type; first order is the least-assuming
/// choice with the setting as its corner, and a force sensor's reading should not ring. It is
/// integrated exactly for an input held constant over each physics step (zero-order hold), so
/// the response does not depend on the physics step size and is evaluated exactly at sample
/// instants that fall inside a step. "No filter" passes the held input straight through.
///
/// Timing: Update(t, f) means f acted over the physics step that ended at t (as a contact force
/// computed from the step's impulse does). Samples fall at start + k * period (k = 1, 2, ...),
/// where period is a whole number of milliseconds; an instant within 1 ns after t still counts
/// as reached, so accumulated floating-point step times do not shift samples by a step.
///
/// Randomness: Reset(rng) draws the episode's offset (three normals) and one 64-bit seed for the
/// sensor's own noise stream from the env's Rng, so the env's generator advances by the same
/// amount whatever the episode length; the same seed gives the same samples.
class OptoForceSensor {
 public:
  /// Throws kInvalidArgument for a rate or filter setting the DAQ does not offer, a
  /// non-positive range or count size, a negative noise or offset spread, a range of more than
  /// 2^30 counts, or a zero buffer size. Starts as after Reset with a zero offset and noise seed 0.
  explicit OptoForceSensor(const OptoForceConfig& config = {});

  const OptoForceConfig& config() const { return config_; }

  /// Starts an episode at start_time: draws a new offset and noise seed from rng, sets the
  /// filter to its unloaded steady state, clears zeroing, buffered samples and the counter.
  void Reset(Rng& rng, double start_time = 0.0);

  /// Advances to sim time `time` with `force_sensor_frame` (N, convention in the file comment)
  /// acting since the previous update, producing the samples whose instants were passed.
  /// Throws kInvalidArgument if time goes backwards or the force is not finite.
  void Update(double time, const Eigen::Vector3d& force_sensor_frame);

  /// All samples produced since the last call (oldest first), and forgets them.
  std::vector<OptoForceSample> TakeSamples();
  /// The most recent sample, whether or not it was taken; empty before the first sample.
  const std::optional<OptoForceSample>& LatestSample() const { return latest_; }

  /// The DAQ's bias command (0x0042): the reading of the most recent sample becomes the zero,
  /// so later samples under the same load read zero (plus noise). Before the first sample of
  /// an episode the zero is taken from the noise-free sensor state at the current time.
  /// Samples already produced are not changed.
  void Zero();
  /// Removes the zeroing offset: readings include the sensor's offset again.
  void ClearZero();
  /// Current zeroing offset (counts).
  const std::array<std::int32_t, 3>& zero_offset_counts() const { return zero_counts_; }

  /// Changes the DAQ rate from the current time on (as the 0x0082 speed command): the next
  /// sample falls one new period after the current time; the counter continues.
  void SetSampleRate(int sample_rate_hz);
  /// Changes the filter setting (as the 0x0081 command); the filter state carries over.
  void SetFilterCutoff(double filter_cutoff_hz);

  /// The episode's offset (N), as drawn by Reset.
  const Eigen::Vector3d& bias() const { return bias_; }
  /// Time of the last Update (or the start time).
  double time() const { return time_; }
  /// Filter output (N) at time(): true force + offset, filtered, before noise and quantisation.
  const Eigen::Vector3d& filtered_force() const { return filtered_; }
  /// Samples produced since Reset, including dropped ones.
  std::uint64_t sample_count() const { return counter_; }
  /// Samples dropped because the buffer was full.
  std::uint64_t dropped_samples() const { return dropped_; }
  /// Time constant of the filter (s); 0 with no filter.
  double filter_time_constant() const { return tau_; }
  /// Sample period (s).
  double sample_period() const { return period_; }
  /// Saturation limit in counts (range_n / newtons_per_count, rounded).
  std::int32_t full_scale_counts() const { return full_scale_counts_; }

 private:
  void AdvanceFilter(double dt, const Eigen::Vector3d& input);
  void EmitSample(double sample_time);
  std::array<std::int32_t, 3> QuantiseAndClip(const Eigen::Vector3d& value, bool* saturated) const;

  OptoForceConfig config_;
  double tau_ = 0.0;
  double period_ = 0.0;
  std::int32_t full_scale_counts_ = 0;

  Rng noise_rng_;
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d filtered_ = Eigen::Vector3d::Zero();
  double time_ = 0.0;
  // Sample instants are grid_origin_ + k * period_ for k = grid_index_ + 1, ...; the grid
  // restarts at the current time when the rate changes.
  double grid_origin_ = 0.0;
  std::uint64_t grid_index_ = 0;
  std::uint64_t counter_ = 0;
  std::uint64_t dropped_ = 0;
  std::array<std::int32_t, 3> zero_counts_{0, 0, 0};
  std::array<std::int32_t, 3> latest_raw_counts_{0, 0, 0};
  std::deque<OptoForceSample> pending_;
  std::optional<OptoForceSample> latest_;
};

/// Contact force decomposed as in the paper (Sec. II).
struct ContactForceDecomposition {
  /// Normal (grasping) force f^n: the sensor-frame z component (N), positive when pressing.
  double normal = 0.0;
  /// Lifting force f^l: the component of the tangential part along world +Z (N).
  double lifting = 0.0;
  /// Tangential part in the sensor frame (z = 0).
  Eigen::Vector3d tangential_sensor = Eigen::Vector3d::Zero();
  /// Tangential part in the world frame.
  Eigen::Vector3d tangential_world = Eigen::Vector3d::Zero();
};

/// Expresses a world-frame vector in the sensor frame: world_R_sensor^T * v. world_R_sensor has
/// the sensor axes as columns (world coordinates). Throws kInvalidArgument if it is not a
/// rotation (orthonormal within 1e-6, determinant +1).
Eigen::Vector3d RotateWorldToSensor(const Eigen::Matrix3d& world_R_sensor,
                                    const Eigen::Vector3d& v_world);
/// Same with the orientation as a quaternion (normalised here; throws for a zero quaternion).
Eigen::Vector3d RotateWorldToSensor(const Eigen::Quaterniond& world_q_sensor,
                                    const Eigen::Vector3d& v_world);

/// Sensor input from the force the fingertip applies to the object, given in world coordinates
/// (a plain rotation: that is already the sensor's sign convention).
Eigen::Vector3d SensorForceFromForceOnObject(const Eigen::Matrix3d& world_R_sensor,
                                             const Eigen::Vector3d& force_on_object_world);
/// Sensor input from the force the object applies to the dome, in world coordinates (e.g. the
/// contact impulse on the fingertip body over the step): negated, then rotated.
Eigen::Vector3d SensorForceFromForceOnDome(const Eigen::Matrix3d& world_R_sensor,
                                           const Eigen::Vector3d& force_on_dome_world);

/// Splits a sensor-frame force into the paper's normal and lifting forces.
ContactForceDecomposition DecomposeContactForce(const Eigen::Vector3d& force_sensor_frame,
                                                const Eigen::Matrix3d& world_R_sensor);
ContactForceDecomposition DecomposeContactForce(const Eigen::Vector3d& force_sensor_frame,
                                                const Eigen::Quaterniond& world_q_sensor);

}  // namespace liftgym::tactile
