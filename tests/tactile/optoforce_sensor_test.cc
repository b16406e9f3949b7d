// Tests for tactile/optoforce_sensor.h.
//
// Expected values are closed-form facts: the first-order step response 1 - exp(-t / tau) and
// the -3 dB gain at the cutoff, whole-millisecond sample grids, count rounding of a known
// input, the 40 N clip, noise and offset moments over many draws with a fixed seed, and the
// sign convention worked out by hand for a fingertip pressing on and lifting an object.

#include "tactile/optoforce_sensor.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "liftgym/env/errors.h"
#include "liftgym/env/rng.h"

namespace liftgym::tactile {
namespace {

constexpr double kPi = std::numbers::pi;

// hardware.md figures typed in again, so that a typo in the library fails here.
constexpr double kRangeN = 40.0;
constexpr int kCountsAt40N = 16037;

void ExpectInvalidArgument(const std::function<void()>& call) {
  try {
    call();
    ADD_FAILURE() << "expected liftgym::Error(kInvalidArgument)";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument) << e.what();
  }
}

// No noise, no offset, tiny counts: the filter and timing alone.
OptoForceConfig IdealConfig(double cutoff_hz = 0.0, int rate_hz = 1000) {
  OptoForceConfig c;
  c.sample_rate_hz = rate_hz;
  c.filter_cutoff_hz = cutoff_hz;
  c.noise_std_n = 0.0;
  c.bias_std_n = 0.0;
  c.newtons_per_count = 1e-7;
  return c;
}

// Runs `steps` physics steps of size dt from t = 0 with a force that is a function of the step
// index (1-based), accumulating time as a physics loop does, and returns all samples.
std::vector<OptoForceSample> RunSteps(OptoForceSensor& sensor, double dt, int steps,
                                      const std::function<Eigen::Vector3d(int)>& force) {
  double t = 0.0;
  for (int k = 1; k <= steps; ++k) {
    t += dt;
    sensor.Update(t, force(k));
  }
  return sensor.TakeSamples();
}

Eigen::Vector3d Z(double fz) { return Eigen::Vector3d(0.0, 0.0, fz); }

TEST(OptoForceConfigTest, AcceptsOnlyTheDaqRatesAndFilters) {
  for (int rate : {1000, 333, 100, 30, 10}) {
    OptoForceConfig c;
    c.sample_rate_hz = rate;
    EXPECT_NO_THROW(OptoForceSensor{c}) << rate;
  }
  for (double cutoff : {0.0, 500.0, 150.0, 50.0, 15.0, 5.0, 1.5}) {
    OptoForceConfig c;
    c.filter_cutoff_hz = cutoff;
    EXPECT_NO_THROW(OptoForceSensor{c}) << cutoff;
  }
  for (int rate : {0, 1, 500, 333'333, -1000, 1001}) {
    OptoForceConfig c;
    c.sample_rate_hz = rate;
    ExpectInvalidArgument([&] { OptoForceSensor{c}; });
  }
  for (double cutoff : {-1.0, 1.0, 20.0, 1000.0, 1.4999}) {
    OptoForceConfig c;
    c.filter_cutoff_hz = cutoff;
    ExpectInvalidArgument([&] { OptoForceSensor{c}; });
  }
}

TEST(OptoForceConfigTest, RejectsNonPhysicalSettings) {
  auto with = [](const std::function<void(OptoForceConfig&)>& edit) {
    OptoForceConfig c;
    edit(c);
    return c;
  };
  ExpectInvalidArgument([&] { OptoForceSensor{with([](auto& c) { c.range_n = 0.0; })}; });
  ExpectInvalidArgument([&] { OptoForceSensor{with([](auto& c) { c.range_n = -40.0; })}; });
  ExpectInvalidArgument([&] { OptoForceSensor{with([](auto& c) { c.newtons_per_count = 0; })}; });
  ExpectInvalidArgument([&] { OptoForceSensor{with([](auto& c) { c.noise_std_n = -0.1; })}; });
  ExpectInvalidArgument([&] { OptoForceSensor{with([](auto& c) { c.bias_std_n = -0.1; })}; });
  ExpectInvalidArgument(
      [&] { OptoForceSensor{with([](auto& c) { c.max_buffered_samples = 0; })}; });
  ExpectInvalidArgument(
      [&] { OptoForceSensor{with([](auto& c) { c.newtons_per_count = 1e-12; })}; });
}

TEST(OptoForceConfigTest, DaqCommandCodes) {
  // Ethernet DAQ speed command: rate = 1000 / data Hz.
  EXPECT_EQ(OptoForceSamplePeriodMs(1000), 1);
  EXPECT_EQ(OptoForceSamplePeriodMs(333), 3);
  EXPECT_EQ(OptoForceSamplePeriodMs(100), 10);
  EXPECT_EQ(OptoForceSamplePeriodMs(30), 33);
  EXPECT_EQ(OptoForceSamplePeriodMs(10), 100);
  // Filter data = position in the list none / 500 / 150 / 50 / 15 / 5 / 1.5 Hz.
  EXPECT_EQ(OptoForceFilterIndex(0.0), 0);
  EXPECT_EQ(OptoForceFilterIndex(500.0), 1);
  EXPECT_EQ(OptoForceFilterIndex(150.0), 2);
  EXPECT_EQ(OptoForceFilterIndex(50.0), 3);
  EXPECT_EQ(OptoForceFilterIndex(15.0), 4);
  EXPECT_EQ(OptoForceFilterIndex(5.0), 5);
  EXPECT_EQ(OptoForceFilterIndex(1.5), 6);
}

TEST(OptoForceSensorTest, DefaultCountSizeIs40NewtonsOver16037Counts) {
  OptoForceSensor sensor;
  EXPECT_DOUBLE_EQ(sensor.config().range_n, kRangeN);
  EXPECT_DOUBLE_EQ(sensor.config().newtons_per_count, kRangeN / kCountsAt40N);
  EXPECT_EQ(sensor.full_scale_counts(), kCountsAt40N);
}

TEST(OptoForceSensorTest, SamplesFallOnTheWholeMillisecondGridAtEachRate) {
  struct Case {
    int rate_hz;
    int period_ms;
  };
  for (const Case& c : {Case{1000, 1}, Case{333, 3}, Case{100, 10}, Case{30, 33}, Case{10, 100}}) {
    OptoForceSensor sensor(IdealConfig(0.0, c.rate_hz));
    // One second of 1 ms physics steps.
    const auto samples = RunSteps(sensor, 0.001, 1000, [](int) { return Z(1.0); });
    const int expected_count = 1000 / c.period_ms;  // floor: the last instant within 1 s
    ASSERT_EQ(static_cast<int>(samples.size()), expected_count) << c.rate_hz;
    for (int n = 1; n <= expected_count; ++n) {
      const auto& s = samples[static_cast<std::size_t>(n - 1)];
      EXPECT_EQ(s.counter, static_cast<std::uint64_t>(n));
      EXPECT_NEAR(s.time, n * c.period_ms * 1e-3, 1e-12) << c.rate_hz << " Hz, sample " << n;
    }
    EXPECT_DOUBLE_EQ(sensor.sample_period(), c.period_ms * 1e-3);
  }
}

TEST(OptoForceSensorTest, SampleInstantsDoNotDependOnThePhysicsStep) {
  // 240 Hz physics (PyBullet's default) against the 1 kHz DAQ: four or five samples per step,
  // still exactly one per millisecond.
  OptoForceSensor sensor(IdealConfig(0.0, 1000));
  const auto samples = RunSteps(sensor, 1.0 / 240.0, 240, [](int) { return Z(1.0); });
  ASSERT_EQ(samples.size(), 1000u);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_NEAR(samples[i].time, (i + 1) * 1e-3, 1e-12);
  }
}

TEST(OptoForceSensorTest, UnfilteredSampleReadsTheStepThatContainsItsInstant) {
  // Step k acts over ((k-1) dt, k dt]; with no filter the sample at t reads step ceil(t / dt).
  const double dt = 1.0 / 240.0;
  OptoForceConfig config = IdealConfig(0.0, 1000);
  config.newtons_per_count = 1e-3;
  OptoForceSensor sensor(config);
  const auto samples = RunSteps(sensor, dt, 48, [](int k) { return Z(0.1 * k); });
  ASSERT_EQ(samples.size(), 200u);
  for (const auto& s : samples) {
    const int step = static_cast<int>(std::ceil(s.time / dt - 1e-9));
    EXPECT_NEAR(s.force.z(), 0.1 * step, 1e-9) << "t = " << s.time;
  }
}

TEST(OptoForceSensorTest, StepResponseIsFirstOrderWithTheSettingAsCutoff) {
  for (double cutoff : {500.0, 150.0, 50.0, 15.0, 5.0, 1.5}) {
    const double tau = 1.0 / (2.0 * kPi * cutoff);
    for (double dt : {1e-3, 1.0 / 240.0}) {
      OptoForceSensor sensor(IdealConfig(cutoff, 1000));
      EXPECT_NEAR(sensor.filter_time_constant(), tau, 1e-15);
      // Unit step on all three axes at t = 0+, for 2 s (more than 18 time constants at 1.5 Hz).
      const int steps = static_cast<int>(std::lround(2.0 / dt));
      const auto samples =
          RunSteps(sensor, dt, steps, [](int) { return Eigen::Vector3d(1, -2, 3); });
      ASSERT_EQ(samples.size(), 2000u);
      for (const auto& s : samples) {
        const double response = 1.0 - std::exp(-s.time / tau);
        EXPECT_NEAR(s.force.x(), 1.0 * response, 1e-6) << cutoff << " Hz, t = " << s.time;
        EXPECT_NEAR(s.force.y(), -2.0 * response, 1e-6);
        EXPECT_NEAR(s.force.z(), 3.0 * response, 1e-6);
      }
    }
  }
}

TEST(OptoForceSensorTest, StepResponseReaches63PercentAfterOneTimeConstant) {
  // 5 Hz: tau = 31.83 ms; sample instants every millisecond bracket it.
  const double tau = 1.0 / (2.0 * kPi * 5.0);
  OptoForceSensor sensor(IdealConfig(5.0, 1000));
  const auto samples = RunSteps(sensor, 1e-3, 100, [](int) { return Z(1.0); });
  const auto& before = samples[31];  // t = 32 ms, the first instant after tau
  ASSERT_NEAR(before.time, 0.032, 1e-12);
  EXPECT_GT(before.force.z(), 1.0 - std::exp(-1.0));
  EXPECT_LT(samples[30].force.z(), 1.0 - std::exp(-1.0));  // t = 31 ms < tau
  EXPECT_NEAR(before.force.z(), 1.0 - std::exp(-0.032 / tau), 1e-6);
}

// Amplitude of the component of y(t) at frequency f, by projection on sin and cos over an
// integer number of periods (exact for a sampled sinusoid).
double AmplitudeAt(const std::vector<OptoForceSample>& samples, std::size_t first, double f) {
  double s = 0.0, c = 0.0;
  const std::size_t n = samples.size() - first;
  for (std::size_t i = first; i < samples.size(); ++i) {
    s += samples[i].force.z() * std::sin(2 * kPi * f * samples[i].time);
    c += samples[i].force.z() * std::cos(2 * kPi * f * samples[i].time);
  }
  return 2.0 / static_cast<double>(n) * std::hypot(s, c);
}

TEST(OptoForceSensorTest, SinusoidAtTheCutoffIsAttenuatedBy3Decibels) {
  for (double cutoff : {5.0, 50.0}) {
    OptoForceSensor sensor(IdealConfig(cutoff, 1000));
    const double dt = 1e-5;  // fine physics step: the held input is nearly continuous
    const auto samples =
        RunSteps(sensor, dt, 300000, [&](int k) { return Z(std::sin(2 * kPi * cutoff * k * dt)); });
    ASSERT_EQ(samples.size(), 3000u);
    // Last second only (integer periods at 5 and 50 Hz), well after the transient.
    EXPECT_NEAR(AmplitudeAt(samples, 2000, cutoff), 1.0 / std::sqrt(2.0), 0.005) << cutoff;
  }
}

TEST(OptoForceSensorTest, ReadingsAreWholeCounts) {
  OptoForceConfig config = IdealConfig(0.0, 1000);
  config.newtons_per_count = kRangeN / kCountsAt40N;
  const double step = kRangeN / kCountsAt40N;
  OptoForceSensor sensor(config);
  double t = 0.0;
  auto read = [&](const Eigen::Vector3d& f) {
    t += 0.001;
    sensor.Update(t, f);
    return *sensor.LatestSample();
  };
  EXPECT_EQ(read(Z(0.4 * step)).counts[2], 0);
  EXPECT_EQ(read(Z(0.6 * step)).counts[2], 1);
  EXPECT_DOUBLE_EQ(read(Z(0.6 * step)).force.z(), step);
  EXPECT_EQ(read(Z(-1.4 * step)).counts[2], -1);
  // 1 N = 16037 / 40 = 400.925 counts -> 401.
  const OptoForceSample one = read(Eigen::Vector3d(1.0, -1.0, 1.0));
  EXPECT_EQ(one.counts[0], 401);
  EXPECT_EQ(one.counts[1], -401);
  EXPECT_EQ(one.counts[2], 401);
  EXPECT_DOUBLE_EQ(one.force.z(), 401 * step);
  EXPECT_LE(std::abs(one.force.z() - 1.0), step / 2);
}

TEST(OptoForceSensorTest, SaturatesAtTheRangeAndFlagsIt) {
  OptoForceConfig config = IdealConfig(0.0, 1000);
  config.newtons_per_count = kRangeN / kCountsAt40N;
  OptoForceSensor sensor(config);
  double t = 0.0;
  auto read = [&](const Eigen::Vector3d& f) {
    t += 0.001;
    sensor.Update(t, f);
    return *sensor.LatestSample();
  };
  const OptoForceSample below = read(Z(39.9));
  EXPECT_FALSE(below.saturated);
  EXPECT_NEAR(below.force.z(), 39.9, kRangeN / kCountsAt40N);

  const OptoForceSample over = read(Z(55.0));
  EXPECT_TRUE(over.saturated);
  EXPECT_EQ(over.counts[2], kCountsAt40N);
  EXPECT_NEAR(over.force.z(), kRangeN, 1e-9);

  const OptoForceSample under = read(Eigen::Vector3d(-60.0, 0.0, 1.0));
  EXPECT_TRUE(under.saturated);
  EXPECT_NEAR(under.force.x(), -kRangeN, 1e-9);
  EXPECT_NEAR(under.force.z(), 401 * kRangeN / kCountsAt40N, 1e-12);  // other axes unaffected

  EXPECT_FALSE(read(Z(1.0)).saturated);
}

TEST(OptoForceSensorTest, NoiseHasZeroMeanAndTheConfiguredSpread) {
  OptoForceConfig config = IdealConfig(15.0, 1000);  // noise is added after the filter
  config.noise_std_n = 0.01;
  config.max_buffered_samples = 100000;
  OptoForceSensor sensor(config);
  Rng rng(12345);
  sensor.Reset(rng);
  const int n = 40000;
  const auto samples = RunSteps(sensor, 0.001, n, [](int) { return Z(2.0); });
  ASSERT_EQ(static_cast<int>(samples.size()), n);
  const std::size_t skip = 500;  // let the 15 Hz filter settle on the 2 N load (47 tau)
  for (int axis = 0; axis < 3; ++axis) {
    const double truth = axis == 2 ? 2.0 : 0.0;
    double sum = 0.0, sum_sq = 0.0;
    for (std::size_t i = skip; i < samples.size(); ++i) {
      const double e = samples[i].force(axis) - truth;
      sum += e;
      sum_sq += e * e;
    }
    const double m = static_cast<double>(samples.size() - skip);
    const double mean = sum / m;
    const double std_dev = std::sqrt(sum_sq / m - mean * mean);
    EXPECT_NEAR(mean, 0.0, 4.0 * 0.01 / std::sqrt(m)) << "axis " << axis;
    EXPECT_NEAR(std_dev, 0.01, 0.03 * 0.01) << "axis " << axis;
  }
}

TEST(OptoForceSensorTest, EpisodeOffsetIsDrawnWithTheConfiguredSpread) {
  OptoForceConfig config = IdealConfig(0.0, 1000);
  config.bias_std_n = 0.1;
  OptoForceSensor sensor(config);
  Rng rng(777);
  const int episodes = 5000;
  double sum = 0.0, sum_sq = 0.0;
  for (int e = 0; e < episodes; ++e) {
    sensor.Reset(rng);
    for (int axis = 0; axis < 3; ++axis) {
      sum += sensor.bias()(axis);
      sum_sq += sensor.bias()(axis) * sensor.bias()(axis);
    }
  }
  const double m = 3.0 * episodes;
  EXPECT_NEAR(sum / m, 0.0, 4.0 * 0.1 / std::sqrt(m));
  EXPECT_NEAR(std::sqrt(sum_sq / m), 0.1, 0.04 * 0.1);

  // Unloaded and unzeroed, the sensor reads its offset.
  sensor.Reset(rng);
  sensor.Update(0.001, Eigen::Vector3d::Zero());
  EXPECT_NEAR((sensor.LatestSample()->force - sensor.bias()).norm(), 0.0, 1e-6);
}

TEST(OptoForceSensorTest, SameSeedGivesTheSameSamples) {
  OptoForceConfig config;  // defaults: noise, offset, 15 Hz filter
  auto episode = [&](std::uint64_t seed) {
    OptoForceSensor sensor(config);
    Rng rng(seed);
    sensor.Reset(rng);
    return RunSteps(sensor, 1.0 / 240.0, 240, [](int k) { return Z(0.01 * k); });
  };
  const auto a = episode(42), b = episode(42), c = episode(43);
  ASSERT_EQ(a.size(), b.size());
  bool any_difference_to_c = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].counts, b[i].counts);
    EXPECT_EQ(a[i].time, b[i].time);
    EXPECT_EQ(a[i].saturated, b[i].saturated);
    any_difference_to_c = any_difference_to_c || a[i].counts != c[i].counts;
  }
  EXPECT_TRUE(any_difference_to_c);
}

