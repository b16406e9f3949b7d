#include "liftgym/env/checked_env.h"

namespace liftgym {

CheckedEnv::CheckedEnv(std::unique_ptr<Env> inner, std::int64_t max_episode_steps)
    : inner_(std::move(inner)) {
  if (!inner_) Fail(ErrorCode::kInternal, "CheckedEnv needs an env");
  spec_ = inner_->spec();
  spec_.max_episode_steps = max_episode_steps;
  spec_.options.Set("max_episode_steps", Value::Integer(max_episode_steps));
}

ResetResult CheckedEnv::Reset(std::optional<std::uint64_t> seed, const Value& options) {
  if (state_ == State::kClosed) Fail(ErrorCode::kFailedPrecondition, "reset of a closed env");
  if (!options.is_none() && !options.is_dict()) {
    Fail(ErrorCode::kInvalidArgument,
         "reset options must be a dict, got " + KindWithArticle(options.kind()));
  }
  ResetResult result;
  try {
    result = inner_->Reset(seed, options.is_none() ? Value::Dict() : options);
  } catch (const Error& e) {
    // Envs check reset options before they touch their state (see Env::Reset), so a refused
    // option leaves a running episode as it was; any other failure leaves no episode.
    if (e.code() != ErrorCode::kInvalidArgument) state_ = State::kNeedsReset;
    throw;
  } catch (...) {
    state_ = State::kNeedsReset;
    throw;
  }
  state_ = State::kRunning;
  elapsed_steps_ = 0;
  return result;
}

StepResult CheckedEnv::Step(const Value& action) {
  switch (state_) {
    case State::kRunning: break;
    case State::kNeedsReset:
      Fail(ErrorCode::kFailedPrecondition, "step before reset: call reset first");
    case State::kTerminated:
      Fail(ErrorCode::kFailedPrecondition, "step after the episode terminated at step " +
                                               std::to_string(elapsed_steps_) + ": call reset");
    case State::kTruncated:
      Fail(ErrorCode::kFailedPrecondition, "step after the episode was truncated at step " +
                                               std::to_string(elapsed_steps_) + ": call reset");
    case State::kFailed:
      Fail(ErrorCode::kFailedPrecondition, "step after the episode failed: call reset");
    case State::kClosed: Fail(ErrorCode::kFailedPrecondition, "step of a closed env");
  }
  if (std::string problem = spec_.action_space.Check(action, "action"); !problem.empty()) {
    Fail(ErrorCode::kInvalidArgument, problem);
  }
  StepResult result;
  try {
    result = inner_->Step(action);
  } catch (const Error& e) {
    if (e.code() != ErrorCode::kInvalidArgument) state_ = State::kFailed;
    throw;
  } catch (...) {
    state_ = State::kFailed;
    throw;
  }
  ++elapsed_steps_;
  if (!result.terminated && spec_.max_episode_steps > 0 && elapsed_steps_ >= spec_.max_episode_steps) {
    result.truncated = true;
  }
  if (result.terminated) {
    state_ = State::kTerminated;
  } else if (result.truncated) {
    state_ = State::kTruncated;
  }
  result.info.Set("elapsed_steps", Value::Integer(elapsed_steps_));
  return result;
}

void CheckedEnv::Close() {
  if (state_ == State::kClosed) return;
  state_ = State::kClosed;
  inner_->Close();
}

}  // namespace liftgym
