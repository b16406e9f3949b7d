// Tests for tactile/signal_stats.h.
//
// Expected values are closed-form: rho of identical, affinely scaled, negated, orthogonal and
// hand-computed sequences; the zero-variance rule; moving averages of 1..10; derivatives of
// straight lines and parabolas; least-squares slopes of ramps; and slip detection times bounded
// by the window and debounce lengths on synthetic lifting-force profiles.

#include "tactile/signal_stats.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "liftgym/env/errors.h"
#include "liftgym/env/rng.h"
#include "tactile/optoforce_sensor.h"

namespace liftgym::tactile {
namespace {

constexpr double kPi = std::numbers::pi;

void ExpectInvalidArgument(const std::function<void()>& call) {
  try {
    call();
    ADD_FAILURE() << "expected liftgym::Error(kInvalidArgument)";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument) << e.what();
  }
}

std::vector<double> NormalSequence(std::uint64_t seed, int n) {
  Rng rng(seed);
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(rng.Normal(0.0, 1.0));
  return x;
}

// ---------------------------------------------------------------------------------------------
// Pearson correlation

TEST(PearsonCorrelationTest, IdenticalScaledNegated) {
  const std::vector<double> x = NormalSequence(1, 500);
  std::vector<double> scaled, negated;
  for (double v : x) {
    scaled.push_back(2.5 * v + 7.0);
    negated.push_back(-0.3 * v + 1.0);
  }
  EXPECT_NEAR(PearsonCorrelation(x, x), 1.0, 1e-12);
  EXPECT_NEAR(PearsonCorrelation(x, scaled), 1.0, 1e-12);
  EXPECT_NEAR(PearsonCorrelation(x, negated), -1.0, 1e-12);
  EXPECT_LE(PearsonCorrelation(x, x), 1.0);  // clamped against rounding
}

TEST(PearsonCorrelationTest, IndependentSequencesAreNearZero) {
  const int n = 20000;
  const std::vector<double> x = NormalSequence(2, n), y = NormalSequence(3, n);
  // Under independence rho has standard deviation 1 / sqrt(n).
  EXPECT_NEAR(PearsonCorrelation(x, y), 0.0, 4.0 / std::sqrt(n));
}

TEST(PearsonCorrelationTest, OrthogonalSinusoidsAndAHandExample) {
  // sin and cos sampled evenly over whole periods: zero mean, zero cross product.
  std::vector<double> s, c;
  for (int i = 0; i < 400; ++i) {
    s.push_back(std::sin(2 * kPi * 4 * i / 400.0));
    c.push_back(std::cos(2 * kPi * 4 * i / 400.0));
  }
  EXPECT_NEAR(PearsonCorrelation(s, c), 0.0, 1e-12);
  // x = 1 2 3, y = 1 3 2: deviations (-1 0 1), (-1 1 0): sxy = 1, sxx = syy = 2 -> 0.5.
  const std::vector<double> x{1, 2, 3}, y{1, 3, 2};
  EXPECT_NEAR(PearsonCorrelation(x, y), 0.5, 1e-15);
}

TEST(PearsonCorrelationTest, PaperStaticsGiveRhoAboveDeltaOnlyWhenBothFingersCarry) {
  // Lift ramp: the load m g grows from 0 to its full value. With the CoM at r from A and B, C at
  // -+d: f_B = m g (1/4 - r / 2d), f_C = m g (1/4 + r / 2d) (paper-results.md). Both follow the
  // ramp in proportion, so rho = 1 while |r| < d/2; a constant offset on B (noise-free) keeps
  // rho = 1, a reversed sign gives -1.
  std::vector<double> load, f_b, f_c, f_b_far;
  const double d = 0.036;
  for (int i = 0; i <= 100; ++i) load.push_back(2.94 * i / 100.0);
  for (double w : load) {
    f_b.push_back(w * (0.25 - 0.010 / (2 * d)));
    f_c.push_back(w * (0.25 + 0.010 / (2 * d)));
    f_b_far.push_back(w * (0.25 - 0.030 / (2 * d)));  // r = 30 mm > d/2: B pushes down
  }
  EXPECT_NEAR(PearsonCorrelation(f_b, f_c), 1.0, 1e-12);
  EXPECT_NEAR(PearsonCorrelation(f_b_far, f_c), -1.0, 1e-12);
}

TEST(PearsonCorrelationTest, ZeroVarianceGivesZeroAndNoValue) {
  const std::vector<double> constant(50, 0.1), x = NormalSequence(4, 50);
  EXPECT_EQ(PearsonCorrelation(constant, x), 0.0);
  EXPECT_EQ(PearsonCorrelation(x, constant), 0.0);
  EXPECT_EQ(PearsonCorrelation(constant, constant), 0.0);
  EXPECT_FALSE(PearsonCorrelationIfDefined(constant, x).has_value());
  ASSERT_TRUE(PearsonCorrelationIfDefined(x, x).has_value());
  EXPECT_NEAR(*PearsonCorrelationIfDefined(x, x), 1.0, 1e-12);
}

TEST(PearsonCorrelationTest, RejectsBadInput) {
  const std::vector<double> three{1, 2, 3}, two{1, 2}, one{1};
  ExpectInvalidArgument([&] { PearsonCorrelation(three, two); });
  ExpectInvalidArgument([&] { PearsonCorrelation(one, one); });
  const std::vector<double> with_nan{1, std::nan(""), 3};
  ExpectInvalidArgument([&] { PearsonCorrelation(three, with_nan); });
}

// ---------------------------------------------------------------------------------------------
// Moving average and derivatives

TEST(MovingAverageTest, TrailingWindow) {
  const std::vector<double> x{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const std::vector<double> expected{1, 1.5, 2, 3, 4, 5, 6, 7, 8, 9};
  const std::vector<double> out = TrailingMovingAverage(x, 3);
  ASSERT_EQ(out.size(), expected.size());
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_NEAR(out[i], expected[i], 1e-15) << i;
  EXPECT_EQ(TrailingMovingAverage(x, 1), x);
  ExpectInvalidArgument([&] { TrailingMovingAverage(x, 0); });
}

TEST(MovingAverageTest, StreamingStaysExactOverLongRuns) {
  MovingAverage average(7);
  for (int i = 0; i < 1000000; ++i) average.Add(i % 2 == 0 ? 0.1 : 0.3);
  // The last 7 samples (i = 999993..999999) are 0.3 0.1 0.3 0.1 0.3 0.1 0.3: mean 1.5 / 7.
  EXPECT_NEAR(average.value(), 1.5 / 7.0, 1e-14);
  EXPECT_TRUE(average.full());
  average.Reset();
  EXPECT_EQ(average.count(), 0u);
  EXPECT_EQ(average.value(), 0.0);
  EXPECT_EQ(average.Add(4.0), 4.0);
}

TEST(FiniteDifferenceTest, ExactForLinesAndParabolas) {
  const std::vector<double> t{0.0, 0.1, 0.25, 0.3, 0.7, 1.0};  // uneven spacing
  std::vector<double> line, parabola;
  for (double s : t) {
    line.push_back(3.0 - 2.0 * s);
    parabola.push_back(1.0 + 0.5 * s + 4.0 * s * s);
  }
  const std::vector<double> dl = FiniteDifferenceDerivative(t, line);
  const std::vector<double> dp = FiniteDifferenceDerivative(t, parabola);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(dl[i], -2.0, 1e-12) << i;
  for (std::size_t i = 1; i + 1 < t.size(); ++i) {
    EXPECT_NEAR(dp[i], 0.5 + 8.0 * t[i], 1e-12) << i;
  }
  // Ends: one-sided slopes, i.e. the chord of the first and last interval.
  EXPECT_NEAR(dp[0], (parabola[1] - parabola[0]) / 0.1, 1e-12);
  EXPECT_NEAR(dp[5], (parabola[5] - parabola[4]) / 0.3, 1e-12);
}

TEST(FiniteDifferenceTest, RejectsBadInput) {
  const std::vector<double> t{0, 1, 1}, x{0, 1, 2}, short_t{0}, short_x{0};
  ExpectInvalidArgument([&] { FiniteDifferenceDerivative(t, x); });
  ExpectInvalidArgument([&] { FiniteDifferenceDerivative(short_t, short_x); });
  ExpectInvalidArgument([&] { FiniteDifferenceDerivative(x, short_x); });
}

TEST(WindowedSlopeTest, FitsRampsAndForgetsOldSamples) {
  WindowedSlope slope(0.05);
  EXPECT_FALSE(slope.slope().has_value());
  double t = 0.0;
  // 200 ms of +1 N/s, then -2 N/s at 1 kHz.
  for (int i = 0; i < 200; ++i, t += 0.001) slope.Add(t, 0.5 + 1.0 * t);
  EXPECT_NEAR(*slope.slope(), 1.0, 1e-9);
  const double t_turn = t;
  for (int i = 0; i < 100; ++i, t += 0.001) slope.Add(t, 0.5 + t_turn - 2.0 * (t - t_turn));
  // The whole window lies on the second ramp now.
  EXPECT_NEAR(*slope.slope(), -2.0, 1e-9);
  EXPECT_NEAR(*slope.value(), 0.5 + t_turn - 2.0 * (t - 0.001 - t_turn), 1e-9);
  ExpectInvalidArgument([&] { slope.Add(t - 0.5, 0.0); });
  ExpectInvalidArgument([] { WindowedSlope{0.0}; });
}

TEST(WindowedSlopeTest, IrregularTimes) {
  WindowedSlope slope(1.0);
  for (double t : {0.0, 0.013, 0.2, 0.21, 0.5, 0.77}) slope.Add(t, 4.0 * t - 1.0);
  EXPECT_NEAR(*slope.slope(), 4.0, 1e-12);
  EXPECT_NEAR(slope.span_since_reset(), 0.77, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Linear slip detector

// Lifting-force profile: ramp up at 5 N/s to 1.5 N, then hold; optional drop starting at t_drop
// with the given rate (N/s) to floor. Returns the detector after feeding it at 1 kHz until
// t_end.
struct Profile {
  double t_drop = -1.0;    // < 0: no drop
  double drop_rate = 0.0;  // N/s, positive number = falling
  double floor = 0.0;
  double normal = 3.0;
  double noise = 0.0;
  double t_end = 2.0;
};

double LiftingForce(const Profile& p, double t) {
  double f = std::min(5.0 * t, 1.5);
  if (p.t_drop >= 0.0 && t > p.t_drop) f = std::max(p.floor, 1.5 - p.drop_rate * (t - p.t_drop));
  return f;
}

LinearSlipDetector Feed(const Profile& p, const LinearSlipConfig& config = {}) {
  LinearSlipDetector detector(config);
  Rng rng(99);
  for (int i = 0; i * 0.001 <= p.t_end + 1e-12; ++i) {
    const double t = i * 0.001;
    detector.Update(t, LiftingForce(p, t) + rng.Normal(0.0, p.noise), p.normal);
  }
  return detector;
}

TEST(LinearSlipDetectorTest, SteadyLiftAndHoldIsNotSlip) {
  Profile p;
  p.noise = 0.005;  // the sensor's default noise
  p.t_end = 5.0;
  EXPECT_FALSE(Feed(p).slip_detected());
}

TEST(LinearSlipDetectorTest, FallingTangentialForceIsSlip) {
  Profile p;
  p.t_drop = 1.0;
  p.drop_rate = 10.0;
  p.floor = 0.3;
  p.noise = 0.005;
  const LinearSlipConfig config;
  const LinearSlipDetector detector = Feed(p, config);
  ASSERT_TRUE(detector.slip_detected());
  // The rate estimate cannot fall before the drop starts, and is the full -10 N/s once the
  // window lies on the drop; then the debounce runs.
  EXPECT_GE(*detector.first_slip_time(), p.t_drop + config.min_duration_s);
  EXPECT_LE(*detector.first_slip_time(),
            p.t_drop + config.slope_window_s + config.min_duration_s + 0.001);
  // After the drop ends (at 1.12 s) the force holds again: no longer slipping, still latched.
  EXPECT_FALSE(detector.slipping());
}

TEST(LinearSlipDetectorTest, DetectionTimeOnAPureRamp) {
  // Fed from the start of a drop at 2 N/s: the window is full after 50 ms, where the fitted
  // slope is exactly -2 N/s; with no debounce that sample reports slip, with 20 ms debounce the
  // sample 20 ms later does.
  for (double debounce : {0.0, 0.02}) {
    LinearSlipConfig config;
    config.min_duration_s = debounce;
    LinearSlipDetector detector(config);
    for (int i = 0; i <= 200; ++i) detector.Update(i * 0.001, 1.5 - 2.0 * i * 0.001, 3.0);
    ASSERT_TRUE(detector.first_slip_time().has_value());
    EXPECT_NEAR(*detector.first_slip_time(), 0.05 + debounce, 1e-9);
    EXPECT_NEAR(*detector.tangential_rate(), -2.0, 1e-9);
  }
}

TEST(LinearSlipDetectorTest, SlowDeclineBelowTheThresholdIsNotSlip) {
  Profile p;
  p.t_drop = 1.0;
  p.drop_rate = 0.5;  // half the 1 N/s threshold
  p.floor = 0.0;
  EXPECT_FALSE(Feed(p).slip_detected());
}

TEST(LinearSlipDetectorTest, NoSlipWithoutContact) {
  Profile p;
  p.t_drop = 1.0;
  p.drop_rate = 10.0;
  p.normal = 0.05;  // below the 0.1 N gate
  EXPECT_FALSE(Feed(p).slip_detected());
}

TEST(LinearSlipDetectorTest, ResetClearsTheLatch) {
  Profile p;
  p.t_drop = 1.0;
  p.drop_rate = 10.0;
  LinearSlipDetector detector = Feed(p);
  ASSERT_TRUE(detector.slip_detected());
  detector.Reset();
  EXPECT_FALSE(detector.slip_detected());
  EXPECT_FALSE(detector.tangential_rate().has_value());
  // A fresh window must fill before anything is reported, even on a steep drop.
  for (int i = 0; i < 50; ++i)
    EXPECT_FALSE(detector.Update(i * 0.001, 1.0 - 10.0 * i * 0.001, 3.0));
}

TEST(LinearSlipDetectorTest, RejectsBadConfigAndInput) {
  auto with = [](const std::function<void(LinearSlipConfig&)>& edit) {
    LinearSlipConfig c;
    edit(c);
    return c;
  };
  ExpectInvalidArgument([&] { LinearSlipDetector{with([](auto& c) { c.slope_window_s = 0; })}; });
  ExpectInvalidArgument(
      [&] { LinearSlipDetector{with([](auto& c) { c.drop_rate_threshold_n_per_s = 0; })}; });
  ExpectInvalidArgument([&] { LinearSlipDetector{with([](auto& c) { c.min_duration_s = -1; })}; });
  ExpectInvalidArgument(
      [&] { LinearSlipDetector{with([](auto& c) { c.min_normal_force_n = -1; })}; });
  LinearSlipDetector detector;
  detector.Update(0.0, 1.0, 1.0);
  ExpectInvalidArgument([&] { detector.Update(0.0, 1.0, 1.0); });
  ExpectInvalidArgument([&] { detector.Update(0.1, std::nan(""), 1.0); });
  ExpectInvalidArgument([&] { detector.Update(0.2, 1.0, std::nan("")); });
}

TEST(LinearSlipDetectorTest, WorksOnSimulatedSensorSamples) {
  // End to end: the lifting force through the default OptoForce model (15 Hz filter, 5 mN
  // noise, 2.5 mN counts, offset removed by zeroing), then the detector.
  for (bool drop : {false, true}) {
    OptoForceSensor sensor;
    Rng rng(2024);
    sensor.Reset(rng);
    sensor.Update(0.001, Eigen::Vector3d::Zero());
    sensor.Zero();
    Profile p;
    if (drop) {
      p.t_drop = 1.0;
      p.drop_rate = 10.0;
      p.floor = 0.3;
    }
    LinearSlipDetector detector;
    double t = 0.001;
    for (int k = 0; k < 8 * 240; ++k) {  // 8 s of 240 Hz physics, after the zeroing millisecond
      t += 1.0 / 240.0;
      // Sensor x along world +Z (as for a finger pressing sideways): x carries the lifting force.
      sensor.Update(t, Eigen::Vector3d(LiftingForce(p, t), 0.0, 3.0));
      for (const OptoForceSample& s : sensor.TakeSamples()) {
        detector.Update(s.time, s.force.x(), s.force.z());
      }
    }
    EXPECT_EQ(detector.slip_detected(), drop);
    if (drop) {
      // The 10.6 ms filter lag adds to the window and debounce bound.
      EXPECT_GT(*detector.first_slip_time(), 1.0);
      EXPECT_LT(*detector.first_slip_time(), 1.0 + 0.05 + 0.02 + 0.03);
    }
  }
}

}  // namespace
}  // namespace liftgym::tactile
