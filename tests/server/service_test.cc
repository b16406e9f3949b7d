// The request service without sockets: every kind of bad input gets a status naming the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "liftgym/server/service.h"
#include "liftgym/wire/convert.h"

namespace liftgym::server {
namespace {

class ServiceTest : public ::testing::Test {
 protected:
  ServiceTest() : service_(ServiceOptions{}, nullptr, nullptr), session_("test") {}

  v1::Response Call(const v1::Request& request) {
    v1::Response response;
    EXPECT_TRUE(response.ParseFromString(service_.HandleBytes(session_, request.SerializeAsString())));
    EXPECT_EQ(response.request_id(), request.request_id());
    return response;
  }

  std::uint64_t Make(const std::string& id = "BlockPush-v0", std::uint64_t seed = 5) {
    v1::Request r;
    r.set_request_id(1);
    r.mutable_make()->set_env_id(id);
    r.mutable_make()->set_seed(seed);
    const v1::Response resp = Call(r);
    EXPECT_EQ(resp.status().code(), v1::OK) << resp.status().message();
    return resp.make().handle();
  }

  v1::Response Reset(std::uint64_t handle) {
    v1::Request r;
    r.set_request_id(2);
    r.mutable_reset()->set_handle(handle);
    return Call(r);
  }

  v1::Response Step(std::uint64_t handle, const Value& action) {
    v1::Request r;
    r.set_request_id(3);
    r.mutable_step()->set_handle(handle);
    wire::ToProto(action, r.mutable_step()->mutable_action());
    return Call(r);
  }

  static Value Force(float x, float y) { return Value::Of(Tensor::FromValues<float>({2}, {x, y})); }

  void ExpectError(const v1::Response& r, v1::StatusCode code, const std::string& fragment) {
    EXPECT_EQ(r.status().code(), code) << r.status().message();
    EXPECT_NE(r.status().message().find(fragment), std::string::npos)
        << "message '" << r.status().message() << "' lacks '" << fragment << "'";
    EXPECT_EQ(r.payload_case(), v1::Response::PAYLOAD_NOT_SET);
  }

