#include "liftgym/server/run_until_signal.h"

#include <signal.h>

#include <cstdio>

#include "liftgym/env/errors.h"

namespace liftgym::server {
namespace {

// The one server (and flag) a signal stops; a process runs one front end at a time.
Server* g_server = nullptr;
std::atomic<bool>* g_stopped = nullptr;

void OnSignal(int) {
  if (g_stopped) g_stopped->store(true);
  if (g_server) g_server->Stop();  // async-signal-safe (server.h)
}

}  // namespace

void RunUntilSignal(Server& server, std::atomic<bool>* stopped) {
  g_server = &server;
  g_stopped = stopped;
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &action, &old_int);
  sigaction(SIGTERM, &action, &old_term);
  std::printf("listening on %s\n", server.endpoint().c_str());
  std::fflush(stdout);
  try {
    server.Run();
  } catch (...) {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    g_server = nullptr;
    g_stopped = nullptr;
    throw;
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  g_server = nullptr;
  g_stopped = nullptr;
}

void ApplyCurveFlags(const std::string& secret_path, const std::string& allow_path, ServerOptions& options) {
  if (secret_path.empty() != allow_path.empty()) {
    Fail(ErrorCode::kInvalidArgument, "--curve-secret and --curve-allow go together");
  }
  if (!secret_path.empty()) options.curve = LoadCurveOptions(secret_path, allow_path);
}

}  // namespace liftgym::server
