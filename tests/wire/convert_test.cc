#include <gtest/gtest.h>

#include "liftgym/env/registry.h"
#include "liftgym/wire/convert.h"

namespace liftgym::wire {
namespace {

TEST(Convert, ValueRoundTripsEveryKind) {
  Value inner = Value::Dict();
  inner.Set("t", Value::Text("hi")).Set("f", Value::Flag(true));
  Value v = Value::Dict();
  v.Set("tensor", Value::Of(Tensor::FromValues<float>({2, 1}, {1.5f, -2.0f})))
      .Set("number", Value::Number(0.25))
      .Set("integer", Value::Integer(-7))
      .Set("nested", inner)
      .Set("image", Value::Of(Tensor(DType::kUInt8, {4, 3, 3})));
  v1::Value proto;
  ToProto(v, &proto);
  EXPECT_EQ(FromProto(proto, "x"), v);
}

TEST(Convert, SpecRoundTripsForEveryRegisteredEnv) {
  for (const std::string& id : Registry::Builtin().Ids()) {
    const EnvSpec spec = Registry::Builtin().Make(id)->spec();
    v1::EnvSpec proto;
    ToProto(spec, &proto);
    const EnvSpec back = FromProto(proto, "spec");
    EXPECT_EQ(back.observation_space, spec.observation_space) << id;
    EXPECT_EQ(back.action_space, spec.action_space) << id;
    EXPECT_EQ(back.options, spec.options) << id;
    EXPECT_EQ(back.max_episode_steps, spec.max_episode_steps) << id;
  }
}

TEST(Convert, MalformedTensorNamesTheField) {
  v1::Value proto;
  proto.mutable_tensor()->set_dtype(v1::FLOAT32);
  proto.mutable_tensor()->add_shape(3);
  proto.mutable_tensor()->set_data(std::string(5, 'x'));
  try {
    FromProto(proto, "step.action");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(std::string(e.what()),
              "step.action.tensor: tensor data has 5 bytes but float32[3] needs 12");
  }
  proto.mutable_tensor()->set_dtype(v1::DTYPE_UNSPECIFIED);
  EXPECT_THROW(FromProto(proto, "a"), Error);
}

TEST(Convert, DictWithDuplicateOrMissingValuesIsRefused) {
  v1::Dict d;
  d.add_keys("a");
  d.add_keys("a");
  d.add_values()->set_integer(1);
  d.add_values()->set_integer(2);
  EXPECT_THROW(FromProtoDict(d, "make.options"), Error);
  d.add_keys("b");
  EXPECT_THROW(FromProtoDict(d, "make.options"), Error);
}

TEST(Convert, StatusCodesMapBothWays) {
  for (ErrorCode c : {ErrorCode::kInvalidArgument, ErrorCode::kNotFound, ErrorCode::kAborted,
                      ErrorCode::kUnavailable, ErrorCode::kVersionMismatch}) {
    EXPECT_EQ(FromProto(ToProto(c)), c);
  }
  EXPECT_EQ(FromProto(v1::STATUS_CODE_UNSPECIFIED), ErrorCode::kInternal);
}

}  // namespace
}  // namespace liftgym::wire
