#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "liftgym/env/space.h"
#include "liftgym/env/value.h"

namespace liftgym {

/// Everything a client needs to know about an env before using it. Mirrors liftgym.v1.EnvSpec.
struct EnvSpec {
  std::string env_id;  ///< versioned id, "Name-vN"
  std::string description;
  Space observation_space;
  Space action_space;
  std::int64_t max_episode_steps = 0;  ///< truncation limit; 0 means none
  double control_period_s = 0.0;       ///< simulated (or real) time one step advances
  std::int64_t physics_substeps = 1;   ///< physics steps per control step
  std::vector<std::string> render_modes;
  double reward_min = -std::numeric_limits<double>::infinity();
  double reward_max = std::numeric_limits<double>::infinity();
  Value metadata = Value::Dict();  ///< env-specific facts (workspace bounds, units)
  Value options = Value::Dict();   ///< the options the env was made with, defaults filled in
};

struct ResetResult {
  Value observation;
  Value info = Value::Dict();
};

struct StepResult {
  Value observation;
  double reward = 0.0;
  bool terminated = false;  ///< the task ended: success, failure or a safety stop
  bool truncated = false;   ///< the episode was cut short, e.g. by the time limit
  Value info = Value::Dict();
};

/// The interface every env implements: the simulated cells, the hardware bridge and the remote
/// proxy alike. Errors are thrown as liftgym::Error with a code.
///
/// Contract for implementers: Reset and Step may take real time (hardware) and may fail
/// (kUnavailable when a reset must wait for an operator, kAborted when a safety stop ends the
/// episode). An env owns its random generator: the same seed and the same actions must give
/// bitwise identical observations and rewards. Implementers may assume the action was already
/// checked against the action space (see CheckedEnv), and that Step follows a successful Reset.
class Env {
 public:
  virtual ~Env() = default;
  virtual const EnvSpec& spec() const = 0;
  /// Starts an episode. seed reseeds the env's generator; without it the generator continues.
  /// options is a dict of env-specific reset options (empty for defaults). Options are checked
  /// before any state changes: kInvalidArgument leaves the env (and its episode) as it was.
  virtual ResetResult Reset(std::optional<std::uint64_t> seed, const Value& options) = 0;
  virtual StepResult Step(const Value& action) = 0;
  /// Releases resources early; the destructor calls it too. Further calls are an error.
  virtual void Close() {}
};

}  // namespace liftgym
