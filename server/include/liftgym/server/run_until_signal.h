// What the server's command-line front ends (liftgym serve, liftgym_bridge) share: running a
// bound server until SIGINT or SIGTERM, and the CurveZMQ flags.
#pragma once

#include <atomic>
#include <string>

#include "liftgym/server/server.h"

namespace liftgym::server {

/// Prints "listening on ENDPOINT" on stdout (flushed: scripts wait for it), then serves until
/// SIGINT or SIGTERM, whose handlers it installs for the call and restores after. A signal also
/// sets `*stopped`, when given, for the process's other loops (an operator console).
void RunUntilSignal(Server& server, std::atomic<bool>* stopped = nullptr);

/// --curve-secret FILE and --curve-allow FILE: both or neither. With both, loads them into
/// options.curve (kInvalidArgument / kNotFound naming the file when one is bad). With one only,
/// throws kInvalidArgument saying they go together.
void ApplyCurveFlags(const std::string& secret_path, const std::string& allow_path, ServerOptions& options);

}  // namespace liftgym::server
