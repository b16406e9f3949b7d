// The server over real ZeroMQ sockets on loopback: framing errors, concurrency between clients,
// size cap, idle reaping, shutdown, and the C++ client's timeouts.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "liftgym/client/client.h"
#include "liftgym/wire/convert.h"
#include "support/test_server.h"

extern char** environ;

namespace liftgym {
namespace {

using client::Connection;
using testing::TestServer;

Value Force(float x, float y) { return Value::Of(Tensor::FromValues<float>({2}, {x, y})); }

// A raw DEALER peer, to send what no well-behaved client would.
class RawPeer {
 public:
  explicit RawPeer(const std::string& endpoint) : socket_(context_, zmq::socket_type::dealer) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.connect(endpoint);
  }
  void Send(const std::vector<std::string>& frames) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      socket_.send(zmq::buffer(frames[i]),
                   i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
    }
  }
  // The reply's frames; empty when nothing arrived in time.
  std::vector<std::string> Receive(int timeout_ms = 5000) {
    zmq::pollitem_t item = {socket_.handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&item, 1, std::chrono::milliseconds(timeout_ms)) == 0) return {};
    std::vector<zmq::message_t> parts;
    (void)zmq::recv_multipart(socket_, std::back_inserter(parts));
    std::vector<std::string> out;
    for (auto& p : parts) out.push_back(p.to_string());
    return out;
  }
  v1::Response ReceiveResponse() {
    const auto frames = Receive();
    EXPECT_FALSE(frames.empty()) << "no reply";
    v1::Response r;
    if (!frames.empty()) {
      EXPECT_TRUE(r.ParseFromString(frames.back()));
    }
    return r;
  }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
};

// Runs a seeded episode of n steps and returns every observation's bytes.
std::vector<std::string> Episode(Env& env, int n) {
  std::vector<std::string> out;
  out.emplace_back(env.Reset(77, Value::Dict()).observation.tensor().bytes());
  for (int i = 0; i < n; ++i) {
    const StepResult r = env.Step(Force(3.0f * static_cast<float>(i % 5) - 6.0f, 4.0f));
    out.emplace_back(r.observation.tensor().bytes());
    if (r.terminated || r.truncated) break;
  }
  return out;
}

TEST(Server, RemoteEpisodeEqualsInProcessEpisode) {
  TestServer server;
  auto connection = Connection::Connect(server.endpoint());
  auto remote = connection->Make("BlockPush-v0", Value::Dict(), 9);
  auto local = Registry::Builtin().Make("BlockPush-v0", Value::Dict(), 9);
  EXPECT_EQ(Episode(*remote, 40), Episode(*local, 40));
  EXPECT_EQ(remote->spec().action_space, local->spec().action_space);
}

TEST(Server, ListsEnvsAndReportsVersion) {
  TestServer server;
  auto connection = Connection::Connect(server.endpoint());
  EXPECT_EQ(connection->server_info().protocol_major(), 1u);
  const auto envs = connection->ListEnvs();
  ASSERT_FALSE(envs.empty());
  EXPECT_EQ(envs.size(), Registry::Builtin().Ids().size());
}

