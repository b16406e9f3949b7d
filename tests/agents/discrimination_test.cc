// Tests for tactile/discrimination.h (Sec. IV-B of shared/papers/tactile-com-exploration.md).
//
// Expected values are hand-computed: adjusted Rand indices of small partitions worked out from
// their contingency tables below; the single-sample KDE equals the Gaussian pdf; the KDE
// integrates to 1 (trapezoid) on its grid; local minima of hand-written sequences, plateaus
// included. Clustering: three groups at the Table II means (0.927, 0.784, 0.346) with 20 trials
// each and sigma 0.01 (seeded std::mt19937_64 owned by the test) give 3 clusters and ARI 1.0;
// two equal kernels at distance d are bimodal exactly when d > 2 h, so groups closer than about
// 2 h merge (the bandwidth's resolution limit).

#include "tactile/discrimination.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace liftgym::agents {
namespace {

constexpr double kH = 0.025;  // the paper's bandwidth

double Trapezoid(const std::vector<double>& x, const std::vector<double>& y) {
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) sum += 0.5 * (y[i] + y[i + 1]) * (x[i + 1] - x[i]);
  return sum;
}

int ClusterCount(const KdeClustering& c) { return static_cast<int>(c.splits.size()) + 1; }

// ---------------------------------------------------------------- adjusted Rand index

TEST(AdjustedRandIndex, IdenticalPartitionsGiveOne) {
  EXPECT_DOUBLE_EQ(AdjustedRandIndex({0, 0, 1, 1, 2, 2}, {0, 0, 1, 1, 2, 2}), 1.0);
  EXPECT_DOUBLE_EQ(AdjustedRandIndex({0, 1, 1, 0, 2}, {0, 1, 1, 0, 2}), 1.0);
}

TEST(AdjustedRandIndex, LabelPermutationsDoNotMatter) {
  // Same partition under other label names.
  EXPECT_DOUBLE_EQ(AdjustedRandIndex({0, 0, 1, 1, 2, 2}, {2, 2, 0, 0, 1, 1}), 1.0);
  EXPECT_DOUBLE_EQ(AdjustedRandIndex({0, 0, 1, 1, 2, 2}, {7, 7, -3, -3, 42, 42}), 1.0);
  // A non-trivial score is unchanged when either side's labels are renamed, and symmetric.
  const std::vector<int> truth = {0, 0, 0, 1, 1, 1};
  const std::vector<int> predicted = {0, 0, 1, 1, 2, 2};
  const double ari = AdjustedRandIndex(truth, predicted);
  EXPECT_DOUBLE_EQ(AdjustedRandIndex({5, 5, 5, 9, 9, 9}, predicted), ari);
  EXPECT_DOUBLE_EQ(AdjustedRandIndex(truth, {2, 2, 0, 0, 1, 1}), ari);
  EXPECT_DOUBLE_EQ(AdjustedRandIndex(predicted, truth), ari);
}

TEST(AdjustedRandIndex, HandComputedExample) {
  // truth {0,0,0,1,1,1} vs predicted {0,0,1,1,2,2}. Contingency table n_ij:
  //              pred 0  pred 1  pred 2 | a_i
  //   truth 0       2       1       0   |  3
  //   truth 1       0       1       2   |  3
  //   b_j           2       2       2   |  n = 6
  // index    = C(2,2) + C(1,2) + C(1,2) + C(2,2) = 1 + 0 + 0 + 1 = 2
  // sum_a    = C(3,2) + C(3,2) = 6;  sum_b = 3 * C(2,2) = 3;  C(6,2) = 15
  // expected = 6 * 3 / 15 = 1.2;  max = (6 + 3) / 2 = 4.5
  // ARI      = (2 - 1.2) / (4.5 - 1.2) = 0.8 / 3.3 = 8 / 33 = 0.242424...
  EXPECT_NEAR(AdjustedRandIndex({0, 0, 0, 1, 1, 1}, {0, 0, 1, 1, 2, 2}), 8.0 / 33.0, 1e-12);
}

TEST(AdjustedRandIndex, HandComputedBelowChance) {
  // truth {0,0,1,1} vs predicted {0,1,0,1}: every cell n_ij = 1, so index = 0;
  // sum_a = sum_b = 2 * C(2,2) = 2; C(4,2) = 6; expected = 4 / 6 = 2/3; max = 2;
  // ARI = (0 - 2/3) / (2 - 2/3) = -1/2.
  EXPECT_NEAR(AdjustedRandIndex({0, 0, 1, 1}, {0, 1, 0, 1}), -0.5, 1e-12);
}

