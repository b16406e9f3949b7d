// KDE clustering of CoM features and the adjusted Rand index; see discrimination.h.

#include "tactile/discrimination.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace liftgym::agents {
namespace {

constexpr std::size_t kMaxGridPoints = 1'000'001;
constexpr double kGridHalfWidthInBandwidths = 4.0;
constexpr double kDefaultStepsPerBandwidth = 50.0;

void CheckBandwidth(double bandwidth) {
  if (!std::isfinite(bandwidth) || bandwidth <= 0.0) {
    throw std::invalid_argument("KDE bandwidth must be finite and positive, got " +
                                std::to_string(bandwidth));
  }
}

void CheckFinite(const std::vector<double>& values, const char* what) {
  for (double v : values) {
    if (!std::isfinite(v)) throw std::invalid_argument(std::string(what) + " must be finite");
  }
}

// C(k, 2) as a double; exact for k < 2^26, and far beyond the sizes used here.
double Pairs(std::int64_t k) { return 0.5 * static_cast<double>(k) * static_cast<double>(k - 1); }

}  // namespace

std::vector<double> GaussianKde(const std::vector<double>& samples, const std::vector<double>& grid,
                                double bandwidth) {
  CheckBandwidth(bandwidth);
  CheckFinite(samples, "KDE samples");
  CheckFinite(grid, "KDE grid");
  std::vector<double> density(grid.size(), 0.0);
  if (samples.empty()) return density;
  const double norm =
      1.0 / (static_cast<double>(samples.size()) * bandwidth * std::sqrt(2.0 * std::numbers::pi));
  for (std::size_t g = 0; g < grid.size(); ++g) {
    double sum = 0.0;
    for (double s : samples) {
      const double u = (grid[g] - s) / bandwidth;
      sum += std::exp(-0.5 * u * u);
    }
    density[g] = norm * sum;
  }
  return density;
}

std::vector<double> KdeGrid(const std::vector<double>& features, double bandwidth, double step) {
  CheckBandwidth(bandwidth);
  CheckFinite(features, "KDE features");
  if (!std::isfinite(step)) throw std::invalid_argument("KDE grid step must be finite");
  if (features.empty()) return {};
  const auto [min_it, max_it] = std::minmax_element(features.begin(), features.end());
  const double lo = *min_it - kGridHalfWidthInBandwidths * bandwidth;
  const double hi = *max_it + kGridHalfWidthInBandwidths * bandwidth;
  if (step <= 0.0) step = bandwidth / kDefaultStepsPerBandwidth;
  const double span = hi - lo;
  // Enlarge the step when the grid would be too long.
  step = std::max(step, span / static_cast<double>(kMaxGridPoints - 1));
  // Enough intervals to reach hi (the tiny slack keeps rounding from adding a spurious point).
  const auto intervals = static_cast<std::size_t>(std::ceil(span / step - 1e-9));
  std::vector<double> grid(intervals + 1);
  for (std::size_t i = 0; i < grid.size(); ++i) grid[i] = lo + static_cast<double>(i) * step;
  return grid;
}

std::vector<double> LocalMinima(const std::vector<double>& grid, const std::vector<double>& density,
                                double relative_tolerance) {
  if (grid.size() != density.size()) {
    throw std::invalid_argument("LocalMinima: grid and density differ in size");
  }
  CheckFinite(grid, "LocalMinima grid");
  CheckFinite(density, "LocalMinima density");
  std::vector<double> minima;
  if (density.size() < 3) return minima;
  const double peak = *std::max_element(
      density.begin(), density.end(), [](double a, double b) { return std::abs(a) < std::abs(b); });
  const double tol = std::max(0.0, relative_tolerance) * std::abs(peak);

  // Walk the steps between neighbours, classified as falling (-1), flat (0) or rising (+1).
  // `fall_end` is the index reached by the latest falling step; every step after it so far was
  // flat, so [fall_end, i] is the current (possibly one-point) plateau after a fall.
  bool after_fall = false;
  std::size_t fall_end = 0;
  for (std::size_t i = 0; i + 1 < density.size(); ++i) {
    const double diff = density[i + 1] - density[i];
    if (diff < -tol) {
      after_fall = true;
      fall_end = i + 1;
    } else if (diff > tol) {
      if (after_fall) minima.push_back(0.5 * (grid[fall_end] + grid[i]));
      after_fall = false;
    }
    // Flat: the plateau after a fall (if any) extends to i + 1.
  }
  return minima;
}

std::vector<int> AssignLabels(const std::vector<double>& features,
                              const std::vector<double>& splits) {
  if (!std::is_sorted(splits.begin(), splits.end())) {
    throw std::invalid_argument("AssignLabels: splits must be ascending");
  }
  std::vector<int> labels;
  labels.reserve(features.size());
  for (double f : features) {
    // Number of splits strictly below f.
    const auto below = std::lower_bound(splits.begin(), splits.end(), f) - splits.begin();
    labels.push_back(static_cast<int>(below));
  }
  return labels;
}

KdeClustering ClusterByKde(const std::vector<double>& features, double bandwidth) {
  CheckBandwidth(bandwidth);
  CheckFinite(features, "KDE features");
  KdeClustering result;
  if (features.empty()) return result;
  result.grid = KdeGrid(features, bandwidth);
  result.density = GaussianKde(features, result.grid, bandwidth);
  const std::vector<double> minima = LocalMinima(result.grid, result.density);

  // Keep a minimum only if it separates features: at least one in (previous kept split, it]
  // and at least one above it. Then every label 0..splits.size() is used.
  std::vector<double> sorted = features;
  std::sort(sorted.begin(), sorted.end());
  for (double m : minima) {
    const double prev =
        result.splits.empty() ? -std::numeric_limits<double>::infinity() : result.splits.back();
    const auto first_above_prev = std::upper_bound(sorted.begin(), sorted.end(), prev);
    const auto first_above_m = std::upper_bound(sorted.begin(), sorted.end(), m);
    if (first_above_m != first_above_prev && first_above_m != sorted.end()) {
      result.splits.push_back(m);
    }
  }
  result.labels = AssignLabels(features, result.splits);
  return result;
}

double AdjustedRandIndex(const std::vector<int>& truth, const std::vector<int>& predicted) {
  if (truth.size() != predicted.size()) {
    throw std::invalid_argument("AdjustedRandIndex: label vectors differ in length (" +
                                std::to_string(truth.size()) + " vs " +
                                std::to_string(predicted.size()) + ")");
  }
  std::map<std::pair<int, int>, std::int64_t> cells;
  std::map<int, std::int64_t> rows, cols;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    ++cells[{truth[i], predicted[i]}];
    ++rows[truth[i]];
    ++cols[predicted[i]];
  }
  double index = 0.0, sum_rows = 0.0, sum_cols = 0.0;
  for (const auto& [key, count] : cells) index += Pairs(count);
  for (const auto& [key, count] : rows) sum_rows += Pairs(count);
  for (const auto& [key, count] : cols) sum_cols += Pairs(count);
  const double total = Pairs(static_cast<std::int64_t>(truth.size()));
  if (total == 0.0) return 1.0;  // n < 2: nothing to disagree on.
  const double expected = sum_rows * sum_cols / total;
  const double max_index = 0.5 * (sum_rows + sum_cols);
  const double denominator = max_index - expected;
  // max == expected only for identical trivial partitions (all in one cluster, or all
  // singletons); the relative guard absorbs rounding in the products above.
  if (std::abs(denominator) <= 1e-12 * std::max(1.0, max_index)) return 1.0;
  return (index - expected) / denominator;
}

}  // namespace liftgym::agents