TEST(Server, FramingErrorsGetRepliesAndOtherClientsAreUnaffected) {
  TestServer server;
  // Client A's episode, interleaved with client B's abuse, must equal an undisturbed episode.
  auto a = Connection::Connect(server.endpoint())->Make("BlockPush-v0", Value::Dict(), 3);
  auto reference = Registry::Builtin().Make("BlockPush-v0", Value::Dict(), 3);
  std::vector<std::string> a_obs;
  a_obs.emplace_back(a->Reset(5, Value::Dict()).observation.tensor().bytes());

  RawPeer b(server.endpoint());
  b.Send({"not a protobuf \xff\xff"});
  EXPECT_NE(b.ReceiveResponse().status().message().find("does not parse"), std::string::npos);
  a_obs.emplace_back(a->Step(Force(5, 5)).observation.tensor().bytes());
  b.Send({""});
  EXPECT_NE(b.ReceiveResponse().status().message().find("empty message"), std::string::npos);
  b.Send({"one", "two", "three"});
  EXPECT_NE(b.ReceiveResponse().status().message().find("multi-frame message of 3 frames"),
            std::string::npos);
  a_obs.emplace_back(a->Step(Force(-5, 5)).observation.tensor().bytes());
  // A REQ-style envelope (empty delimiter) is answered with the delimiter echoed.
  v1::Request list;
  list.set_request_id(41);
  list.mutable_list_envs();
  b.Send({"", list.SerializeAsString()});
  const auto frames = b.Receive();
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0], "");
  v1::Response listed;
  ASSERT_TRUE(listed.ParseFromString(frames[1]));
  EXPECT_EQ(listed.request_id(), 41u);
  EXPECT_EQ(listed.status().code(), v1::OK);
  a_obs.emplace_back(a->Step(Force(0, 0)).observation.tensor().bytes());

  std::vector<std::string> expected;
  expected.emplace_back(reference->Reset(5, Value::Dict()).observation.tensor().bytes());
  for (const Value& f : {Force(5, 5), Force(-5, 5), Force(0, 0)}) {
    expected.emplace_back(reference->Step(f).observation.tensor().bytes());
  }
  EXPECT_EQ(a_obs, expected);
}

TEST(Server, PipelinedRequestsAreAnsweredInOrder) {
  TestServer server;
  RawPeer peer(server.endpoint());
  for (std::uint64_t id = 100; id < 120; ++id) {
    v1::Request r;
    r.set_request_id(id);
    if (id % 2) {
      r.mutable_list_envs();
    } else {
      r.mutable_make()->set_env_id("BlockPush-v0");
    }
    peer.Send({r.SerializeAsString()});
  }
  for (std::uint64_t id = 100; id < 120; ++id) EXPECT_EQ(peer.ReceiveResponse().request_id(), id);
}

TEST(Server, MessageOverTheCapGetsAnError) {
  server::ServerOptions options;
  options.service.max_message_bytes = 1024;
  TestServer server(options);
  RawPeer peer(server.endpoint());
  peer.Send({std::string(1500, 'x')});
  const v1::Response r = peer.ReceiveResponse();
  EXPECT_EQ(r.status().code(), v1::RESOURCE_EXHAUSTED);
  EXPECT_NE(r.status().message().find("cap of 1024 bytes"), std::string::npos);
  // Still serving this peer and others.
  EXPECT_NO_THROW(Connection::Connect(server.endpoint())->ListEnvs());
}

TEST(Server, IdleSessionsAreReaped) {
  server::ServerOptions options;
  options.idle_timeout = std::chrono::milliseconds(150);
  TestServer server(options);
  auto connection = Connection::Connect(server.endpoint());
  auto env = connection->Make("BlockPush-v0");
  env->Reset(std::nullopt, Value::Dict());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  try {
    env->Step(Force(0, 0));
    FAIL() << "the env should have been reaped";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNotFound) << e.what();
  }
  EXPECT_TRUE(server.LogContains("reaped after 150 ms idle, 1 env(s) closed"));
}

TEST(Server, ClientCallTimesOutWhenNoServer) {
  client::ClientOptions options;
  options.timeout = std::chrono::milliseconds(300);
  const auto start = std::chrono::steady_clock::now();
  try {
    Connection::Connect("tcp://127.0.0.1:1", options);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kDeadlineExceeded);
    EXPECT_NE(std::string(e.what()).find("no reply from tcp://127.0.0.1:1 within 300 ms"),
              std::string::npos);
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

TEST(Server, ClientGetsAClearErrorWhenTheServerDies) {
  client::ClientOptions options;
  options.timeout = std::chrono::milliseconds(500);
  std::unique_ptr<Env> env;
  {
    TestServer server;
    env = Connection::Connect(server.endpoint(), options)->Make("BlockPush-v0");
    env->Reset(std::nullopt, Value::Dict());
  }
  try {
    env->Step(Force(0, 0));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kDeadlineExceeded) << e.what();
  }
}

