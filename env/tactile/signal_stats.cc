#include "tactile/signal_stats.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "liftgym/env/errors.h"

namespace liftgym::tactile {
namespace {

// Slack for "the window is full": sample times accumulated in floating point.
constexpr double kTimeEpsilon = 1e-9;

void CheckFinite(std::span<const double> x, const char* what) {
  for (double v : x) {
    if (!std::isfinite(v)) {
      Fail(ErrorCode::kInvalidArgument, std::string(what) + ": non-finite value");
    }
  }
}

bool AllEqual(std::span<const double> x) {
  return std::all_of(x.begin(), x.end(), [&](double v) { return v == x.front(); });
}

double Mean(std::span<const double> x) {
  double sum = 0.0;
  for (double v : x) sum += v;
  double mean = sum / static_cast<double>(x.size());
  // Second pass: corrects the rounding of the first, so deviations are centred.
  double correction = 0.0;
  for (double v : x) correction += v - mean;
  return mean + correction / static_cast<double>(x.size());
}

const LinearSlipConfig& Validated(const LinearSlipConfig& config) {
  if (!(std::isfinite(config.slope_window_s) && config.slope_window_s > 0.0)) {
    Fail(ErrorCode::kInvalidArgument, "LinearSlipConfig.slope_window_s must be positive");
  }
  if (!(std::isfinite(config.drop_rate_threshold_n_per_s) &&
        config.drop_rate_threshold_n_per_s > 0.0)) {
    Fail(ErrorCode::kInvalidArgument,
         "LinearSlipConfig.drop_rate_threshold_n_per_s must be positive");
  }
  if (!(std::isfinite(config.min_duration_s) && config.min_duration_s >= 0.0)) {
    Fail(ErrorCode::kInvalidArgument, "LinearSlipConfig.min_duration_s must be >= 0");
  }
  if (!(std::isfinite(config.min_normal_force_n) && config.min_normal_force_n >= 0.0)) {
    Fail(ErrorCode::kInvalidArgument, "LinearSlipConfig.min_normal_force_n must be >= 0");
  }
  return config;
}

}  // namespace

std::optional<double> PearsonCorrelationIfDefined(std::span<const double> x,
                                                  std::span<const double> y) {
  if (x.size() != y.size()) {
    Fail(ErrorCode::kInvalidArgument, "PearsonCorrelation: lengths differ (" +
                                          std::to_string(x.size()) + " and " +
                                          std::to_string(y.size()) + ")");
  }
  if (x.size() < 2) {
    Fail(ErrorCode::kInvalidArgument, "PearsonCorrelation: needs at least 2 samples");
  }
  CheckFinite(x, "PearsonCorrelation");
  CheckFinite(y, "PearsonCorrelation");
  if (AllEqual(x) || AllEqual(y)) return std::nullopt;

  const double mean_x = Mean(x);
  const double mean_y = Mean(y);
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = x[i] - mean_x;
    const double dy = y[i] - mean_y;
    sxx += dx * dx;
    syy += dy * dy;
    sxy += dx * dy;
  }
  if (sxx == 0.0 || syy == 0.0) return std::nullopt;  // underflow of tiny deviations
  // Normalisations (1/n or 1/(n-1)) cancel between covariance and standard deviations.
  const double rho = sxy / (std::sqrt(sxx) * std::sqrt(syy));
  return std::clamp(rho, -1.0, 1.0);
}

double PearsonCorrelation(std::span<const double> x, std::span<const double> y) {
  return PearsonCorrelationIfDefined(x, y).value_or(0.0);
}

std::vector<double> TrailingMovingAverage(std::span<const double> x, std::size_t window) {
  MovingAverage average(window);
  std::vector<double> out;
  out.reserve(x.size());
  for (double v : x) out.push_back(average.Add(v));
  return out;
}

std::vector<double> FiniteDifferenceDerivative(std::span<const double> t,
                                               std::span<const double> x) {
  if (t.size() != x.size() || t.size() < 2) {
    Fail(ErrorCode::kInvalidArgument, "FiniteDifferenceDerivative: t and x need equal length >= 2");
  }
  CheckFinite(t, "FiniteDifferenceDerivative");
  CheckFinite(x, "FiniteDifferenceDerivative");
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) {
      Fail(ErrorCode::kInvalidArgument, "FiniteDifferenceDerivative: t must strictly increase");
    }
  }
  const std::size_t n = t.size();
  std::vector<double> d(n);
  d[0] = (x[1] - x[0]) / (t[1] - t[0]);
  d[n - 1] = (x[n - 1] - x[n - 2]) / (t[n - 1] - t[n - 2]);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h1 = t[i] - t[i - 1];
    const double h2 = t[i + 1] - t[i];
    d[i] = (h1 * h1 * x[i + 1] - h2 * h2 * x[i - 1] + (h2 * h2 - h1 * h1) * x[i]) /
           (h1 * h2 * (h1 + h2));
  }
  return d;
}

