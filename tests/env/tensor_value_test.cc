#include <gtest/gtest.h>

#include <cmath>

#include "liftgym/env/rng.h"
#include "liftgym/env/tensor.h"
#include "liftgym/env/value.h"

namespace liftgym {
namespace {

TEST(Tensor, PacksRowMajorLittleEndian) {
  const Tensor t = Tensor::FromValues<std::int32_t>({2, 2}, {1, 2, 3, 0x01020304});
  ASSERT_EQ(t.bytes().size(), 16u);
  // element [1][1] is the last four bytes, least significant first
  EXPECT_EQ(static_cast<unsigned char>(t.bytes()[12]), 0x04);
  EXPECT_EQ(static_cast<unsigned char>(t.bytes()[15]), 0x01);
  EXPECT_EQ(t.AsDouble(1), 2.0);
}

TEST(Tensor, FromBytesRefusesWrongByteCount) {
  try {
    Tensor::FromBytes(DType::kFloat32, {3}, std::string(8, '\0'));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("8 bytes"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("needs 12"), std::string::npos) << e.what();
  }
}

TEST(Tensor, RefusesNegativeAndOverflowingShapes) {
  EXPECT_THROW(Tensor(DType::kFloat64, {-1}), Error);
  EXPECT_THROW(Tensor(DType::kFloat64, {1 << 30, 1 << 30, 1 << 30}), Error);
}

TEST(Tensor, TypedAccessChecksDType) {
  Tensor t(DType::kFloat32, {2});
  EXPECT_THROW(t.values<double>(), Error);
  t.mutable_values<float>()[1] = 2.5f;
  EXPECT_EQ(t.values<float>()[1], 2.5f);
  EXPECT_EQ(t.TypeString(), "float32[2]");
}

TEST(Value, DictKeepsInsertionOrderAndReplacesInPlace) {
  Value d = Value::Dict();
  d.Set("b", Value::Integer(1)).Set("a", Value::Number(2.0)).Set("b", Value::Text("x"));
  ASSERT_EQ(d.keys(), (std::vector<std::string>{"b", "a"}));
  EXPECT_EQ(d.At("b").text(), "x");
  EXPECT_EQ(d.Find("zz"), nullptr);
  EXPECT_THROW(d.At("zz"), Error);
}

TEST(Value, WrongKindAccessNamesBothKinds) {
  const Value v = Value::Text("hello");
  try {
    (void)v.number();
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "expected a number value, got a text");
  }
  EXPECT_EQ(Value::Integer(3).number(), 3.0);  // integers widen to numbers
}

TEST(Rng, SameSeedSameSequence) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const double x = a.Uniform(-1, 1);
    EXPECT_EQ(x, b.Uniform(-1, 1));
    if (i == 0) {
      EXPECT_NE(x, c.Uniform(-1, 1));
    }
  }
}

TEST(Rng, Mt19937_64ReferenceValue) {
  // The C++ standard fixes the 10000th output of a default-seeded mt19937_64.
  Rng r(5489u);
  std::uint64_t x = 0;
  for (int i = 0; i < 10000; ++i) x = r.NextU64();
  EXPECT_EQ(x, 9981545732273789042ull);
}

TEST(Rng, UniformIntCoversRangeEvenly) {
  Rng r(7);
  int counts[6] = {};
  const int n = 60000;
  for (int i = 0; i < n; ++i) ++counts[r.UniformInt(-2, 3) + 2];
  for (int c : counts) EXPECT_NEAR(c, n / 6, 5 * std::sqrt(n / 6.0));  // 5 sigma
}

TEST(Rng, NormalHasUnitMoments) {
  Rng r(11);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.Normal(0, 1);
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
}

}  // namespace
}  // namespace liftgym
