// push_agent: drives BlockPush-v0 to its goal with proportional-derivative control on the
// observation, printing every step. A client like any external one: it talks to a liftgym
// server at --endpoint, or runs the env in-process with --endpoint local.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "liftgym/client/client.h"

namespace {

struct Args {
  std::string endpoint = "tcp://127.0.0.1:5555";
  std::string env_id = "BlockPush-v0";
  std::uint64_t seed = 0;
  int episodes = 1;
  bool quiet = false;
};

void Usage() {
  std::printf(
      "usage: push_agent [--endpoint ENDPOINT|local] [--seed N] [--episodes N] [--quiet]\n"
      "Pushes the block of BlockPush-v0 to its goal and prints each step.\n"
      "  --endpoint  liftgym server to use (default tcp://127.0.0.1:5555); 'local' runs the\n"
      "              env in this process\n");
}

bool Parse(int argc, char** argv, Args* args) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto next = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--endpoint" && (v = next())) {
      args->endpoint = v;
    } else if (a == "--seed" && (v = next())) {
      args->seed = std::strtoull(v, nullptr, 10);
    } else if (a == "--episodes" && (v = next())) {
      args->episodes = std::max(1, std::atoi(v));
    } else if (a == "--quiet") {
      args->quiet = true;
    } else if (a == "--help" || a == "-h") {
      Usage();
      std::exit(0);
    } else {
      std::fprintf(stderr, "push_agent: unknown or incomplete argument '%s'\n", argv[i]);
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!Parse(argc, argv, &args)) return 2;
  try {
    auto env = liftgym::client::MakeEnv(args.endpoint, args.env_id, liftgym::Value::Dict(), args.seed);
    const liftgym::EnvSpec& spec = env->spec();
    const double max_force = spec.action_space.high()[0];
    std::printf("%s on %s: %s\n", spec.env_id.c_str(), args.endpoint.c_str(), spec.description.c_str());
    int successes = 0;
    for (int episode = 0; episode < args.episodes; ++episode) {
      liftgym::Value obs = env->Reset(args.seed + static_cast<std::uint64_t>(episode),
                                      liftgym::Value::Dict()).observation;
      double total = 0;
      for (int t = 0;; ++t) {
        const auto o = obs.tensor().ToDoubles();  // x, y, vx, vy, goal_x, goal_y
        // The gain beats static friction within the success tolerance (see the physics test).
        const float fx = static_cast<float>(std::clamp(300.0 * (o[4] - o[0]) - 40.0 * o[2], -max_force, max_force));
        const float fy = static_cast<float>(std::clamp(300.0 * (o[5] - o[1]) - 40.0 * o[3], -max_force, max_force));
        const float force[2] = {fx, fy};
        const liftgym::StepResult r = env->Step(liftgym::Value::Of(liftgym::Tensor::Vector<float>(force)));
        total += r.reward;
        obs = r.observation;
        if (!args.quiet) {
          const auto p = r.observation.tensor().ToDoubles();
          std::printf("episode %d step %3d  block (%+.3f, %+.3f) m  goal (%+.3f, %+.3f) m  "
                      "force (%+6.2f, %+6.2f) N  distance %.3f m  reward %+.3f\n",
                      episode, t + 1, p[0], p[1], p[4], p[5], fx, fy,
                      r.info.At("distance").number(), r.reward);
        }
        if (r.terminated || r.truncated) {
          const bool success = r.info.At("is_success").flag();
          successes += success;
          std::printf("episode %d: %s after %d steps (%.2f s simulated), return %.3f\n", episode,
                      success ? "goal reached" : (r.terminated ? "failed" : "time limit"), t + 1,
                      r.info.At("sim_time").number(), total);
          break;
        }
      }
    }
    std::printf("%d of %d episodes reached the goal\n", successes, args.episodes);
    return successes == args.episodes ? 0 : 1;
  } catch (const liftgym::Error& e) {
    std::fprintf(stderr, "push_agent: %s\n", e.what());
    return 1;
  }
}