TEST(OptoForceSensorTest, ResetConsumesAFixedAmountOfTheEnvRng) {
  // The env's generator must advance by the same amount whatever the episode length.
  Rng long_rng(9), short_rng(9);
  OptoForceSensor long_sensor, short_sensor;
  long_sensor.Reset(long_rng);
  short_sensor.Reset(short_rng);
  RunSteps(long_sensor, 0.001, 2000, [](int) { return Z(1.0); });
  RunSteps(short_sensor, 0.001, 3, [](int) { return Z(1.0); });
  EXPECT_EQ(long_rng.NextU64(), short_rng.NextU64());
}

TEST(OptoForceSensorTest, ZeroingMakesTheCurrentReadingZero) {
  OptoForceConfig config = IdealConfig(0.0, 1000);
  config.bias_std_n = 0.2;
  config.newtons_per_count = kRangeN / kCountsAt40N;
  const double step = kRangeN / kCountsAt40N;
  OptoForceSensor sensor(config);
  Rng rng(5);
  sensor.Reset(rng);
  ASSERT_GT(sensor.bias().norm(), 10 * step);  // the offset is visible before zeroing

  double t = 0.0;
  auto read = [&](const Eigen::Vector3d& f) {
    t += 0.001;
    sensor.Update(t, f);
    return *sensor.LatestSample();
  };
  const Eigen::Vector3d load(0.5, -0.25, 2.0);
  const OptoForceSample raw = read(load);
  EXPECT_NEAR((raw.force - (load + sensor.bias())).norm(), 0.0, std::sqrt(3.0) * step / 2);

  sensor.Zero();                                         // 0x0042: this reading becomes the zero
  EXPECT_EQ(sensor.LatestSample()->counts, raw.counts);  // delivered samples stay as they were
  const OptoForceSample zeroed = read(load);
  EXPECT_EQ(zeroed.counts, (std::array<std::int32_t, 3>{0, 0, 0}));
  // A change of load shows as the change, offset removed.
  const OptoForceSample more = read(load + Z(1.0));
  EXPECT_NEAR(more.force.z(), 1.0, step);
  EXPECT_NEAR(more.force.x(), 0.0, step);

  sensor.ClearZero();
  EXPECT_EQ(read(load).counts, raw.counts);
}