TEST(AdjustedRandIndex, OneClusterAgainstTwo) {
  // truth {0,0,0,0} vs predicted {0,0,1,1}: index = C(2,2) + C(2,2) = 2; sum_a = C(4,2) = 6;
  // sum_b = 2; expected = 6 * 2 / 6 = 2; max = 4; ARI = (2 - 2) / (4 - 2) = 0.
  EXPECT_NEAR(AdjustedRandIndex({0, 0, 0, 0}, {0, 0, 1, 1}), 0.0, 1e-12);
}

TEST(AdjustedRandIndex, DegenerateCasesAreOne) {
  // max == expected: both all in one cluster, both all singletons, fewer than 2 items.
  EXPECT_DOUBLE_EQ(AdjustedRandIndex({3, 3, 3}, {1, 1, 1}), 1.0);
  EXPECT_DOUBLE_EQ(AdjustedRandIndex({0, 1, 2, 3}, {3, 2, 1, 0}), 1.0);
  EXPECT_DOUBLE_EQ(AdjustedRandIndex({4}, {0}), 1.0);
  EXPECT_DOUBLE_EQ(AdjustedRandIndex({}, {}), 1.0);
  // All singletons against one cluster is not degenerate: sum_a = 0 -> expected 0, max = 3,
  // index 0 -> ARI 0.
  EXPECT_NEAR(AdjustedRandIndex({0, 1, 2}, {0, 0, 0}), 0.0, 1e-12);
}

TEST(AdjustedRandIndex, LengthMismatchThrows) {
  EXPECT_THROW(AdjustedRandIndex({0, 1}, {0}), std::invalid_argument);
}

// ---------------------------------------------------------------- KDE

TEST(GaussianKde, SingleSampleIsTheGaussianPdf) {
  const double x0 = 0.6;
  const std::vector<double> d = GaussianKde({x0}, {x0, x0 + kH, x0 - 2.0 * kH}, kH);
  const double peak = 1.0 / (kH * std::sqrt(2.0 * std::numbers::pi));
  ASSERT_EQ(d.size(), 3u);
  EXPECT_NEAR(d[0], peak, 1e-12 * peak);
  EXPECT_NEAR(d[1], peak * std::exp(-0.5), 1e-12 * peak);
  EXPECT_NEAR(d[2], peak * std::exp(-2.0), 1e-12 * peak);
}

TEST(GaussianKde, IsTheMeanOfTheKernels) {
  // Two samples: half of each kernel's pdf.
  const double peak = 1.0 / (kH * std::sqrt(2.0 * std::numbers::pi));
  const std::vector<double> d = GaussianKde({0.3, 0.3 + kH}, {0.3}, kH);
  EXPECT_NEAR(d[0], 0.5 * peak * (1.0 + std::exp(-0.5)), 1e-12 * peak);
}

TEST(GaussianKde, IntegratesToOneOnItsGrid) {
  const std::vector<double> samples = {0.21, 0.25, 0.5, 0.93, 1.0};
  const std::vector<double> grid = KdeGrid(samples, kH);
  const std::vector<double> d = GaussianKde(samples, grid, kH);
  // The grid stops 4 h beyond the extreme samples: the mass lost is at most
  // 2 (1 - Phi(4)) = 6.3e-5.
  EXPECT_NEAR(Trapezoid(grid, d), 1.0, 1e-4);
  // A wider grid captures everything.
  std::vector<double> wider;
  for (double x = -0.5; x <= 1.5; x += 0.0005) wider.push_back(x);
  EXPECT_NEAR(Trapezoid(wider, GaussianKde(samples, wider, kH)), 1.0, 1e-9);
}

TEST(GaussianKde, EmptySamplesGiveZeroDensity) {
  const std::vector<double> d = GaussianKde({}, {0.1, 0.2}, kH);
  EXPECT_EQ(d, (std::vector<double>{0.0, 0.0}));
}

TEST(GaussianKde, RejectsBadBandwidth) {
  EXPECT_THROW(GaussianKde({0.5}, {0.5}, 0.0), std::invalid_argument);
  EXPECT_THROW(GaussianKde({0.5}, {0.5}, -1.0), std::invalid_argument);
  EXPECT_THROW(GaussianKde({0.5}, {0.5}, NAN), std::invalid_argument);
  EXPECT_THROW(ClusterByKde({0.5, NAN}), std::invalid_argument);
}

