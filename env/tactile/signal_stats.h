// Estimators from the tactile centre-of-mass paper
// (/work/shared/papers/tactile-com-exploration.md), shared by the simulation tests and the agents:
//  * Pearson cross-correlation rho of two lifting-force sequences (Eq. 1: rho_BC =
//    cov(f_B, f_C) / (sigma_B sigma_C)), the torque condition of Sec. III-B-2 (rho >= 0.9);
//  * a linear slip detector from the rate of change of the tangential force on one contact
//    (Sec. III-B-1: "detect linear slip from the rate of change of tangential force");
//  * moving-average and derivative helpers they are built from.
//
// Include as "tactile/signal_stats.h" with <project>/env on the include path. Standard library
// only. Invalid input throws liftgym::Error with kInvalidArgument.
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace liftgym::tactile {

/// Pearson correlation coefficient of two equal-length sequences (Eq. 1), in [-1, 1].
///
/// Zero variance: if either sequence has all elements exactly equal, rho is undefined; this
/// function then returns 0. Reason: the paper's test is rho >= delta (0.9), and a contact whose
/// lifting force never changes gives no evidence that the two contacts load together, so the
/// test must fail rather than pass by accident; 0 ("no linear relation shown") does that and
/// keeps the value usable as an agent observation. Use PearsonCorrelationIfDefined to tell the
/// case apart.
///
/// Throws kInvalidArgument if the lengths differ, fewer than 2 elements are given, or a value
/// is not finite.
double PearsonCorrelation(std::span<const double> x, std::span<const double> y);

/// As PearsonCorrelation, but empty when either sequence has zero variance.
std::optional<double> PearsonCorrelationIfDefined(std::span<const double> x,
                                                  std::span<const double> y);

/// Trailing moving average over the last `window` samples: out[i] is the mean of
/// x[max(0, i - window + 1) .. i] (shorter windows at the start). Throws for window 0.
std::vector<double> TrailingMovingAverage(std::span<const double> x, std::size_t window);

/// Time derivative of samples x(t) at each sample: the three-point formula for uneven spacing
/// inside (exact for quadratics), one-sided differences at both ends (exact for straight lines).
/// Throws kInvalidArgument unless t and x have equal length >= 2, t strictly increases and all
/// values are finite.
std::vector<double> FiniteDifferenceDerivative(std::span<const double> t,
                                               std::span<const double> x);

/// Streaming moving average over the last `window` samples.
class MovingAverage {
 public:
  /// Throws kInvalidArgument for window 0.
  explicit MovingAverage(std::size_t window);

  /// Adds a sample and returns the mean of the samples now in the window.
  double Add(double x);
  /// Mean of the samples in the window (0 when empty).
  double value() const;
  std::size_t window() const { return window_; }
  std::size_t count() const { return samples_.size(); }
  bool full() const { return samples_.size() == window_; }
  void Reset();

 private:
  std::size_t window_;
  std::deque<double> samples_;
  double sum_ = 0.0;
  std::size_t adds_since_resum_ = 0;
};

/// Streaming least-squares slope of x(t) over a trailing time window: the slope of the straight
/// line fitted to the samples with t >= t_latest - window (at least the latest two are kept).
/// Irregular sample times are fine. Exact for straight-line data; with white noise of std
/// sigma on n evenly spaced samples over a window W, the slope's std is about
/// sigma * sqrt(12 / n) / W.
class WindowedSlope {
 public:
  /// Throws kInvalidArgument unless window_s > 0.
  explicit WindowedSlope(double window_s);

  /// Adds a sample. Throws kInvalidArgument if time does not increase or a value is not finite.
  void Add(double time, double x);
  /// Fitted slope (x units per second); empty before two samples.
  std::optional<double> slope() const;
  /// Fitted value at the latest time; empty before the first sample.
  std::optional<double> value() const;
  /// Time from the first sample since Reset to the latest (s).
  double span_since_reset() const;
  double window() const { return window_; }
  void Reset();

 private:
  double window_;
  std::deque<std::pair<double, double>> samples_;
  std::optional<double> first_time_;
};

/// Parameters of the linear slip rule. The paper names the signal (rate of change of the
/// tangential force on each contact) but gives no numbers; every default here is chosen.
struct LinearSlipConfig {
  /// Length of the least-squares window that estimates the rate (s). 50 ms keeps the rate's
  /// noise near 0.05 N/s at 1 kHz with the sensor's default 5 mN noise (see WindowedSlope),
  /// twenty times below the threshold, while still reacting within a few tens of milliseconds.
  double slope_window_s = 0.05;
  /// Slip when the tangential force falls faster than this (N/s): rate < -threshold. A lift
  /// loads each finger at a few N/s and holds it constant; a slipping contact sheds its load.
  double drop_rate_threshold_n_per_s = 1.0;
  /// ... or faster than this fraction of the force per second, when that is larger (1/s): a
  /// contact carrying more load rings more at lift-off, while a slip sheds its load quickly.
  /// 0 keeps the absolute threshold alone.
  double relative_drop_rate_per_s = 0.0;
  /// The falling-rate condition must hold this long before slip is reported (s); 0 = at once.
  double min_duration_s = 0.02;
  /// The contact must press at least this hard (N); below it there is no grasp to slip from
  /// (a lost contact is a different event, reported by the caller's contact test).
  double min_normal_force_n = 0.1;
};

/// Linear slip detector for one contact.
///
/// Rule: feed the contact's tangential force along the lift direction (the paper's lifting
/// force f^l; or the tangential magnitude) and normal force at every sensor sample while the
/// lift is commanded. Slip is reported at a sample when, for at least min_duration_s up to and
/// including it,
///   (a) the estimate window is full (at least slope_window_s of samples since Reset),
///   (b) the least-squares rate of the tangential force over the last slope_window_s is below
///       -drop_rate_threshold_n_per_s, and
///   (c) the normal force is at least min_normal_force_n.
/// Once reported, slip stays latched (slip_detected()) until Reset, which the caller does
/// before each lift attempt; slipping() says whether the rule holds at the latest sample.
class LinearSlipDetector {
 public:
  /// Throws kInvalidArgument for a non-positive window or threshold, or negative duration or
  /// normal-force gate.
  explicit LinearSlipDetector(const LinearSlipConfig& config = {});

  const LinearSlipConfig& config() const { return config_; }

  /// Adds one sample; returns slipping(). Throws kInvalidArgument if time does not increase or
  /// a value is not finite.
  bool Update(double time, double tangential_force, double normal_force);

  /// The rule holds at the latest sample.
  bool slipping() const { return slipping_; }
  /// Slip was reported at some sample since Reset.
  bool slip_detected() const { return first_slip_time_.has_value(); }
  /// Time of the first sample at which slip was reported.
  std::optional<double> first_slip_time() const { return first_slip_time_; }
  /// Latest rate estimate (N/s); empty before two samples.
  std::optional<double> tangential_rate() const { return slope_.slope(); }

  void Reset();

 private:
  LinearSlipConfig config_;
  WindowedSlope slope_;
  std::optional<double> condition_since_;
  bool slipping_ = false;
  std::optional<double> first_slip_time_;
};

}  // namespace liftgym::tactile
