#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "liftgym/env/env.h"

namespace liftgym {

/// Wraps an env and enforces the contract around it, so that no env has to:
/// - step before the first reset, or after the episode ended, is kFailedPrecondition;
/// - an action outside the action space (kind, dtype, shape, bounds, NaN, Inf) is
///   kInvalidArgument with a message naming the element, and the episode goes on untouched;
/// - after max_episode_steps steps the result is truncated (Gymnasium's TimeLimit);
/// - an error other than kInvalidArgument from the env ends the episode (it needs a reset).
/// Adds info["elapsed_steps"] to every step result.
class CheckedEnv final : public Env {
 public:
  CheckedEnv(std::unique_ptr<Env> inner, std::int64_t max_episode_steps);

  const EnvSpec& spec() const override { return spec_; }
  ResetResult Reset(std::optional<std::uint64_t> seed, const Value& options) override;
  StepResult Step(const Value& action) override;
  void Close() override;

  /// True between a successful reset and the end of its episode.
  bool episode_running() const { return state_ == State::kRunning; }
  std::int64_t elapsed_steps() const { return elapsed_steps_; }

 private:
  enum class State { kNeedsReset, kRunning, kTerminated, kTruncated, kFailed, kClosed };

  std::unique_ptr<Env> inner_;
  EnvSpec spec_;
  State state_ = State::kNeedsReset;
  std::int64_t elapsed_steps_ = 0;
};

}  // namespace liftgym