TEST(OptoForceSensorTest, ZeroingBeforeTheFirstSampleUsesTheUnloadedState) {
  OptoForceConfig config = IdealConfig(0.0, 1000);
  config.bias_std_n = 0.2;
  OptoForceSensor sensor(config);
  Rng rng(6);
  sensor.Reset(rng);
  sensor.Zero();
  sensor.Update(0.001, Eigen::Vector3d::Zero());
  EXPECT_NEAR(sensor.LatestSample()->force.norm(), 0.0, 1e-6);
}

TEST(OptoForceSensorTest, PressingReadsPositiveNormalAndSupportingReadsPositiveLift) {
  // Finger pressing on the object's face towards world +X; the dome's outward normal (sensor z)
  // therefore points along world +X. Sensor x along world +Z, y = z cross x = X cross Z = -Y.
  Eigen::Matrix3d world_R_sensor;
  world_R_sensor.col(0) = Eigen::Vector3d::UnitZ();
  world_R_sensor.col(1) = -Eigen::Vector3d::UnitY();
  world_R_sensor.col(2) = Eigen::Vector3d::UnitX();
  ASSERT_NEAR(world_R_sensor.determinant(), 1.0, 1e-15);

  // The fingertip pushes the object with 3 N along +X and carries 0.7 N of its weight (+Z).
  const Eigen::Vector3d on_object(3.0, 0.0, 0.7);
  const Eigen::Vector3d sensor_force = SensorForceFromForceOnObject(world_R_sensor, on_object);
  EXPECT_NEAR((sensor_force - Eigen::Vector3d(0.7, 0.0, 3.0)).norm(), 0.0, 1e-15);
  // The same contact seen as the force the object applies to the dome.
  EXPECT_NEAR((SensorForceFromForceOnDome(world_R_sensor, -on_object) - sensor_force).norm(), 0.0,
              1e-15);

  const ContactForceDecomposition d = DecomposeContactForce(sensor_force, world_R_sensor);
  EXPECT_NEAR(d.normal, 3.0, 1e-15);   // grasping force, positive
  EXPECT_NEAR(d.lifting, 0.7, 1e-15);  // supports the object: positive
  EXPECT_NEAR((d.tangential_world - Eigen::Vector3d(0.0, 0.0, 0.7)).norm(), 0.0, 1e-15);

  // And the sensor passes the sign through.
  OptoForceSensor sensor(IdealConfig(0.0, 1000));
  sensor.Update(0.001, sensor_force);
  EXPECT_NEAR(sensor.LatestSample()->force.z(), 3.0, 1e-6);
}

