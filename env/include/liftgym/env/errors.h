#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace liftgym {

/// Why a call failed. The server maps each code onto liftgym.v1.StatusCode.
enum class ErrorCode {
  kInvalidArgument,     ///< malformed input: the message names the field and value
  kNotFound,            ///< unknown env id, handle or file
  kFailedPrecondition,  ///< the call is not valid in the current state (step before reset)
  kResourceExhausted,   ///< a size or count limit was hit
  kUnavailable,         ///< the backend cannot serve now (hardware busy, reset pending)
  kAborted,             ///< the backend ended the episode (safety stop, device fault)
  kDeadlineExceeded,    ///< the backend or server did not answer in time
  kVersionMismatch,     ///< incompatible protocol versions
  kUnimplemented,       ///< a call or option that is not supported
  kInternal,            ///< a bug: an invariant did not hold
};

/// Name of a code, for messages and logs ("INVALID_ARGUMENT").
std::string_view ErrorCodeName(ErrorCode code);

/// The one exception type of the env and client layers. It carries a code so that every layer
/// above can turn it into a status without parsing messages.
class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

[[noreturn]] inline void Fail(ErrorCode code, const std::string& message) {
  throw Error(code, message);
}

}  // namespace liftgym
