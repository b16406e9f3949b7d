// Checks the fixture env's physics against closed-form mechanics: Coulomb friction on a block
// pushed across a horizontal table by a constant force at its centre of mass.
#include <gtest/gtest.h>

#include <cmath>

#include "liftgym/env/registry.h"

namespace liftgym {
namespace {

constexpr double kG = 9.81;

struct BlockSetup {
  double mass = 1.0;
  double friction = 0.5;
};

std::unique_ptr<Env> MakeBlock(const BlockSetup& s) {
  Value o = Value::Dict();
  o.Set("block_mass", Value::Number(s.mass))
      .Set("friction", Value::Number(s.friction))
      .Set("max_force", Value::Number(50.0))
      .Set("max_episode_steps", Value::Integer(0));
  auto env = Registry::Builtin().Make("BlockPush-v0", o, 1);
  Value reset = Value::Dict();
  reset.Set("block_xy", Value::Of(Tensor::FromValues<double>({2}, {-0.25, 0.0})))
      .Set("goal_xy", Value::Of(Tensor::FromValues<double>({2}, {0.25, 0.0})));
  env->Reset(std::nullopt, reset);
  return env;
}

Value Force(double fx, double fy) {
  return Value::Of(Tensor::FromValues<float>({2}, {static_cast<float>(fx), static_cast<float>(fy)}));
}

std::vector<double> Vec(const StepResult& r, const char* key) {
  return r.info.At(key).tensor().ToDoubles();
}

// Settle on the table first so the measurement starts from rest with contacts established.
StepResult Settle(Env& env) {
  StepResult r;
  for (int i = 0; i < 4; ++i) r = env.Step(Force(0, 0));
  return r;
}

TEST(BlockPushPhysics, TableCarriesTheWeightAtRest) {
  for (double mass : {0.5, 1.0, 3.0}) {
    auto env = MakeBlock({mass, 0.5});
    const StepResult r = Settle(*env);
    const auto f = Vec(r, "table_contact_force");
    EXPECT_NEAR(f[2], mass * kG, 0.02 * mass * kG) << "mass " << mass;
    EXPECT_NEAR(f[0], 0.0, 1e-3);
    EXPECT_NEAR(Vec(r, "block_velocity")[0], 0.0, 1e-3);
  }
}

TEST(BlockPushPhysics, SlidingAccelerationIsCoulomb) {
  // a = (F - mu m g) / m for F above the friction limit. The closed form assumes the block slides
  // flat; pushed at mid-height, the leading edge carries (1/2 + mu h / 2a) of the weight, so
  // the cases keep mu <= 0.5 where the block stays far from rocking (1/2 + mu/2 <= 0.75).
  for (const BlockSetup s : {BlockSetup{1.0, 0.5}, BlockSetup{2.0, 0.3}, BlockSetup{0.5, 0.4}}) {
    auto env = MakeBlock(s);
    const double start_x = Vec(Settle(*env), "block_position")[0];
    const double force = 1.6 * s.friction * s.mass * kG;
    const double steps = 6;  // 0.3 s at the default 0.05 s control period
    StepResult r;
    for (int i = 0; i < steps; ++i) r = env->Step(Force(force, 0));
    const double t = steps * env->spec().control_period_s;
    const double friction_force = s.friction * s.mass * kG;
    const double a = (force - friction_force) / s.mass;
    // Tolerance: friction within 3% of mu m g, propagated to velocity and displacement. Bullet's
    // warm-started solver overshoots sliding friction by about 2.5% when the push tilts the
    // normal load onto the leading edge (mu = 0.8); the closed form assumes none of that.
    const double dv = 0.03 * friction_force / s.mass * t;
    EXPECT_NEAR(Vec(r, "block_velocity")[0], a * t, dv) << "mass " << s.mass << " mu " << s.friction;
    EXPECT_NEAR(Vec(r, "block_position")[0] - start_x, 0.5 * a * t * t, 0.5 * dv * t);
    // The table's friction force opposes the motion with magnitude mu N.
    const auto f = Vec(r, "table_contact_force");
    EXPECT_NEAR(f[0], -friction_force, 0.03 * friction_force);
    EXPECT_NEAR(f[2], s.mass * kG, 0.01 * s.mass * kG);
    EXPECT_LT(std::abs(Vec(r, "block_velocity")[1]), 0.02 * a * t) << "sideways drift";
  }
}

TEST(BlockPushPhysics, ForceBelowStaticFrictionDoesNotMoveTheBlock) {
  const BlockSetup s{1.0, 0.5};
  auto env = MakeBlock(s);
  const double start_x = Vec(Settle(*env), "block_position")[0];
  StepResult r;
  const double force = 0.8 * s.friction * s.mass * kG;
  for (int i = 0; i < 10; ++i) r = env->Step(Force(force, 0));
  EXPECT_NEAR(Vec(r, "block_position")[0], start_x, 1e-3);
  // Static friction balances the push exactly.
  EXPECT_NEAR(Vec(r, "table_contact_force")[0], -force, 0.02 * force);
}

TEST(BlockPushPhysics, DiscreteActionPushesInItsDirection) {
  Value o = Value::Dict();
  o.Set("max_force", Value::Number(15.0));
  auto env = Registry::Builtin().Make("BlockPushDiscrete-v0", o, 3);
  Value reset = Value::Dict();
  reset.Set("block_xy", Value::Of(Tensor::FromValues<double>({2}, {0.0, 0.0})));
  env->Reset(std::nullopt, reset);
  StepResult r;
  for (int i = 0; i < 4; ++i) r = env->Step(Value::Integer(4));  // -y
  const auto v = Vec(r, "block_velocity");
  EXPECT_LT(v[1], -0.1);
  EXPECT_LT(std::abs(v[0]), 0.02 * std::abs(v[1]));
}

TEST(BlockPushPhysics, ReachingTheGoalTerminatesWithSuccess) {
  // PD control on the observation, like an agent. The gain must beat static friction inside the
  // tolerance: Kp * 0.02 m > mu m g = 4.9 N, or the block sticks short of the goal.
  auto env = MakeBlock({1.0, 0.5});
  StepResult r;
  bool done = false;
  for (int i = 0; i < 400 && !done; ++i) {
    const Value obs = i == 0 ? Settle(*env).observation : r.observation;
    const auto o = obs.tensor().ToDoubles();
    const double fx = std::clamp(300.0 * (o[4] - o[0]) - 40.0 * o[2], -50.0, 50.0);
    const double fy = std::clamp(300.0 * (o[5] - o[1]) - 40.0 * o[3], -50.0, 50.0);
    r = env->Step(Force(fx, fy));
    done = r.terminated;
  }
  ASSERT_TRUE(done);
  EXPECT_TRUE(r.info.At("is_success").flag());
  EXPECT_FALSE(r.info.At("fell_off_table").flag());
  EXPECT_LT(r.info.At("distance").number(), 0.02);
}

TEST(BlockPushPhysics, PushingOffTheTableTerminatesWithPenalty) {
  auto env = MakeBlock({1.0, 0.5});
  StepResult r;
  for (int i = 0; i < 100 && !r.terminated; ++i) r = env->Step(Force(-50, 0));
  ASSERT_TRUE(r.terminated);
  EXPECT_TRUE(r.info.At("fell_off_table").flag());
  EXPECT_LT(r.reward, -10.0);
}

TEST(BlockPushPhysics, BadResetOptionsAreRefusedAndTheEpisodeGoesOn) {
  auto env = Registry::Builtin().Make("BlockPush-v0");
  env->Reset(std::nullopt, Value::Dict());
  Value bad = Value::Dict();
  bad.Set("block_xy", Value::Of(Tensor::FromValues<double>({2}, {0.9, 0.0})));
  try {
    env->Reset(std::nullopt, bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("block_xy[0]"), std::string::npos) << e.what();
  }
  Value unknown = Value::Dict();
  unknown.Set("colour", Value::Text("red"));
  EXPECT_THROW(env->Reset(std::nullopt, unknown), Error);
  EXPECT_NO_THROW(env->Step(Force(0, 0)));  // the running episode was not disturbed
  // Integer coordinates are as good as float ones.
  Value ints = Value::Dict();
  ints.Set("block_xy", Value::Of(Tensor::FromValues<std::int64_t>({2}, {0, 0})));
  EXPECT_NO_THROW(env->Reset(std::nullopt, ints));
}

}  // namespace
}  // namespace liftgym