TEST(Server, VectorEnvStepsInOneMessage) {
  TestServer server;
  auto connection = Connection::Connect(server.endpoint());
  Value options = Value::Dict();
  options.Set("max_episode_steps", Value::Integer(3));
  auto vec = connection->MakeVector("BlockPush-v0", 4, options, 10);
  const auto first = vec->Reset(10);
  ASSERT_EQ(first.size(), 4u);
  // Env i is seeded 10 + i: env 0 equals an in-process env seeded 10.
  auto local = Registry::Builtin().Make("BlockPush-v0", options, 10);
  EXPECT_EQ(first[0].observation, local->Reset(10, Value::Dict()).observation);
  EXPECT_NE(first[0].observation, first[1].observation);
  std::vector<Value> actions(4, Force(1, 1));
  for (int i = 0; i < 2; ++i) vec->Step(actions);
  const auto third = vec->Step(actions);
  for (const auto& r : third) {
    EXPECT_TRUE(r.truncated);
    EXPECT_TRUE(r.info.Contains("final_obs"));
  }
  actions[2] = Force(100, 0);
  try {
    vec->Step(actions);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vector env 2"), std::string::npos) << e.what();
  }
}

TEST(Server, RefusesNonLoopbackBindAndBusyAddress) {
  server::ServerOptions remote;
  remote.bind = "tcp://0.0.0.0:5599";
  try {
    server::Server s(remote);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("not loopback"), std::string::npos);
  }
  TestServer first;
  server::ServerOptions same;
  same.bind = first.endpoint();
  try {
    server::Server s(same);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kUnavailable) << e.what();
  }
}

TEST(Server, ServesOverIpc) {
  server::ServerOptions options;
  options.bind = "ipc://" + ::testing::TempDir() + "liftgym-test-" + std::to_string(::getpid()) + ".sock";
  TestServer server(options);
  auto env = Connection::Connect(server.endpoint())->Make("BlockPushDiscrete-v0", Value::Dict(), 1);
  env->Reset(std::nullopt, Value::Dict());
  EXPECT_NO_THROW(env->Step(Value::Integer(2)));
}

TEST(Server, ManyClientsInParallelKeepTheirOwnEpisodes) {
  TestServer server;
  auto reference = Registry::Builtin().Make("BlockPush-v0", Value::Dict(), 21);
  const auto expected = Episode(*reference, 30);
  std::vector<std::vector<std::string>> got(4);
  std::vector<std::thread> threads;
  for (int c = 0; c < 4; ++c) {
    threads.emplace_back([&, c] {
      auto env = Connection::Connect(server.endpoint())->Make("BlockPush-v0", Value::Dict(), 21);
      got[static_cast<std::size_t>(c)] = Episode(*env, 30);
    });
  }
  for (auto& t : threads) t.join();
  for (const auto& g : got) EXPECT_EQ(g, expected);
}

TEST(ServerBinary, ShutsDownCleanlyOnSigterm) {
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], 1);
  posix_spawn_file_actions_addclose(&actions, out[0]);
  std::string bin = LIFTGYM_SERVER_BIN;
  std::vector<std::string> args = {bin, "serve", "--bind", "tcp://127.0.0.1:*"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid;
  ASSERT_EQ(posix_spawn(&pid, bin.c_str(), &actions, nullptr, argv.data(), environ), 0);
  close(out[1]);
  std::string line;
  char c;
  while (read(out[0], &c, 1) == 1 && c != '\n') line += c;
  close(out[0]);
  ASSERT_TRUE(line.starts_with("listening on tcp://127.0.0.1:")) << line;
  const std::string endpoint = line.substr(std::string("listening on ").size());
  client::ClientOptions quick;
  quick.timeout = std::chrono::milliseconds(1000);  // the env's close finds the server gone
  auto env = Connection::Connect(endpoint, quick)->Make("BlockPush-v0");
  env->Reset(std::nullopt, Value::Dict());
  kill(pid, SIGTERM);
  int status = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  pid_t done = 0;
  while ((done = waitpid(pid, &status, WNOHANG)) == 0 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (done == 0) kill(pid, SIGKILL);
  ASSERT_EQ(done, pid) << "server did not exit within 10 s of SIGTERM";
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace liftgym