  Service service_;
  Session session_;
};

TEST_F(ServiceTest, BytesThatDoNotParse) {
  v1::Response r;
  ASSERT_TRUE(r.ParseFromString(service_.HandleBytes(session_, "\xff\xff\xff garbage")));
  ExpectError(r, v1::INVALID_ARGUMENT, "does not parse as a liftgym.v1.Request");
}

TEST_F(ServiceTest, EmptyMessageAndMissingPayload) {
  v1::Response r;
  ASSERT_TRUE(r.ParseFromString(service_.HandleBytes(session_, "")));
  ExpectError(r, v1::INVALID_ARGUMENT, "empty message");
  v1::Request no_payload;
  no_payload.set_request_id(9);
  ExpectError(Call(no_payload), v1::INVALID_ARGUMENT, "no payload");
}

TEST_F(ServiceTest, MessageOverTheCap) {
  Service small(ServiceOptions{.max_message_bytes = 100}, nullptr, nullptr);
  v1::Response r;
  ASSERT_TRUE(r.ParseFromString(small.HandleBytes(session_, std::string(101, 'x'))));
  ExpectError(r, v1::RESOURCE_EXHAUSTED, "101 bytes exceeds the server's cap of 100 bytes");
}

TEST_F(ServiceTest, HandshakeRefusesOtherMajorVersion) {
  v1::Request r;
  r.set_request_id(4);
  r.mutable_handshake()->set_protocol_major(2);
  ExpectError(Call(r), v1::VERSION_MISMATCH, "client speaks liftgym protocol 2.0 but this server speaks 1.0");
  r.mutable_handshake()->set_protocol_major(1);
  r.mutable_handshake()->set_protocol_minor(7);  // a newer minor is fine
  const v1::Response ok = Call(r);
  EXPECT_EQ(ok.status().code(), v1::OK);
  EXPECT_EQ(ok.handshake().protocol_major(), 1u);
}

TEST_F(ServiceTest, UnknownEnvId) {
  v1::Request r;
  r.mutable_make()->set_env_id("NoSuchEnv-v0");
  ExpectError(Call(r), v1::NOT_FOUND, "unknown env id 'NoSuchEnv-v0'");
}

TEST_F(ServiceTest, OptionsOfWrongType) {
  v1::Request r;
  r.mutable_make()->set_env_id("BlockPush-v0");
  r.mutable_make()->mutable_options()->add_keys("block_mass");
  r.mutable_make()->mutable_options()->add_values()->set_text("heavy");
  ExpectError(Call(r), v1::INVALID_ARGUMENT,
              "BlockPush-v0 option 'block_mass' must be a number, got a text");
}

TEST_F(ServiceTest, UnknownAndClosedHandle) {
  ExpectError(Reset(12345), v1::NOT_FOUND, "reset.handle = 12345 is not an open env");
  const std::uint64_t h = Make();
  v1::Request close;
  close.mutable_close()->add_handles(h);
  EXPECT_EQ(Call(close).status().code(), v1::OK);
  ExpectError(Step(h, Force(0, 0)), v1::NOT_FOUND, "step.handle = " + std::to_string(h));
  ExpectError(Call(close), v1::NOT_FOUND, "close.handles[0]");
}

TEST_F(ServiceTest, StepBeforeResetAndAfterTermination) {
  const std::uint64_t h = Make();
  ExpectError(Step(h, Force(0, 0)), v1::FAILED_PRECONDITION, "step before reset");
  ASSERT_EQ(Reset(h).status().code(), v1::OK);
  v1::Response r;
  for (int i = 0; i < 200; ++i) {  // full force toward -x pushes the block off the table
    r = Step(h, Force(-20, 0));
    ASSERT_EQ(r.status().code(), v1::OK) << r.status().message();
    if (r.step().terminated()) break;
  }
  ASSERT_TRUE(r.step().terminated());
  ExpectError(Step(h, Force(0, 0)), v1::FAILED_PRECONDITION, "after the episode terminated");
}

TEST_F(ServiceTest, ActionsOfWrongKindShapeDTypeBoundsNaNInf) {
  const std::uint64_t h = Make();
  ASSERT_EQ(Reset(h).status().code(), v1::OK);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  ExpectError(Step(h, Value::Integer(1)), v1::INVALID_ARGUMENT, "expected a float32[2] tensor");
  ExpectError(Step(h, Value::Of(Tensor::FromValues<float>({3}, {0, 0, 0}))), v1::INVALID_ARGUMENT,
              "expected shape [2], got [3]");
  ExpectError(Step(h, Value::Of(Tensor::FromValues<double>({2}, {0, 0}))), v1::INVALID_ARGUMENT,
              "expected dtype float32, got float64");
  ExpectError(Step(h, Force(25, 0)), v1::INVALID_ARGUMENT, "action[0] = 25 is above the upper bound 20");
  ExpectError(Step(h, Force(0, nan)), v1::INVALID_ARGUMENT, "action[1] is NaN");
  ExpectError(Step(h, Force(-inf, 0)), v1::INVALID_ARGUMENT, "action[0] = -inf is not finite");
  // A raw tensor whose bytes do not fit its shape.
  v1::Request raw;
  raw.mutable_step()->set_handle(h);
  auto* t = raw.mutable_step()->mutable_action()->mutable_tensor();
  t->set_dtype(v1::FLOAT32);
  t->add_shape(2);
  t->set_data("abc");
  ExpectError(Call(raw), v1::INVALID_ARGUMENT, "step.action.tensor: tensor data has 3 bytes");
  v1::Request missing;
  missing.mutable_step()->set_handle(h);
  ExpectError(Call(missing), v1::INVALID_ARGUMENT, "step.action is missing");
  // The episode is untouched: a good action still steps.
  EXPECT_EQ(Step(h, Force(1, 1)).status().code(), v1::OK);
}

TEST_F(ServiceTest, BatchItemsFailIndependently) {
  const std::uint64_t a = Make(), b = Make();
  v1::Request reset;
  reset.mutable_batch_reset()->add_resets()->set_handle(a);
  reset.mutable_batch_reset()->add_resets()->set_handle(b);
  ASSERT_EQ(Call(reset).status().code(), v1::OK);
  v1::Request r;
  auto* s0 = r.mutable_batch_step()->add_steps();
  s0->set_handle(a);
  wire::ToProto(Force(1, 0), s0->mutable_action());
  auto* s1 = r.mutable_batch_step()->add_steps();
  s1->set_handle(b);
  wire::ToProto(Force(99, 0), s1->mutable_action());
  const v1::Response resp = Call(r);
  ASSERT_EQ(resp.status().code(), v1::OK);
  ASSERT_EQ(resp.batch_step().items_size(), 2);
  EXPECT_EQ(resp.batch_step().items(0).status().code(), v1::OK);
  EXPECT_EQ(resp.batch_step().items(1).status().code(), v1::INVALID_ARGUMENT);
  EXPECT_NE(resp.batch_step().items(1).status().message().find("above the upper bound"), std::string::npos);

  s1->set_handle(a);  // the same env twice in one batch
  ExpectError(Call(r), v1::INVALID_ARGUMENT, "appears twice in one batch");
}

TEST_F(ServiceTest, SameStepAutoresetReturnsFinalObservation) {
  v1::Request make;
  make.mutable_make()->set_env_id("BlockPush-v0");
  make.mutable_make()->set_seed(1);
  make.mutable_make()->set_reset(true);
  make.mutable_make()->mutable_options()->add_keys("max_episode_steps");
  make.mutable_make()->mutable_options()->add_values()->set_integer(2);
  const v1::Response made = Call(make);
  ASSERT_EQ(made.status().code(), v1::OK) << made.status().message();
  ASSERT_TRUE(made.make().has_reset());  // make with reset returns the first observation
  v1::Request r;
  r.mutable_batch_step()->set_autoreset(v1::SAME_STEP);
  auto* s = r.mutable_batch_step()->add_steps();
  s->set_handle(made.make().handle());
  wire::ToProto(Force(0, 0), s->mutable_action());
  EXPECT_FALSE(Call(r).batch_step().items(0).result().truncated());
  const v1::Response second = Call(r);
  const auto& item = second.batch_step().items(0);
  ASSERT_EQ(item.status().code(), v1::OK) << item.status().message();
  EXPECT_TRUE(item.result().truncated());
  const Value info = wire::FromProtoDict(item.result().info(), "info");
  ASSERT_TRUE(info.Contains("final_obs"));
  EXPECT_EQ(info.At("final_info").At("elapsed_steps").integer(), 2);
  // The env was reset: it steps again without an explicit reset.
  EXPECT_EQ(Call(r).batch_step().items(0).status().code(), v1::OK);
}

TEST_F(ServiceTest, SessionEnvLimit) {
  Service limited(ServiceOptions{.max_envs_per_session = 2}, nullptr, nullptr);
  Session session("limited");
  v1::Request r;
  r.mutable_make()->set_env_id("BlockPush-v0");
  v1::Response resp;
  for (int i = 0; i < 3; ++i) resp.ParseFromString(limited.HandleBytes(session, r.SerializeAsString()));
  ExpectError(resp, v1::RESOURCE_EXHAUSTED, "already holds 2 envs");
}

}  // namespace
}  // namespace liftgym::server