TEST(KdeGrid, CoversFourBandwidthsBeyondTheDataInFineSteps) {
  const std::vector<double> grid = KdeGrid({0.4, 0.9, 0.2}, kH);
  ASSERT_GE(grid.size(), 2u);
  EXPECT_NEAR(grid.front(), 0.2 - 4.0 * kH, 1e-12);
  EXPECT_GE(grid.back(), 0.9 + 4.0 * kH - 1e-12);
  EXPECT_LT(grid.back(), 0.9 + 4.0 * kH + 0.0005);
  EXPECT_NEAR(grid[1] - grid[0], 0.0005, 1e-12);  // h / 50
  EXPECT_TRUE(KdeGrid({}, kH).empty());
}

// ---------------------------------------------------------------- local minima

TEST(LocalMinima, StrictMinimum) {
  const std::vector<double> x = {0, 1, 2, 3, 4};
  EXPECT_EQ(LocalMinima(x, {3, 2, 1, 2, 3}), (std::vector<double>{2.0}));
  EXPECT_EQ(LocalMinima(x, {1, 3, 1, 3, 1}), (std::vector<double>{2.0}));
}

TEST(LocalMinima, PlateauReportedOnceAtItsMidpoint) {
  const std::vector<double> x = {0, 1, 2, 3, 4, 5};
  // Plateau over indices 1..3 -> midpoint of grid[1] and grid[3].
  EXPECT_EQ(LocalMinima(x, {3, 1, 1, 1, 3, 4}), (std::vector<double>{2.0}));
  // Plateau over indices 1..4 -> 2.5.
  EXPECT_EQ(LocalMinima(x, {3, 1, 1, 1, 1, 3}), (std::vector<double>{2.5}));
  // Values within the relative tolerance count as flat.
  EXPECT_EQ(LocalMinima(x, {3, 1, 1 + 1e-14, 1 - 1e-14, 1, 3}), (std::vector<double>{2.5}));
}

TEST(LocalMinima, ShouldersAndEdgesAreNotMinima) {
  const std::vector<double> x = {0, 1, 2, 3, 4};
  EXPECT_TRUE(LocalMinima(x, {4, 3, 3, 2, 1}).empty());  // fall, flat, fall
  EXPECT_TRUE(LocalMinima(x, {1, 2, 2, 3, 4}).empty());  // rise, flat, rise
  EXPECT_TRUE(LocalMinima(x, {1, 2, 3, 4, 5}).empty());  // minimum at the left end
  EXPECT_TRUE(LocalMinima(x, {5, 4, 1, 1, 1}).empty());  // plateau reaching the right end
  EXPECT_TRUE(LocalMinima(x, {1, 1, 1, 2, 1}).empty());  // plateau at the left end
  EXPECT_TRUE(LocalMinima(x, {2, 2, 2, 2, 2}).empty());  // flat
  EXPECT_TRUE(LocalMinima({0, 1}, {1, 0}).empty());
  EXPECT_THROW(LocalMinima({0, 1, 2}, {1, 0}), std::invalid_argument);
}

// ---------------------------------------------------------------- labels and clustering

TEST(AssignLabels, OrderedByFeatureValue) {
  EXPECT_EQ(AssignLabels({0.9, 0.1, 0.5, 0.3, 0.7}, {0.4, 0.8}), (std::vector<int>{2, 0, 1, 0, 1}));
  // A feature exactly on a split joins the lower cluster.
  EXPECT_EQ(AssignLabels({0.4}, {0.4, 0.8}), (std::vector<int>{0}));
  EXPECT_EQ(AssignLabels({0.1, 0.9}, {}), (std::vector<int>{0, 0}));
  EXPECT_THROW(AssignLabels({0.1}, {0.8, 0.4}), std::invalid_argument);
}

TEST(ClusterByKde, EmptyAndSinglePointGiveOneCluster) {
  const KdeClustering empty = ClusterByKde({});
  EXPECT_TRUE(empty.labels.empty());
  EXPECT_TRUE(empty.splits.empty());
  EXPECT_TRUE(empty.grid.empty());
  EXPECT_TRUE(empty.density.empty());

  const KdeClustering one = ClusterByKde({0.7});
  EXPECT_EQ(one.labels, (std::vector<int>{0}));
  EXPECT_TRUE(one.splits.empty());
  EXPECT_EQ(one.grid.size(), one.density.size());
  EXPECT_FALSE(one.grid.empty());

  const KdeClustering same = ClusterByKde({0.7, 0.7, 0.7});
  EXPECT_EQ(same.labels, (std::vector<int>{0, 0, 0}));
}

