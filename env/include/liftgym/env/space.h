#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "liftgym/env/rng.h"
#include "liftgym/env/tensor.h"
#include "liftgym/env/value.h"

namespace liftgym {

/// An observation or action space as Gymnasium defines it: Box (inclusive per-element bounds),
/// Discrete (n values from start), MultiDiscrete, MultiBinary, or an ordered Dict of spaces.
/// Mirrors liftgym.v1.Space.
///
/// Value layout: a Box, MultiDiscrete or MultiBinary element is a tensor of the space's dtype and
/// shape; a Discrete element is an integer (a 0-d integer tensor is accepted too); a Dict element
/// is a dict with exactly the space's keys.
class Space {
 public:
  enum class Kind { kBox, kDiscrete, kMultiDiscrete, kMultiBinary, kDict };

  /// Per-element bounds, row-major. Throws kInvalidArgument when sizes disagree, low > high, or
  /// a bound is NaN.
  static Space Box(DType dtype, std::vector<std::int64_t> shape, std::vector<double> low,
                   std::vector<double> high);
  /// The same bounds for every element.
  static Space Box(DType dtype, std::vector<std::int64_t> shape, double low, double high);
  static Space Discrete(std::int64_t n, std::int64_t start = 0);
  static Space MultiDiscrete(std::vector<std::int64_t> nvec, std::vector<std::int64_t> start = {},
                             DType dtype = DType::kInt64);
  static Space MultiBinary(std::vector<std::int64_t> shape);
  static Space Dict(std::vector<std::pair<std::string, Space>> entries);

  Kind kind() const { return kind_; }
  DType dtype() const { return dtype_; }
  const std::vector<std::int64_t>& shape() const { return shape_; }
  const std::vector<double>& low() const { return low_; }
  const std::vector<double>& high() const { return high_; }
  std::int64_t n() const { return n_; }
  std::int64_t start() const { return start_; }
  const std::vector<std::int64_t>& nvec() const { return nvec_; }
  const std::vector<std::int64_t>& starts() const { return starts_; }
  const std::vector<std::string>& keys() const { return keys_; }
  const std::vector<Space>& subspaces() const { return children_; }
  /// The subspace for key; throws kNotFound.
  const Space& At(std::string_view key) const;

  /// Empty when value belongs to the space; otherwise a message naming the first problem, with
  /// the path of the offending element, e.g. "action[1] = nan is not a number".
  std::string Check(const Value& value, std::string_view path = "action") const;
  bool Contains(const Value& value) const { return Check(value).empty(); }
  /// A uniform sample (Gaussian or exponential for unbounded Box axes, as Gymnasium does).
  Value Sample(Rng& rng) const;

  bool operator==(const Space& other) const = default;
  /// "Box(float32, [2], low=[-1, -1], high=[1, 1])".
  std::string DebugString() const;

 private:
  Kind kind_ = Kind::kBox;
  DType dtype_ = DType::kFloat32;
  std::vector<std::int64_t> shape_;
  std::vector<double> low_, high_;  // Box
  std::int64_t n_ = 0, start_ = 0;  // Discrete
  std::vector<std::int64_t> nvec_, starts_;  // MultiDiscrete
  std::vector<std::string> keys_;  // Dict
  std::vector<Space> children_;
};

std::string_view SpaceKindName(Space::Kind kind);

}  // namespace liftgym
