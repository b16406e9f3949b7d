#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "liftgym/env/space.h"

namespace liftgym {
namespace {

Value F32(std::vector<float> xs, std::vector<std::int64_t> shape = {}) {
  if (shape.empty()) shape = {static_cast<std::int64_t>(xs.size())};
  return Value::Of(Tensor::FromValues<float>(shape, std::span<const float>(xs)));
}

TEST(Space, BoxAcceptsInclusiveBounds) {
  const Space box = Space::Box(DType::kFloat32, {2}, {-1, -2}, {1, 2});
  EXPECT_TRUE(box.Contains(F32({-1, 2})));
  EXPECT_TRUE(box.Contains(F32({0.5f, 0})));
}

TEST(Space, BoxFloat32BoundsMatchFloat32Values) {
  // -0.1 is not representable; a float32 value of -0.1f must still be inside [-0.1, 0.1].
  const Space box = Space::Box(DType::kFloat32, {1}, -0.1, 0.1);
  EXPECT_TRUE(box.Contains(F32({-0.1f})));
  EXPECT_TRUE(box.Contains(F32({0.1f})));
}

TEST(Space, BoxRefusalsNameTheProblem) {
  const Space box = Space::Box(DType::kFloat32, {2}, -1, 1);
  EXPECT_EQ(box.Check(F32({0, 1.5f})), "action[1] = 1.5 is above the upper bound 1");
  EXPECT_EQ(box.Check(F32({-3, 0})), "action[0] = -3 is below the lower bound -1");
  EXPECT_EQ(box.Check(F32({std::nanf(""), 0})), "action[0] is NaN");
  EXPECT_EQ(box.Check(F32({0, std::numeric_limits<float>::infinity()})),
            "action[1] = inf is not finite");
  EXPECT_EQ(box.Check(F32({0, 0, 0})), "action: expected shape [2], got [3]");
  EXPECT_EQ(box.Check(Value::Of(Tensor::FromValues<double>({2}, {0, 0}))),
            "action: expected dtype float32, got float64");
  EXPECT_EQ(box.Check(Value::Integer(1)), "action: expected a float32[2] tensor, got an integer");
}

TEST(Space, BoxIndexesMultiDimensionalElements) {
  const Space box = Space::Box(DType::kFloat32, {2, 3}, 0, 1);
  EXPECT_EQ(box.Check(F32({0, 0, 0, 0, 0, 2}, {2, 3})), "action[1, 2] = 2 is above the upper bound 1");
}

TEST(Space, BoxRefusesBadBounds) {
  EXPECT_THROW(Space::Box(DType::kFloat32, {2}, {0, 0}, {1}), Error);
  EXPECT_THROW(Space::Box(DType::kFloat32, {1}, {2}, {1}), Error);
  EXPECT_THROW(Space::Box(DType::kFloat32, {1}, {std::nan("")}, {1}), Error);
}

TEST(Space, DiscreteRangeFromStart) {
  const Space d = Space::Discrete(3, -1);
  EXPECT_TRUE(d.Contains(Value::Integer(-1)));
  EXPECT_TRUE(d.Contains(Value::Integer(1)));
  EXPECT_EQ(d.Check(Value::Integer(2)), "action = 2 is outside Discrete values -1..1");
  EXPECT_TRUE(d.Contains(Value::Of(Tensor::Scalar<std::int64_t>(0))));
  EXPECT_FALSE(d.Contains(Value::Number(0.0)));
  EXPECT_THROW(Space::Discrete(0), Error);
}

TEST(Space, MultiDiscreteAndMultiBinary) {
  const Space md = Space::MultiDiscrete({2, 3}, {0, 1});
  EXPECT_TRUE(md.Contains(Value::Of(Tensor::FromValues<std::int64_t>({2}, {1, 3}))));
  EXPECT_FALSE(md.Contains(Value::Of(Tensor::FromValues<std::int64_t>({2}, {1, 0}))));
  const Space mb = Space::MultiBinary({3});
  EXPECT_TRUE(mb.Contains(Value::Of(Tensor::FromValues<std::int8_t>({3}, {0, 1, 1}))));
  EXPECT_EQ(mb.Check(Value::Of(Tensor::FromValues<std::int8_t>({3}, {0, 2, 1}))),
            "action[1] = 2 is not 0 or 1");
}

TEST(Space, DictChecksKeysAndNestedPaths) {
  const Space s = Space::Dict({{"force", Space::Box(DType::kFloat32, {1}, -1, 1)},
                               {"mode", Space::Discrete(2)}});
  Value v = Value::Dict();
  v.Set("force", F32({0.5f})).Set("mode", Value::Integer(1));
  EXPECT_TRUE(s.Contains(v));
  Value missing = Value::Dict();
  missing.Set("force", F32({0.5f}));
  EXPECT_EQ(s.Check(missing), "action: missing key 'mode'");
  Value extra = v;
  extra.Set("zzz", Value::Integer(0));
  EXPECT_EQ(s.Check(extra), "action: unknown key 'zzz'");
  Value bad = v;
  bad.Set("force", F32({5}));
  EXPECT_EQ(s.Check(bad), "action.force[0] = 5 is above the upper bound 1");
  EXPECT_THROW(Space::Dict({{"a", Space::Discrete(2)}, {"a", Space::Discrete(2)}}), Error);
}

TEST(Space, SamplesAreInsideTheirSpaceAndSeeded) {
  const double inf = std::numeric_limits<double>::infinity();
  const Space s = Space::Dict(
      {{"box", Space::Box(DType::kFloat32, {4}, {-1, 0, -inf, -inf}, {1, 0, inf, 3})},
       {"ibox", Space::Box(DType::kInt32, {2}, -5, 5)},
       {"d", Space::Discrete(4, 10)},
       {"md", Space::MultiDiscrete({3, 5})},
       {"mb", Space::MultiBinary({2, 2})}});
  Rng a(3), b(3);
  for (int i = 0; i < 500; ++i) {
    const Value x = s.Sample(a);
    ASSERT_TRUE(s.Contains(x)) << s.Check(x);
    ASSERT_EQ(x, s.Sample(b));
  }
}

}  // namespace
}  // namespace liftgym
