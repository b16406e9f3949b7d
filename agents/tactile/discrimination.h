// CoM-based object discrimination (Sec. IV-B of shared/papers/tactile-com-exploration.md): the
// robot explores each object many times, every trial yields a CoM feature lambda_x in (0, 1];
// the 1D set of features is smoothed by a Gaussian kernel density estimate (bandwidth 0.025 in
// the paper), cut at the local minima of the density, and the resulting partition is scored
// against the true object labels with the adjusted Rand index (paper: 3 clusters, ARI 1.0; Table
// II means 0.927, 0.784, 0.346; Fig. 9).
//
// Include as "tactile/discrimination.h" with <project>/agents on the include path. Pure C++20
// standard library, no dependency on the env layer.
//
// Errors: std::invalid_argument for a bandwidth that is not finite and positive, non-finite
// features or grid values, grid/density of different sizes, unsorted splits, and label vectors of
// different lengths.
#pragma once

#include <vector>

namespace liftgym::agents {

/// The outcome of ClusterByKde.
struct KdeClustering {
  /// One label per input feature, in input order. Clusters are numbered by feature value:
  /// cluster 0 holds the lowest lambda, cluster k the features between splits[k-1] and
  /// splits[k]. The number of clusters is splits.size() + 1 (one cluster for <= 1 feature).
  std::vector<int> labels;
  /// Ascending cut positions (local minima of the density), each with features on both sides.
  std::vector<double> splits;
  /// The evaluation grid (ascending, evenly spaced) and the normalised density on it; empty
  /// for an empty input. Kept for plotting (Fig. 9).
  std::vector<double> grid, density;
};

/// Clusters 1D features by cutting their Gaussian KDE (KdeGrid, GaussianKde) at its local
/// minima (LocalMinima) and labelling by AssignLabels. An empty input gives no labels, no
/// splits and an empty grid (one cluster, vacuously); a single feature, or several equal ones,
/// give one cluster (label 0). A minimum with no feature between it and the previous kept split,
/// or none above it, is dropped, so that every cluster index 0..splits.size() is used.
KdeClustering ClusterByKde(const std::vector<double>& features, double bandwidth = 0.025);

/// Hubert & Arabie's (1985) adjusted Rand index of two partitions of the same items, given as
/// label vectors (arbitrary int labels; only equality matters, so permuting the label names does
/// not change the result). From the contingency table n_ij with row sums a_i, column sums b_j
/// and n items:
///   index    = sum_ij C(n_ij, 2)
///   expected = [sum_i C(a_i, 2)] [sum_j C(b_j, 2)] / C(n, 2)
///   max      = ([sum_i C(a_i, 2)] + [sum_j C(b_j, 2)]) / 2
///   ARI      = (index - expected) / (max - expected)
/// 1 for identical partitions, about 0 for chance agreement, negative when the agreement is
/// below chance.
/// Degenerate case: max == expected happens only when n < 2, or both partitions put everything
/// into one cluster, or both put every item into its own cluster, i.e. exactly when the two
/// partitions are identical and trivial; the ARI is then defined as 1.0 (as in scikit-learn).
/// Two empty vectors give 1.0. Throws std::invalid_argument when the lengths differ.
double AdjustedRandIndex(const std::vector<int>& truth, const std::vector<int>& predicted);

/// Normalised Gaussian KDE of `samples` evaluated at each grid point:
///   density(x) = 1 / (n h sqrt(2 pi)) * sum_i exp(-(x - s_i)^2 / (2 h^2)),
/// which integrates to 1 over the real line. `grid` need not be sorted. Empty samples give an
/// all-zero density (no mass to spread).
std::vector<double> GaussianKde(const std::vector<double>& samples, const std::vector<double>& grid,
                                double bandwidth);

/// The evenly spaced evaluation grid ClusterByKde uses: from min(features) - 4 h to at least
/// max(features) + 4 h in steps of `step` (step <= 0 means h / 50, i.e. 0.0005 for h = 0.025).
/// Beyond 4 h from every sample the density is below 3.4e-4 of a single kernel's peak, so no
/// split can be lost outside the grid. The step is enlarged if needed to keep the grid at most
/// 1,000,001 points (only for feature spreads far beyond (0, 1]). Empty features give an empty
/// grid.
std::vector<double> KdeGrid(const std::vector<double>& features, double bandwidth,
                            double step = 0.0);

/// Interior local minima of a sampled density, returned as grid positions (ascending when the
/// grid is ascending; the grid must be ascending for the result to be meaningful).
/// Two neighbouring values count as equal when they differ by at most
/// relative_tolerance * max(density) (this also absorbs floating-point noise and the exact
/// zeros of an underflowed density between far-apart groups). A minimum is a stretch where the
/// density falls, then stays flat (possibly for zero steps), then rises:
///  - a strict minimum at index i is reported at grid[i];
///  - a flat plateau between a fall and a rise is reported once, at the midpoint of the
///    plateau's first and last grid points;
///  - shoulders (fall, flat, fall) and flat or falling runs that reach either end of the grid
///    are not minima.
/// Fewer than 3 points give no minima.
std::vector<double> LocalMinima(const std::vector<double>& grid, const std::vector<double>& density,
                                double relative_tolerance = 1e-12);

/// Labels each feature by the number of splits strictly below it, so cluster 0 holds the
/// lowest values and a feature exactly on a split joins the lower cluster. `splits` must be
/// ascending.
std::vector<int> AssignLabels(const std::vector<double>& features,
                              const std::vector<double>& splits);

}  // namespace liftgym::agents