TEST(OptoForceSensorTest, DecompositionMatchesProjectionsForAnyOrientation) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.3, -0.5, 0.7, 0.2).normalized();
  const Eigen::Matrix3d r = q.toRotationMatrix();
  const Eigen::Vector3d normal_world = r.col(2);
  const Eigen::Vector3d force_world(0.4, -1.1, 2.3);  // on the object
  const Eigen::Vector3d f = SensorForceFromForceOnObject(r, force_world);

  const ContactForceDecomposition d = DecomposeContactForce(f, r);
  const double expected_normal = normal_world.dot(force_world);
  const Eigen::Vector3d tangential = force_world - expected_normal * normal_world;
  EXPECT_NEAR(d.normal, expected_normal, 1e-12);
  EXPECT_NEAR(d.lifting, tangential.z(), 1e-12);
  EXPECT_NEAR((d.tangential_world - tangential).norm(), 0.0, 1e-12);
  EXPECT_EQ(d.tangential_sensor.z(), 0.0);

  // Quaternion overloads agree (and normalise their input).
  const Eigen::Quaterniond scaled(2.0 * q.w(), 2.0 * q.x(), 2.0 * q.y(), 2.0 * q.z());
  EXPECT_NEAR((RotateWorldToSensor(scaled, force_world) - f).norm(), 0.0, 1e-12);
  EXPECT_NEAR(DecomposeContactForce(f, scaled).lifting, d.lifting, 1e-12);
}

