// The tactile CoM agent end to end: a real server process, the agent's exploration and search
// over the socket on object01 (one seed), scored against the truth the server reports.
//
// The server binary comes from the compile definition LIFTGYM_SERVER_BIN (the liftgym target's
// file), or from the environment variable of the same name, which wins when set.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tactile/results.h"

extern char** environ;

namespace liftgym::agents {
namespace {

std::string ServerBinary() {
  if (const char* env = std::getenv("LIFTGYM_SERVER_BIN"); env && *env) return env;
#ifdef LIFTGYM_SERVER_BIN
  return LIFTGYM_SERVER_BIN;
#else
  return "";
#endif
}

// A server on an ephemeral port, stopped (SIGTERM, then waited for) when this goes away.
class ServerProcess {
 public:
  explicit ServerProcess(const std::string& binary) {
    int out[2];
    if (pipe(out) != 0) return;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    std::string b = binary, serve = "serve", bind = "--bind", where = "tcp://127.0.0.1:*";
    char* argv[] = {b.data(), serve.data(), bind.data(), where.data(), nullptr};
    const int rc = posix_spawn(&pid_, binary.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    close(out[1]);
    if (rc != 0) {
      pid_ = -1;
      close(out[0]);
      return;
    }
    // The first line is "listening on ENDPOINT".
    FILE* f = fdopen(out[0], "r");
    char line[512];
    if (f && std::fgets(line, sizeof line, f)) {
      std::string s(line);
      const std::string prefix = "listening on ";
      if (const auto at = s.find(prefix); at != std::string::npos) {
        endpoint_ = s.substr(at + prefix.size());
        while (!endpoint_.empty() && (endpoint_.back() == '\n' || endpoint_.back() == '\r')) endpoint_.pop_back();
      }
    }
    stdout_ = f;  // keep the pipe open so the server's later writes do not fail
  }
  ~ServerProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
    }
    if (stdout_) std::fclose(stdout_);
  }
  const std::string& endpoint() const { return endpoint_; }

 private:
  pid_t pid_ = -1;
  std::string endpoint_;
  FILE* stdout_ = nullptr;
};

TEST(TactileComAgent, FindsObject01sComAndSizeThroughAServer) {
  const std::string binary = ServerBinary();
  if (binary.empty()) GTEST_SKIP() << "no server binary: set LIFTGYM_SERVER_BIN";
  ServerProcess server(binary);
  ASSERT_FALSE(server.endpoint().empty()) << "server " << binary << " did not report its endpoint";

  const auto t0 = std::chrono::steady_clock::now();
  TrialSpec spec;
  spec.endpoint = server.endpoint();
  spec.object = "object01";
  spec.seed = 3;
  spec.strategies = {Strategy::kBisection, Strategy::kStatics};
  const TrialResult trial = RunTrial(spec);
  ASSERT_TRUE(trial.error.empty()) << trial.error;
  ASSERT_EQ(trial.runs.size(), 2u);
  const double bound = trial.truth.length / 64;  // the paper's L x 2^-6 = 6.25 mm
  for (const StrategyRun& run : trial.runs) {
    SCOPED_TRACE(StrategyName(run.strategy));
    const CuboidEstimate& g = run.exploration.estimate;
    ASSERT_TRUE(g.valid) << g.failure;
    EXPECT_NEAR(g.length, 0.400, 0.002);
    EXPECT_NEAR(g.width, 0.038, 0.002);
    EXPECT_NEAR(g.height, 0.060, 0.002);
    EXPECT_LE(run.com_error, bound) << "stop: " << run.search.stop_reason;
    // lambda_x within what the position bound allows: the true CoM moved by +-L/64.
    const double lam_lo = ComFeatureLambda(ComOffsetFromLambda(trial.truth.lambda_x, trial.truth.length) + bound, trial.truth.length);
    const double lam_hi = ComFeatureLambda(ComOffsetFromLambda(trial.truth.lambda_x, trial.truth.length) - bound, trial.truth.length);
    EXPECT_GE(run.search.lambda_x, lam_lo - 0.01);  // 0.01: the estimated length's share
    EXPECT_LE(run.search.lambda_x, lam_hi + 0.01);
    // Neither the torque condition (rho_BC > 0.9 holds only within a few mm of the CoM; the
    // search may stop on the 10 mm range first) nor a clean force condition is asserted here:
    // the agent's slip filters predate the stiffer dome and still escalate to 30 N on some
    // lifts (open work on issue 4). What the issue asks of this test is lambda_x, above.
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("object01 seed 3: bisection lambda %.3f (%d lifts), statics %.3f (%d lifts), true %.3f; %.1f s wall\n",
              trial.runs[0].search.lambda_x, trial.runs[0].search.LiftCount(), trial.runs[1].search.lambda_x,
              trial.runs[1].search.LiftCount(), trial.truth.lambda_x, wall);
}

}  // namespace
}  // namespace liftgym::agents
