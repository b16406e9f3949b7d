// The conformance suite: every registered env id, in-process and through the server, must keep
// the Env contract (dm_env_rpc's compliance suite and Gymnasium's env_checker are the models).
#include <gtest/gtest.h>

#include <cmath>

#include "liftgym/client/client.h"
#include "liftgym/env/registry.h"
#include "support/test_server.h"

namespace liftgym {
namespace {

enum class Transport { kInProcess, kServer };

struct Case {
  std::string env_id;
  Transport transport;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.env_id << (c.transport == Transport::kServer ? " via server" : " in process");
}

std::string CaseName(const ::testing::TestParamInfo<Case>& info) {
  std::string name = info.param.env_id;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name + (info.param.transport == Transport::kServer ? "_server" : "_inprocess");
}

std::vector<Case> AllCases() {
  std::vector<Case> cases;
  for (const auto& id : Registry::Builtin().Ids()) {
    cases.push_back({id, Transport::kInProcess});
    cases.push_back({id, Transport::kServer});
  }
  return cases;
}

class Conformance : public ::testing::TestWithParam<Case> {
 protected:
  static void SetUpTestSuite() { server_ = new testing::TestServer(); }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }

  std::unique_ptr<Env> Make(std::optional<std::uint64_t> seed, const Value& options = Value::Dict()) {
    const Case& c = GetParam();
    if (c.transport == Transport::kInProcess) return Registry::Builtin().Make(c.env_id, options, seed);
    return client::Connection::Connect(server_->endpoint())->Make(c.env_id, options, seed);
  }

  // Every byte of a value: tensors' data, scalars, texts, dict keys.
  static void AppendBytes(const Value& v, std::string& out) {
    out += v.is_tensor() ? std::string(v.tensor().bytes()) : v.DebugString();
    for (std::size_t i = 0; i < v.size(); ++i) {
      out += v.keys()[i] + "=";
      AppendBytes(v.values()[i], out);
    }
  }

  // A bounded episode of sampled actions; returns observations and rewards as bytes.
  static std::string Rollout(Env& env, std::uint64_t seed, int steps) {
    Rng actions(seed);
    std::string trace;
    AppendBytes(env.Reset(seed, Value::Dict()).observation, trace);
    for (int i = 0; i < steps; ++i) {
      const StepResult r = env.Step(env.spec().action_space.Sample(actions));
      trace += "|";
      AppendBytes(r.observation, trace);
      trace.append(reinterpret_cast<const char*>(&r.reward), sizeof r.reward);
      if (r.terminated || r.truncated) {
        trace += "|reset:";
        AppendBytes(env.Reset(std::nullopt, Value::Dict()).observation, trace);
      }
    }
    return trace;
  }

  // Envs whose steps are expensive (a whole primitive per step) cap the suite's step counts
  // with metadata["conformance_steps"].
  int Steps(const Env& env, int wanted) const {
    const Value* cap = env.spec().metadata.Find("conformance_steps");
    return cap ? std::min<int>(wanted, static_cast<int>(cap->integer())) : wanted;
  }

  static testing::TestServer* server_;
};

testing::TestServer* Conformance::server_ = nullptr;

TEST_P(Conformance, SpecIsValid) {
  auto env = Make(1);
  const EnvSpec& spec = env->spec();
  EXPECT_EQ(spec.env_id, GetParam().env_id);
  EXPECT_TRUE(IsValidEnvId(spec.env_id));
  EXPECT_FALSE(spec.description.empty());
  EXPECT_GT(spec.max_episode_steps, 0) << "registered envs declare a time limit";
  EXPECT_GT(spec.control_period_s, 0.0);
  EXPECT_GE(spec.physics_substeps, 1);
  EXPECT_LE(spec.reward_min, spec.reward_max);
  EXPECT_TRUE(spec.options.is_dict());
  EXPECT_TRUE(spec.metadata.is_dict());
  Rng rng(2);
  for (int i = 0; i < 20; ++i) {
    const Value a = spec.action_space.Sample(rng);
    EXPECT_TRUE(spec.action_space.Contains(a)) << spec.action_space.Check(a);
  }
}

TEST_P(Conformance, StepBeforeResetIsRefused) {
  auto env = Make(1);
  Rng rng(3);
  try {
    env->Step(env->spec().action_space.Sample(rng));
    FAIL() << "step before reset must fail";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kFailedPrecondition) << e.what();
  }
}

