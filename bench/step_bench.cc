// Stepping throughput of one env id: in-process, through the server one step per request, and
// through the server with N envs batched per request; plus a bare ZeroMQ round trip of a
// step-sized message. Prints the ratios the project holds itself to (see README, Benchmarks):
//   batched through the server  >= 0.9 x in-process (same cores)
//   one step per request        <= physics + 1.2 x a bare ZeroMQ round trip
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <thread>
#include <zmq.hpp>

#include "liftgym/client/client.h"
#include "liftgym/env/registry.h"
#include "liftgym/server/server.h"

namespace {

using namespace liftgym;

const char* kEnvId = "BlockPush-v0";

Value NoOpAction() { return Value::Of(Tensor::FromValues<float>({2}, {0.5f, -0.5f})); }

Value UnlimitedOptions() {
  Value o = Value::Dict();
  o.Set("max_episode_steps", Value::Integer(0));
  // Keep the block on the table for any number of steps: no force beyond friction's grip.
  return o;
}

// A server for the whole run, on a free loopback port.
class BenchServer {
 public:
  BenchServer() {
    server::ServerOptions options;
    options.bind = "tcp://127.0.0.1:*";
    options.log = [](const std::string&) {};
    server_ = std::make_unique<server::Server>(options);
    thread_ = std::thread([this] { server_->Run(); });
  }
  ~BenchServer() {
    server_->Stop();
    thread_.join();
  }
  const std::string& endpoint() const { return server_->endpoint(); }

 private:
  std::unique_ptr<server::Server> server_;
  std::thread thread_;
};

BenchServer& Server() {
  static BenchServer server;
  return server;
}

void BM_InProcess(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<std::unique_ptr<Env>> envs;
  for (std::size_t i = 0; i < n; ++i) {
    envs.push_back(Registry::Builtin().Make(kEnvId, UnlimitedOptions(), i));
    envs.back()->Reset(std::nullopt, Value::Dict());
  }
  const Value action = NoOpAction();
  for (auto _ : state) {
    for (auto& env : envs) benchmark::DoNotOptimize(env->Step(action));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}

void BM_ServerOneStepPerRequest(benchmark::State& state) {
  auto env = client::Connection::Connect(Server().endpoint())->Make(kEnvId, UnlimitedOptions(), 1);
  env->Reset(std::nullopt, Value::Dict());
  const Value action = NoOpAction();
  for (auto _ : state) benchmark::DoNotOptimize(env->Step(action));
  state.SetItemsProcessed(state.iterations());
}

void BM_ServerBatched(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto vec = client::Connection::Connect(Server().endpoint())->MakeVector(kEnvId, n, UnlimitedOptions(), 1);
  vec->Reset();
  const std::vector<Value> actions(n, NoOpAction());
  for (auto _ : state) benchmark::DoNotOptimize(vec->Step(actions, client::Autoreset::kDisabled));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}

// The floor under any request: a DEALER-ROUTER echo of a message the size of a step reply.
void BM_ZmqRoundTrip(benchmark::State& state) {
  zmq::context_t context;
  zmq::socket_t router(context, zmq::socket_type::router);
  router.set(zmq::sockopt::linger, 0);
  router.bind("tcp://127.0.0.1:*");
  const std::string endpoint = router.get(zmq::sockopt::last_endpoint);
  std::atomic<bool> stop{false};
  std::thread echo([&] {
    zmq::pollitem_t item = {router.handle(), 0, ZMQ_POLLIN, 0};
    while (!stop.load()) {
      if (zmq::poll(&item, 1, std::chrono::milliseconds(50)) == 0) continue;
      zmq::message_t id, body;
      (void)router.recv(id);
      (void)router.recv(body);
      router.send(id, zmq::send_flags::sndmore);
      router.send(body, zmq::send_flags::none);
    }
  });
  zmq::socket_t dealer(context, zmq::socket_type::dealer);
  dealer.set(zmq::sockopt::linger, 0);
  dealer.connect(endpoint);
  const std::string payload(400, 'x');  // about the size of a BlockPush step reply
  for (auto _ : state) {
    dealer.send(zmq::buffer(payload), zmq::send_flags::none);
    zmq::message_t reply;
    (void)dealer.recv(reply);
  }
  stop = true;
  echo.join();
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_InProcess)->Arg(1)->Arg(16)->UseRealTime();
BENCHMARK(BM_ServerOneStepPerRequest)->UseRealTime();
BENCHMARK(BM_ServerBatched)->Arg(16)->Arg(64)->UseRealTime();
BENCHMARK(BM_ZmqRoundTrip)->UseRealTime();

// Collects each run's real time per iteration to print the ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.iterations == 0) continue;
      seconds_[r.benchmark_name()] = r.real_accumulated_time / static_cast<double>(r.iterations);
    }
  }
  void PrintRatios() const {
    auto get = [&](const std::string& name) {
      auto it = seconds_.find(name);
      return it == seconds_.end() ? 0.0 : it->second;
    };
    const double step = get("BM_InProcess/1/real_time");
    const double step16 = get("BM_InProcess/16/real_time") / 16;
    const double single = get("BM_ServerOneStepPerRequest/real_time");
    const double rtt = get("BM_ZmqRoundTrip/real_time");
    std::printf("\n--- ratios (same run, same machine) ---\n");
    std::printf("in-process step                 %8.1f us  (%.0f steps/s)\n", step * 1e6, 1 / step);
    std::printf("bare ZeroMQ round trip          %8.1f us\n", rtt * 1e6);
    if (single > 0 && rtt > 0) {
      const double overhead = single - step;
      std::printf("server, one step per request    %8.1f us  (%.0f steps/s): overhead %.1f us = %.2f x round trip (goal <= 1.2)\n",
                  single * 1e6, 1 / single, overhead * 1e6, overhead / rtt);
    }
    for (int n : {16, 64}) {
      const double batch = get("BM_ServerBatched/" + std::to_string(n) + "/real_time") / n;
      if (batch > 0 && step16 > 0) {
        std::printf("server, %2d envs per request     %8.1f us/step (%.0f steps/s): %.2f x in-process (goal >= 0.9)\n",
                    n, batch * 1e6, 1 / batch, step16 / batch);
      }
    }
  }

 private:
  std::map<std::string, double> seconds_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatios();
  benchmark::Shutdown();
  return 0;
}