TEST(ClusterByKde, TableTwoGroupsGiveThreeClustersAndAriOne) {
  // 20 trials per object around the Table II means, sigma 0.01, in interleaved order.
  const std::vector<double> means = {0.927, 0.784, 0.346};
  std::mt19937_64 rng(20240611);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<double> features;
  std::vector<int> truth;
  for (int trial = 0; trial < 20; ++trial) {
    for (int object = 0; object < 3; ++object) {
      features.push_back(std::clamp(means[object] + noise(rng), 1e-6, 1.0));
      truth.push_back(object);
    }
  }
  const KdeClustering c = ClusterByKde(features, kH);
  ASSERT_EQ(ClusterCount(c), 3);
  EXPECT_DOUBLE_EQ(AdjustedRandIndex(truth, c.labels), 1.0);
  // Cluster 0 is the lowest lambda (object 3, 0.346), cluster 2 the highest (object 1).
  for (std::size_t i = 0; i < features.size(); ++i) EXPECT_EQ(c.labels[i], 2 - truth[i]);
  // The splits lie between the groups.
  EXPECT_GT(c.splits[0], 0.346 + 0.05);
  EXPECT_LT(c.splits[0], 0.784 - 0.05);
  EXPECT_GT(c.splits[1], 0.784 + 0.02);
  EXPECT_LT(c.splits[1], 0.927 - 0.02);
  EXPECT_NEAR(Trapezoid(c.grid, c.density), 1.0, 1e-4);
}

TEST(ClusterByKde, TwoKernelsSplitExactlyBeyondTwoBandwidths) {
  // The mixture of two equal Gaussians at distance d is unimodal for d <= 2 h, bimodal above.
  const double x0 = 0.5;
  EXPECT_EQ(ClusterCount(ClusterByKde({x0, x0 + 1.8 * kH}, kH)), 1);
  EXPECT_EQ(ClusterCount(ClusterByKde({x0, x0 + 1.99 * kH}, kH)), 1);
  const KdeClustering apart = ClusterByKde({x0 + 2.4 * kH, x0}, kH);
  ASSERT_EQ(ClusterCount(apart), 2);
  EXPECT_NEAR(apart.splits[0], x0 + 1.2 * kH, 0.001);  // the symmetric dip is midway
  EXPECT_EQ(apart.labels, (std::vector<int>{1, 0}));
}

TEST(ClusterByKde, GroupsCloserThanTwoBandwidthsMerge) {
  // Two objects whose mean lambdas differ by 1.6 h = 0.04 cannot be told apart at h = 0.025.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<double> features;
  std::vector<int> truth;
  for (int trial = 0; trial < 20; ++trial) {
    for (int object = 0; object < 2; ++object) {
      features.push_back(0.50 + 0.04 * object + noise(rng));
      truth.push_back(object);
    }
  }
  const KdeClustering merged = ClusterByKde(features, kH);
  EXPECT_EQ(ClusterCount(merged), 1);
  EXPECT_NEAR(AdjustedRandIndex(truth, merged.labels), 0.0, 1e-12);
  // A narrower kernel resolves them.
  const KdeClustering resolved = ClusterByKde(features, 0.008);
  EXPECT_EQ(ClusterCount(resolved), 2);
  EXPECT_DOUBLE_EQ(AdjustedRandIndex(truth, resolved.labels), 1.0);
}

TEST(ClusterByKde, UnderflowedGapIsOnePlateauSplit) {
  // 80 bandwidths apart the density underflows to exact zeros between the groups: a plateau,
  // cut once at its midpoint, which lies halfway between the two groups.
  const double h = 0.005;
  const KdeClustering c = ClusterByKde({0.1, 0.101, 0.9, 0.899}, h);
  ASSERT_EQ(ClusterCount(c), 2);
  EXPECT_NEAR(c.splits[0], 0.5, 0.01);
  EXPECT_EQ(c.labels, (std::vector<int>{0, 0, 1, 1}));
  const std::set<int> used(c.labels.begin(), c.labels.end());
  EXPECT_EQ(used.size(), 2u);
}

}  // namespace
}  // namespace liftgym::agents