TEST_P(Conformance, ObservationsRewardsAndInfoStayInsideTheSpec) {
  auto env = Make(4);
  const EnvSpec& spec = env->spec();
  ResetResult first = env->Reset(4, Value::Dict());
  ASSERT_TRUE(spec.observation_space.Contains(first.observation))
      << spec.observation_space.Check(first.observation, "observation");
  EXPECT_TRUE(first.info.is_dict());
  Rng rng(5);
  int episodes = 0;
  const int steps = Steps(*env, 300);
  for (int i = 0; i < steps && episodes < 3; ++i) {
    const StepResult r = env->Step(spec.action_space.Sample(rng));
    ASSERT_TRUE(spec.observation_space.Contains(r.observation))
        << "step " << i << ": " << spec.observation_space.Check(r.observation, "observation");
    ASSERT_TRUE(std::isfinite(r.reward));
    ASSERT_GE(r.reward, spec.reward_min);
    ASSERT_LE(r.reward, spec.reward_max);
    ASSERT_TRUE(r.info.is_dict());
    ASSERT_LE(r.info.At("elapsed_steps").integer(), spec.max_episode_steps);
    if (r.terminated || r.truncated) {
      ++episodes;
      const ResetResult again = env->Reset(std::nullopt, Value::Dict());
      ASSERT_TRUE(spec.observation_space.Contains(again.observation));
    }
  }
}

TEST_P(Conformance, SameSeedAndActionsGiveIdenticalObservations) {
  auto a = Make(11);
  auto b = Make(11);
  EXPECT_EQ(Rollout(*a, 11, Steps(*a, 60)), Rollout(*b, 11, Steps(*b, 60)));
  // Reseeding the same env restarts the same sequence.
  EXPECT_EQ(Rollout(*a, 12, Steps(*a, 30)), Rollout(*b, 12, Steps(*b, 30)));
}

TEST_P(Conformance, DifferentSeedsGiveDifferentStarts) {
  auto env = Make(1);
  const Value o1 = env->Reset(1, Value::Dict()).observation;
  const Value o2 = env->Reset(2, Value::Dict()).observation;
  EXPECT_NE(o1, o2);
}

TEST_P(Conformance, BadActionIsRefusedAndTheEpisodeGoesOn) {
  auto env = Make(6);
  env->Reset(6, Value::Dict());
  for (const Value& bad : {Value::Text("left"), Value::Dict(), Value::Number(std::nan(""))}) {
    try {
      env->Step(bad);
      FAIL() << "action " << bad.DebugString() << " must be refused";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument) << e.what();
      EXPECT_NE(std::string(e.what()).find("action"), std::string::npos) << e.what();
    }
  }
  Rng rng(7);
  EXPECT_NO_THROW(env->Step(env->spec().action_space.Sample(rng)));
}

TEST_P(Conformance, UnknownResetOptionIsRefused) {
  auto env = Make(1);
  Value options = Value::Dict();
  options.Set("no_such_option_anywhere", Value::Integer(1));
  EXPECT_THROW(env->Reset(std::nullopt, options), Error);
  EXPECT_NO_THROW(env->Reset(std::nullopt, Value::Dict()));
}

INSTANTIATE_TEST_SUITE_P(AllEnvs, Conformance, ::testing::ValuesIn(AllCases()), CaseName);

}  // namespace
}  // namespace liftgym
