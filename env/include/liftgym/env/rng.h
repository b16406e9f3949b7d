#pragma once

#include <cstdint>
#include <random>

namespace liftgym {

/// The generator every env owns. Distributions are implemented here rather than taken from
/// <random>, whose distributions may differ between standard libraries: the same seed gives the
/// same numbers everywhere.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : engine_(seed) {}
  void Seed(std::uint64_t seed) { engine_.seed(seed); }

  std::uint64_t NextU64() { return engine_(); }
  /// Uniform in [0, 1).
  double Uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [low, high).
  double Uniform(double low, double high) { return low + (high - low) * Uniform01(); }
  /// Uniform integer in [low, high], without modulo bias.
  std::int64_t UniformInt(std::int64_t low, std::int64_t high);
  /// Gaussian by Box-Muller.
  double Normal(double mean, double stddev);

  /// A seed from the operating system's entropy, for envs made without one.
  static std::uint64_t EntropySeed();

 private:
  std::mt19937_64 engine_;
};

}  // namespace liftgym
