#include <gtest/gtest.h>

#include "liftgym/env/checked_env.h"
#include "liftgym/env/options.h"
#include "liftgym/env/registry.h"

namespace liftgym {
namespace {

// A counter env: observation = number of steps since reset; terminates when the action is 1.
class CounterEnv final : public Env {
 public:
  explicit CounterEnv(const EnvConfig& config) {
    spec_.env_id = config.env_id;
    spec_.observation_space = Space::Box(DType::kInt64, {1}, 0, 1e9);
    spec_.action_space = Space::Discrete(3);
    spec_.options = config.options;
    fail_on_ = OptionInteger(config.options, "fail_on");
  }
  const EnvSpec& spec() const override { return spec_; }
  ResetResult Reset(std::optional<std::uint64_t>, const Value&) override {
    count_ = 0;
    return {Obs(), Value::Dict()};
  }
  StepResult Step(const Value& action) override {
    if (action.integer() == fail_on_) Fail(ErrorCode::kAborted, "simulated safety stop");
    ++count_;
    StepResult r;
    r.observation = Obs();
    r.terminated = action.integer() == 1;
    return r;
  }

 private:
  Value Obs() const { return Value::Of(Tensor::FromValues<std::int64_t>({1}, {count_})); }
  EnvSpec spec_;
  std::int64_t count_ = 0;
  std::int64_t fail_on_ = -1;
};

Registry CounterRegistry() {
  Registry r;
  Value defaults = Value::Dict();
  defaults.Set("fail_on", Value::Integer(2)).Set("gain", Value::Number(1.0));
  r.Register({"Counter-v0", "counts steps", 3, defaults,
              [](const EnvConfig& c) { return std::make_unique<CounterEnv>(c); }});
  return r;
}

std::string ErrorOf(const std::function<void()>& fn, ErrorCode expected) {
  try {
    fn();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), expected) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected an error";
  return "";
}

TEST(EnvId, VersionedForm) {
  EXPECT_TRUE(IsValidEnvId("BlockPush-v0"));
  EXPECT_TRUE(IsValidEnvId("liftgym/TactileCell-v12"));
  EXPECT_FALSE(IsValidEnvId("BlockPush"));
  EXPECT_FALSE(IsValidEnvId("BlockPush-v"));
  EXPECT_FALSE(IsValidEnvId("-v0"));
  EXPECT_FALSE(IsValidEnvId("Block Push-v0"));
  EXPECT_FALSE(IsValidEnvId("0Block-v0"));
}

TEST(Registry, RefusesDuplicatesAndBadIds) {
  Registry r = CounterRegistry();
  EXPECT_THROW(r.Register({"Counter-v0", "", 0, Value::Dict(),
                           [](const EnvConfig& c) { return std::make_unique<CounterEnv>(c); }}),
               Error);
  EXPECT_THROW(r.Register({"counter", "", 0, Value::Dict(),
                           [](const EnvConfig& c) { return std::make_unique<CounterEnv>(c); }}),
               Error);
}

TEST(Registry, UnknownIdListsKnownOnes) {
  const Registry r = CounterRegistry();
  const std::string msg = ErrorOf([&] { r.Make("Nope-v0"); }, ErrorCode::kNotFound);
  EXPECT_NE(msg.find("'Nope-v0'"), std::string::npos);
  EXPECT_NE(msg.find("Counter-v0"), std::string::npos);
}

TEST(Registry, OptionsOfWrongTypeOrUnknownAreRefused) {
  const Registry r = CounterRegistry();
  Value bad = Value::Dict();
  bad.Set("fail_on", Value::Text("two"));
  EXPECT_EQ(ErrorOf([&] { r.Make("Counter-v0", bad); }, ErrorCode::kInvalidArgument),
            "Counter-v0 option 'fail_on' must be an integer, got a text");
  Value unknown = Value::Dict();
  unknown.Set("colour", Value::Text("red"));
  EXPECT_EQ(ErrorOf([&] { r.Make("Counter-v0", unknown); }, ErrorCode::kInvalidArgument),
            "Counter-v0 option 'colour' is unknown; known: fail_on, gain, max_episode_steps");
  Value widened = Value::Dict();
  widened.Set("gain", Value::Integer(2));  // an integer is fine where a number is expected
  EXPECT_EQ(r.Make("Counter-v0", widened)->spec().options.At("gain").number(), 2.0);
}

TEST(CheckedEnv, StepBeforeResetIsRefused) {
  auto env = CounterRegistry().Make("Counter-v0");
  EXPECT_EQ(ErrorOf([&] { env->Step(Value::Integer(0)); }, ErrorCode::kFailedPrecondition),
            "step before reset: call reset first");
}

TEST(CheckedEnv, BadActionIsRefusedAndEpisodeContinues) {
  auto env = CounterRegistry().Make("Counter-v0");
  env->Reset(std::nullopt, Value::Dict());
  EXPECT_EQ(ErrorOf([&] { env->Step(Value::Integer(7)); }, ErrorCode::kInvalidArgument),
            "action = 7 is outside Discrete values 0..2");
  const StepResult r = env->Step(Value::Integer(0));
  EXPECT_EQ(r.observation.tensor().values<std::int64_t>()[0], 1);
}

TEST(CheckedEnv, TerminationRequiresReset) {
  auto env = CounterRegistry().Make("Counter-v0");
  env->Reset(std::nullopt, Value::Dict());
  EXPECT_TRUE(env->Step(Value::Integer(1)).terminated);
  const std::string msg =
      ErrorOf([&] { env->Step(Value::Integer(0)); }, ErrorCode::kFailedPrecondition);
  EXPECT_NE(msg.find("terminated at step 1"), std::string::npos) << msg;
  env->Reset(std::nullopt, Value::Dict());
  EXPECT_FALSE(env->Step(Value::Integer(0)).terminated);
}

TEST(CheckedEnv, TimeLimitTruncatesAndCanBeOverridden) {
  auto env = CounterRegistry().Make("Counter-v0");
  EXPECT_EQ(env->spec().max_episode_steps, 3);
  env->Reset(std::nullopt, Value::Dict());
  EXPECT_FALSE(env->Step(Value::Integer(0)).truncated);
  EXPECT_FALSE(env->Step(Value::Integer(0)).truncated);
  const StepResult last = env->Step(Value::Integer(0));
  EXPECT_TRUE(last.truncated);
  EXPECT_EQ(last.info.At("elapsed_steps").integer(), 3);
  EXPECT_THROW(env->Step(Value::Integer(0)), Error);

  Value opts = Value::Dict();
  opts.Set("max_episode_steps", Value::Integer(0));
  auto unlimited = CounterRegistry().Make("Counter-v0", opts);
  unlimited->Reset(std::nullopt, Value::Dict());
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(unlimited->Step(Value::Integer(0)).truncated);
}

TEST(CheckedEnv, BackendErrorEndsTheEpisode) {
  auto env = CounterRegistry().Make("Counter-v0");
  env->Reset(std::nullopt, Value::Dict());
  EXPECT_EQ(ErrorOf([&] { env->Step(Value::Integer(2)); }, ErrorCode::kAborted),
            "simulated safety stop");
  ErrorOf([&] { env->Step(Value::Integer(0)); }, ErrorCode::kFailedPrecondition);
  env->Reset(std::nullopt, Value::Dict());
  EXPECT_NO_THROW(env->Step(Value::Integer(0)));
}

TEST(CheckedEnv, ClosedEnvRefusesCalls) {
  auto env = CounterRegistry().Make("Counter-v0");
  env->Close();
  ErrorOf([&] { env->Reset(std::nullopt, Value::Dict()); }, ErrorCode::kFailedPrecondition);
}

}  // namespace
}  // namespace liftgym