TEST(OptoForceSensorTest, RejectsFramesThatAreNotRotations) {
  Eigen::Matrix3d mirror = Eigen::Matrix3d::Identity();
  mirror(2, 2) = -1.0;
  ExpectInvalidArgument([&] { RotateWorldToSensor(mirror, Eigen::Vector3d::UnitX()); });
  ExpectInvalidArgument(
      [&] { RotateWorldToSensor(Eigen::Matrix3d(2.0 * Eigen::Matrix3d::Identity()), Z(1)); });
  ExpectInvalidArgument([&] { DecomposeContactForce(Z(1), mirror); });
  ExpectInvalidArgument([&] { RotateWorldToSensor(Eigen::Quaterniond(0, 0, 0, 0), Z(1)); });
}

TEST(OptoForceSensorTest, RejectsTimeGoingBackwardsAndNonFiniteForces) {
  OptoForceSensor sensor;
  sensor.Update(0.010, Z(1.0));
  ExpectInvalidArgument([&] { sensor.Update(0.009, Z(1.0)); });
  ExpectInvalidArgument([&] { sensor.Update(0.011, Z(std::nan(""))); });
  EXPECT_NO_THROW(sensor.Update(0.010, Z(1.0)));  // same time again is fine
}

TEST(OptoForceSensorTest, FullBufferDropsTheOldestSamples) {
  OptoForceConfig config = IdealConfig(0.0, 1000);
  config.max_buffered_samples = 5;
  OptoForceSensor sensor(config);
  double t = 0.0;
  for (int k = 0; k < 12; ++k) sensor.Update(t += 0.001, Z(1.0));
  EXPECT_EQ(sensor.dropped_samples(), 7u);
  const auto samples = sensor.TakeSamples();
  ASSERT_EQ(samples.size(), 5u);
  EXPECT_EQ(samples.front().counter, 8u);  // the counter shows the gap
  EXPECT_EQ(samples.back().counter, 12u);
  EXPECT_EQ(sensor.LatestSample()->counter, 12u);
  EXPECT_TRUE(sensor.TakeSamples().empty());
}