MovingAverage::MovingAverage(std::size_t window) : window_(window) {
  if (window == 0) Fail(ErrorCode::kInvalidArgument, "MovingAverage: window must be positive");
}

double MovingAverage::Add(double x) {
  if (!std::isfinite(x)) Fail(ErrorCode::kInvalidArgument, "MovingAverage: non-finite sample");
  samples_.push_back(x);
  sum_ += x;
  if (samples_.size() > window_) {
    sum_ -= samples_.front();
    samples_.pop_front();
  }
  // A running sum drifts by rounding over long streams; re-add the window now and then.
  if (++adds_since_resum_ >= 4 * window_ + 64) {
    sum_ = 0.0;
    for (double v : samples_) sum_ += v;
    adds_since_resum_ = 0;
  }
  return value();
}

double MovingAverage::value() const {
  return samples_.empty() ? 0.0 : sum_ / static_cast<double>(samples_.size());
}

void MovingAverage::Reset() {
  samples_.clear();
  sum_ = 0.0;
  adds_since_resum_ = 0;
}

WindowedSlope::WindowedSlope(double window_s) : window_(window_s) {
  if (!(std::isfinite(window_s) && window_s > 0.0)) {
    Fail(ErrorCode::kInvalidArgument, "WindowedSlope: window must be positive");
  }
}

void WindowedSlope::Add(double time, double x) {
  if (!std::isfinite(time) || !std::isfinite(x)) {
    Fail(ErrorCode::kInvalidArgument, "WindowedSlope: non-finite sample");
  }
  if (!samples_.empty() && !(time > samples_.back().first)) {
    Fail(ErrorCode::kInvalidArgument, "WindowedSlope: time must strictly increase");
  }
  if (!first_time_) first_time_ = time;
  samples_.emplace_back(time, x);
  while (samples_.size() > 2 && samples_.front().first < time - window_ - kTimeEpsilon) {
    samples_.pop_front();
  }
}

std::optional<double> WindowedSlope::slope() const {
  if (samples_.size() < 2) return std::nullopt;
  // Centre on the means so the sums stay well conditioned at large absolute times.
  double mean_t = 0.0, mean_x = 0.0;
  for (const auto& [t, x] : samples_) {
    mean_t += t;
    mean_x += x;
  }
  mean_t /= static_cast<double>(samples_.size());
  mean_x /= static_cast<double>(samples_.size());
  double stt = 0.0, stx = 0.0;
  for (const auto& [t, x] : samples_) {
    stt += (t - mean_t) * (t - mean_t);
    stx += (t - mean_t) * (x - mean_x);
  }
  return stx / stt;  // stt > 0: times strictly increase
}

std::optional<double> WindowedSlope::value() const {
  if (samples_.empty()) return std::nullopt;
  if (samples_.size() < 2) return samples_.back().second;
  double mean_t = 0.0, mean_x = 0.0;
  for (const auto& [t, x] : samples_) {
    mean_t += t;
    mean_x += x;
  }
  mean_t /= static_cast<double>(samples_.size());
  mean_x /= static_cast<double>(samples_.size());
  return mean_x + *slope() * (samples_.back().first - mean_t);
}

double WindowedSlope::span_since_reset() const {
  return first_time_ ? samples_.back().first - *first_time_ : 0.0;
}

void WindowedSlope::Reset() {
  samples_.clear();
  first_time_.reset();
}

LinearSlipDetector::LinearSlipDetector(const LinearSlipConfig& config)
    : config_(Validated(config)), slope_(config_.slope_window_s) {}

bool LinearSlipDetector::Update(double time, double tangential_force, double normal_force) {
  if (!std::isfinite(normal_force)) {
    Fail(ErrorCode::kInvalidArgument, "LinearSlipDetector: non-finite normal force");
  }
  slope_.Add(time, tangential_force);
  const std::optional<double> rate = slope_.slope();
  const bool window_full = slope_.span_since_reset() >= config_.slope_window_s - kTimeEpsilon;
  const double threshold = std::max(config_.drop_rate_threshold_n_per_s,
                                    config_.relative_drop_rate_per_s * std::abs(tangential_force));
  const bool condition = window_full && rate.has_value() && *rate < -threshold &&
                         normal_force >= config_.min_normal_force_n;
  if (!condition) {
    condition_since_.reset();
    slipping_ = false;
    return false;
  }
  if (!condition_since_) condition_since_ = time;
  slipping_ = time - *condition_since_ >= config_.min_duration_s - kTimeEpsilon;
  if (slipping_ && !first_slip_time_) first_slip_time_ = time;
  return slipping_;
}

void LinearSlipDetector::Reset() {
  slope_.Reset();
  condition_since_.reset();
  slipping_ = false;
  first_slip_time_.reset();
}

}  // namespace liftgym::tactile