TEST(OptoForceSensorTest, RateChangeRestartsTheGridAtTheCurrentTime) {
  OptoForceSensor sensor(IdealConfig(0.0, 1000));
  double t = 0.0;
  for (int k = 0; k < 10; ++k) sensor.Update(t += 0.001, Z(1.0));
  ASSERT_EQ(sensor.TakeSamples().size(), 10u);
  sensor.SetSampleRate(100);
  ExpectInvalidArgument([&] { sensor.SetSampleRate(200); });
  for (int k = 0; k < 30; ++k) sensor.Update(t += 0.001, Z(1.0));
  const auto samples = sensor.TakeSamples();
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_NEAR(samples[0].time, 0.020, 1e-12);
  EXPECT_NEAR(samples[2].time, 0.040, 1e-12);
  EXPECT_EQ(samples[0].counter, 11u);
}

TEST(OptoForceSensorTest, ResetStartsAFreshEpisode) {
  OptoForceSensor sensor(IdealConfig(15.0, 1000));
  Rng rng(1);
  RunSteps(sensor, 0.001, 50, [](int) { return Z(5.0); });
  sensor.Zero();
  sensor.Reset(rng, 10.0);
  EXPECT_FALSE(sensor.LatestSample().has_value());
  EXPECT_EQ(sensor.sample_count(), 0u);
  EXPECT_EQ(sensor.zero_offset_counts(), (std::array<std::int32_t, 3>{0, 0, 0}));
  sensor.Update(10.001, Z(0.0));
  ASSERT_TRUE(sensor.LatestSample().has_value());
  EXPECT_NEAR(sensor.LatestSample()->time, 10.001, 1e-12);
  EXPECT_NEAR(sensor.LatestSample()->force.norm(), 0.0, 1e-6);  // filter state was reset too
}

}  // namespace
}  // namespace liftgym::tactile
