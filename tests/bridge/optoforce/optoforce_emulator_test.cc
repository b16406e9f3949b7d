// OptoForceUdpEmulator with the real client on loopback: commands reach the backend, streaming
// in both pacing modes, the start's sample count, injected faults counted exactly by the
// client (externally paced), sensor loss, and garbage that must not disturb the emulator.
#include "support/poll.h"
#include "liftgym/bridge/optoforce/optoforce_udp_emulator.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "liftgym/bridge/optoforce/optoforce_udp_client.h"
#include "liftgym/env/errors.h"

namespace liftgym::bridge::optoforce {
namespace {

using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

using Bytes = std::vector<std::uint8_t>;

// Safety net only: every wait below normally ends within milliseconds.
constexpr std::chrono::milliseconds kLong{5000};

// Records what the emulator asks of it, and from which thread.
class FakeBackend : public OptoForceDaqBackend {
 public:
  std::array<double, 3> ReadForceN() override {
    std::lock_guard lock(mutex_);
    ++reads_;
    threads_.push_back(std::this_thread::get_id());
    if (throw_on_read_) throw std::runtime_error("twin not ready");
    return force_;
  }
  void OnBias() override { Record("bias"); }
  void OnClearBias() override { Record("clear bias"); }
  void OnFilter(int filter_index) override { Record("filter " + std::to_string(filter_index)); }
  void OnRate(int period_ms) override { Record("rate " + std::to_string(period_ms)); }

  void set_force(const std::array<double, 3>& force) {
    std::lock_guard lock(mutex_);
    force_ = force;
  }
  void set_throw_on_read(bool value) {
    std::lock_guard lock(mutex_);
    throw_on_read_ = value;
  }
  std::vector<std::string> events() const {
    std::lock_guard lock(mutex_);
    return events_;
  }
  std::vector<std::thread::id> threads() const {
    std::lock_guard lock(mutex_);
    return threads_;
  }

 private:
  void Record(const std::string& event) {
    std::lock_guard lock(mutex_);
    events_.push_back(event);
    threads_.push_back(std::this_thread::get_id());
  }

  mutable std::mutex mutex_;
  std::array<double, 3> force_{0.0, 0.0, 0.0};
  bool throw_on_read_ = false;
  int reads_ = 0;
  std::vector<std::string> events_;
  std::vector<std::thread::id> threads_;
};

bool Eventually(const std::function<bool()>& condition) {
  return liftgym::testing::PollUntil(condition, kLong);
}

OptoForceUdpEmulatorOptions External() {
  OptoForceUdpEmulatorOptions options;
  options.pacing = OptoForcePacing::kExternal;
  return options;
}

OptoForceUdpEmulatorOptions SelfPaced(int period_ms = 10) {
  OptoForceUdpEmulatorOptions options;
  options.pacing = OptoForcePacing::kSelfPaced;
  options.sample_period_ms = period_ms;
  return options;
}

OptoForceUdpClientOptions ClientFor(const OptoForceUdpEmulator& emulator,
                                    const std::string& name = "finger A") {
  OptoForceUdpClientOptions options;
  options.name = name;
  options.host = "127.0.0.1";
  options.port = emulator.port();
  options.local_host = "127.0.0.1";
  options.stale_after = 2000ms;  // no spurious loss on a loaded machine unless a test wants it
  return options;
}

// Starts a stream and waits until the emulator has it; returns the counter before it.
std::uint32_t StartStream(OptoForceUdpClient& client, const OptoForceUdpEmulator& emulator,
                          std::uint32_t sample_count = 0) {
  const std::uint64_t requests = emulator.stats().requests;
  client.Start(sample_count);
  EXPECT_TRUE(emulator.WaitForRequests(requests + 1, kLong));
  return emulator.sample_counter();
}

void Publish(OptoForceUdpEmulator& emulator, int samples) {
  for (int i = 0; i < samples; ++i) emulator.PublishSample();
}

std::vector<std::uint32_t> Counters(const std::vector<OptoForceReading>& readings) {
  std::vector<std::uint32_t> counters;
  for (const auto& reading : readings) counters.push_back(reading.counter);
  return counters;
}

// A raw socket that sends whatever it is given to the emulator.
class RawSender {
 public:
  explicit RawSender(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    to_.sin_family = AF_INET;
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to_.sin_port = htons(port);
  }
  ~RawSender() { ::close(fd_); }
  RawSender(const RawSender&) = delete;
  RawSender& operator=(const RawSender&) = delete;
  void Send(const Bytes& bytes) {
    ASSERT_EQ(::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&to_),
                       sizeof(to_)),
              static_cast<ssize_t>(bytes.size()));
  }

 private:
  int fd_ = -1;
  sockaddr_in to_{};
};

TEST(OptoForceEmulatorTest, CommandsReachTheBackendSelfPaced) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, SelfPaced());
  OptoForceUdpClient client(ClientFor(emulator));
  client.Bias();
  client.SetFilter(50.0);
  client.SetRate(100);
  client.ClearBias();
  ASSERT_TRUE(emulator.WaitForRequests(4, kLong));
  ASSERT_TRUE(Eventually([&] { return backend.events().size() == 4; }));
  EXPECT_THAT(backend.events(), ElementsAre("bias", "filter 3", "rate 10", "clear bias"));
  EXPECT_EQ(emulator.filter_index(), 3);
  EXPECT_EQ(emulator.sample_period_ms(), 10);
  EXPECT_FALSE(emulator.bias_on());
  EXPECT_EQ(emulator.stats().bad_requests, 0u);
  for (const auto id : backend.threads()) EXPECT_NE(id, std::this_thread::get_id());
}

TEST(OptoForceEmulatorTest, CommandsWaitForTheOwnerWhenExternallyPaced) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, External());
  OptoForceUdpClient client(ClientFor(emulator));
  client.Bias();
  client.SetFilter(0.0);
  client.SetRate(333);
  ASSERT_TRUE(emulator.WaitForRequests(3, kLong));
  EXPECT_TRUE(emulator.bias_on());  // the emulator's own state follows at once
  EXPECT_EQ(emulator.sample_period_ms(), 3);
  EXPECT_TRUE(backend.events().empty());  // the backend only on the owner's call
  EXPECT_EQ(emulator.ApplyPendingCommands(), 3u);
  EXPECT_THAT(backend.events(), ElementsAre("bias", "filter 0", "rate 3"));
  for (const auto id : backend.threads()) EXPECT_EQ(id, std::this_thread::get_id());
  EXPECT_EQ(emulator.ApplyPendingCommands(), 0u);
}

TEST(OptoForceEmulatorTest, StreamsSelfPaced) {
  FakeBackend backend;
  backend.set_force({1.5, -2.25, 0.0001});
  OptoForceUdpEmulator emulator(backend, SelfPaced(1));
  OptoForceUdpClient client(ClientFor(emulator));
  client.SetRate(100);
  client.Start();
  OptoForceReading reading = client.WaitForNextSample(kLong);
  for (int i = 0; i < 5; ++i) {
    const OptoForceReading next = client.WaitForSample(reading.counter, kLong);
    EXPECT_GT(next.sequence, reading.sequence);
    reading = next;
  }
  EXPECT_DOUBLE_EQ(reading.force_n[0], 1.5);
  EXPECT_DOUBLE_EQ(reading.force_n[1], -2.25);
  EXPECT_DOUBLE_EQ(reading.force_n[2], 0.0001);
  EXPECT_EQ(reading.torque_nm, (std::array<double, 3>{0.0, 0.0, 0.0}));
  EXPECT_EQ(reading.status, 0u);
  EXPECT_EQ(emulator.sample_period_ms(), 10);
  client.Stop();
  EXPECT_TRUE(emulator.WaitForStreaming(false, kLong));
  const std::uint64_t sent = emulator.stats().datagrams_sent;
  std::this_thread::sleep_for(30ms);
  EXPECT_EQ(emulator.stats().datagrams_sent, sent);  // nothing after stop
  EXPECT_TRUE(Eventually([&] { return client.stats().received == sent; }));
  const OptoForceUdpClientStats stats = client.stats();
  EXPECT_EQ(stats.missed, 0u);
  EXPECT_EQ(stats.reordered + stats.duplicate + stats.malformed, 0u);
}

TEST(OptoForceEmulatorTest, StreamsExternallyPaced) {
  FakeBackend backend;
  backend.set_force({0.25, 0.0, 12.0});
  OptoForceUdpEmulator emulator(backend, External());
  OptoForceUdpClient client(ClientFor(emulator));
  EXPECT_FALSE(emulator.PublishSample());  // no stream yet: the DAQ's clock still runs
  EXPECT_EQ(emulator.sample_counter(), 1u);
  const std::uint32_t c0 = StartStream(client, emulator);
  EXPECT_TRUE(emulator.streaming());
  for (int i = 0; i < 20; ++i) EXPECT_TRUE(emulator.PublishSample());
  EXPECT_EQ(client.WaitForSample(c0 + 19, kLong).counter, c0 + 20);
  const std::vector<OptoForceReading> readings = client.Drain();
  ASSERT_EQ(readings.size(), 20u);
  for (std::size_t i = 0; i < readings.size(); ++i) {
    EXPECT_EQ(readings[i].counter, c0 + 1 + i);
    EXPECT_EQ(readings[i].sequence, 1 + i);
    EXPECT_DOUBLE_EQ(readings[i].force_n[0], 0.25);
    EXPECT_DOUBLE_EQ(readings[i].force_n[2], 12.0);
  }
  EXPECT_EQ(client.stats().missed, 0u);
  // The backend is read on the owner's thread only.
  for (const auto id : backend.threads()) EXPECT_EQ(id, std::this_thread::get_id());
}

TEST(OptoForceEmulatorTest, PublishSampleIsOnlyForExternalPacing) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, SelfPaced());
  EXPECT_THROW(emulator.PublishSample(), Error);
  EXPECT_THROW(emulator.ApplyPendingCommands(), Error);
}

TEST(OptoForceEmulatorTest, HonoursTheSampleCountExternallyPaced) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, External());
  OptoForceUdpClient client(ClientFor(emulator));
  const std::uint32_t c0 = StartStream(client, emulator, 5);
  std::vector<bool> in_stream;
  for (int i = 0; i < 8; ++i) in_stream.push_back(emulator.PublishSample());
  EXPECT_THAT(in_stream, ElementsAre(true, true, true, true, true, false, false, false));
  EXPECT_FALSE(emulator.streaming());
  EXPECT_EQ(client.WaitForSample(c0 + 4, kLong).counter, c0 + 5);
  EXPECT_FALSE(client.streaming());
  EXPECT_EQ(client.stats().received, 5u);
  EXPECT_EQ(emulator.stats().packets, 5u);
  EXPECT_EQ(emulator.stats().samples, 8u);
}

TEST(OptoForceEmulatorTest, HonoursTheSampleCountSelfPaced) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, SelfPaced(10));
  OptoForceUdpClient client(ClientFor(emulator));
  StartStream(client, emulator, 3);
  EXPECT_TRUE(emulator.WaitForStreaming(false, kLong));
  EXPECT_EQ(emulator.stats().packets, 3u);
  EXPECT_EQ(client.WaitForSample(2, kLong).counter, 3u);
  EXPECT_FALSE(client.streaming());
  EXPECT_EQ(client.stats().received, 3u);
}

TEST(OptoForceEmulatorTest, ANewStartReplacesTheStream) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, External());
  OptoForceUdpClient client(ClientFor(emulator));
  const std::uint32_t c0 = StartStream(client, emulator);
  Publish(emulator, 3);
  EXPECT_EQ(client.WaitForSample(c0 + 2, kLong).counter, c0 + 3);
  const std::uint64_t requests = emulator.stats().requests;
  client.Stop();
  ASSERT_TRUE(emulator.WaitForRequests(requests + 1, kLong));
  EXPECT_FALSE(emulator.PublishSample());  // the counter runs on while stopped
  EXPECT_FALSE(emulator.PublishSample());
  const std::uint32_t c1 = StartStream(client, emulator);
  EXPECT_EQ(c1, c0 + 5);
  Publish(emulator, 3);
  const OptoForceReading last = client.WaitForSample(c1 + 2, kLong);
  EXPECT_EQ(last.counter, c1 + 3);
  EXPECT_EQ(last.sequence, 3u);          // sequence restarts with each stream
  EXPECT_EQ(client.stats().missed, 0u);  // the pause between streams is no gap
  EXPECT_EQ(client.stats().received, 6u);
}

TEST(OptoForceEmulatorTest, DropEveryNthIsCountedAsMissed) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, External());
  OptoForceUdpFaults faults;
  faults.drop_every_nth = 7;
  emulator.SetFaults(faults);
  OptoForceUdpClient client(ClientFor(emulator));
  const std::uint32_t c0 = StartStream(client, emulator);
  Publish(emulator, 30);  // sequences 7, 14, 21, 28 dropped
  EXPECT_EQ(client.WaitForSample(c0 + 29, kLong).counter, c0 + 30);
  const OptoForceUdpClientStats stats = client.stats();
  EXPECT_EQ(stats.received, 26u);
  EXPECT_EQ(stats.missed, 4u);
  EXPECT_EQ(stats.reordered, 0u);
  EXPECT_EQ(stats.duplicate, 0u);
  EXPECT_EQ(emulator.stats().dropped, 4u);
}

TEST(OptoForceEmulatorTest, SwappedNeighboursAreCountedAsReordered) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, External());
  OptoForceUdpFaults faults;
  faults.reorder_every_nth = 5;
  emulator.SetFaults(faults);
  OptoForceUdpClient client(ClientFor(emulator));
  const std::uint32_t c0 = StartStream(client, emulator);
  Publish(emulator, 22);  // 5, 10, 15, 20 arrive after 6, 11, 16, 21
  EXPECT_EQ(client.WaitForSample(c0 + 21, kLong).counter, c0 + 22);
  const OptoForceUdpClientStats stats = client.stats();
  EXPECT_EQ(stats.received, 18u);
  EXPECT_EQ(stats.missed, 4u);  // the late ones are dropped, so they are missing
  EXPECT_EQ(stats.reordered, 4u);
  EXPECT_EQ(stats.duplicate, 0u);
  EXPECT_EQ(emulator.stats().reordered, 4u);
  std::vector<std::uint32_t> expected;
  for (std::uint32_t n = 1; n <= 22; ++n) {
    if (n % 5 != 0) expected.push_back(c0 + n);
  }
  EXPECT_THAT(Counters(client.Drain()), ElementsAreArray(expected));
}

TEST(OptoForceEmulatorTest, DuplicatesAreCountedAndDropped) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, External());
  OptoForceUdpFaults faults;
  faults.duplicate_every_nth = 3;
  emulator.SetFaults(faults);
  OptoForceUdpClient client(ClientFor(emulator));
  const std::uint32_t c0 = StartStream(client, emulator);
  Publish(emulator, 20);  // 3, 6, ..., 18 sent twice
  EXPECT_EQ(client.WaitForSample(c0 + 19, kLong).counter, c0 + 20);
  const OptoForceUdpClientStats stats = client.stats();
  EXPECT_EQ(stats.received, 20u);
  EXPECT_EQ(stats.duplicate, 6u);
  EXPECT_EQ(stats.missed, 0u);
  EXPECT_EQ(emulator.stats().duplicated, 6u);
  EXPECT_EQ(emulator.stats().datagrams_sent, 26u);
}

// Drops `samples` packets with probability p, then sends one clean packet to end on; returns
// the number the emulator dropped and checks the client counted exactly those.
std::uint64_t RunSeededDrops(std::uint64_t seed) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, External());
  OptoForceUdpFaults faults;
  faults.drop_probability = 0.2;
  faults.seed = seed;
  emulator.SetFaults(faults);
  OptoForceUdpClient client(ClientFor(emulator));
  const std::uint32_t c0 = StartStream(client, emulator);
  Publish(emulator, 100);
  emulator.SetFaults({});
  Publish(emulator, 1);
  EXPECT_EQ(client.WaitForSample(c0 + 100, kLong).counter, c0 + 101);
  const std::uint64_t dropped = emulator.stats().dropped;
  EXPECT_EQ(client.stats().missed, dropped);
  EXPECT_EQ(client.stats().received, 101 - dropped);
  return dropped;
}

TEST(OptoForceEmulatorTest, SeededRandomDropsAreRepeatableAndCounted) {
  const std::uint64_t first = RunSeededDrops(42);
  EXPECT_GT(first, 0u);
  EXPECT_LT(first, 100u);
  EXPECT_EQ(RunSeededDrops(42), first);
}

TEST(OptoForceEmulatorTest, PausedStreamIsASensorLoss) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, SelfPaced(10));
  OptoForceUdpClientOptions options = ClientFor(emulator, "finger B");
  options.stale_after = 150ms;
  OptoForceUdpClient client(options);
  client.Start();
  client.WaitForNextSample(kLong);
  OptoForceUdpFaults faults;
  faults.paused = true;
  emulator.SetFaults(faults);
  // A sample or two may still be in flight; then the sensor is lost.
  std::string message;
  for (int attempt = 0; attempt < 100 && message.empty(); ++attempt) {
    try {
      client.WaitForNextSample(kLong);
    } catch (const Error& error) {
      EXPECT_EQ(error.code(), ErrorCode::kUnavailable);
      message = error.what();
    }
  }
  EXPECT_THAT(message, AllOf(HasSubstr("finger B"), HasSubstr("lost")));
  EXPECT_FALSE(client.healthy());
  EXPECT_EQ(client.stats().losses, 1u);
  EXPECT_TRUE(emulator.streaming());  // the DAQ still thinks it streams

  emulator.SetFaults({});
  EXPECT_TRUE(Eventually([&] { return client.healthy(); }));
  EXPECT_GT(client.stats().missed, 0u);
  EXPECT_EQ(client.stats().missed, emulator.stats().suppressed);
}

TEST(OptoForceEmulatorTest, LatencyDelaysEveryDatagram) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, External());
  OptoForceUdpFaults faults;
  faults.latency = 50ms;
  emulator.SetFaults(faults);
  OptoForceUdpClient client(ClientFor(emulator));
  const std::uint32_t c0 = StartStream(client, emulator);
  const auto published = std::chrono::steady_clock::now();
  Publish(emulator, 3);
  const OptoForceReading last = client.WaitForSample(c0 + 2, kLong);
  EXPECT_EQ(last.counter, c0 + 3);
  for (const OptoForceReading& reading : client.Drain()) {
    EXPECT_GE(reading.received_at - published, 50ms);  // a lower bound: the delay is enforced
  }
  EXPECT_EQ(client.stats().received, 3u);
}

TEST(OptoForceEmulatorTest, StatusFlagsOverloadAndSensorFailure) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, External());
  OptoForceUdpClient client(ClientFor(emulator));
  const std::uint32_t c0 = StartStream(client, emulator);

  backend.set_force({45.0, 39.0, -50.0});
  emulator.PublishSample();
  OptoForceReading reading = client.WaitForSample(c0, kLong);
  EXPECT_EQ(reading.status, kStatusOverloadFx | kStatusOverloadFz);
  EXPECT_DOUBLE_EQ(reading.force_n[0], 40.0);  // clipped at the range
  EXPECT_DOUBLE_EQ(reading.force_n[1], 39.0);
  EXPECT_DOUBLE_EQ(reading.force_n[2], -40.0);
  EXPECT_TRUE(client.healthy());  // overload is no sensor fault

  backend.set_force({1.0, std::nan(""), 0.0});
  emulator.PublishSample();
  reading = client.WaitForSample(c0 + 1, kLong);
  EXPECT_EQ(reading.status, kStatusSensorFailure);
  EXPECT_EQ(reading.force_n, (std::array<double, 3>{0.0, 0.0, 0.0}));
  EXPECT_FALSE(client.healthy());

  backend.set_force({1.0, 2.0, 3.0});
  backend.set_throw_on_read(true);
  emulator.PublishSample();  // the backend's exception stays in the emulator
  reading = client.WaitForSample(c0 + 2, kLong);
  EXPECT_EQ(reading.status, kStatusSensorFailure);
  EXPECT_EQ(emulator.stats().backend_errors, 1u);

  backend.set_throw_on_read(false);
  emulator.PublishSample();
  reading = client.WaitForSample(c0 + 3, kLong);
  EXPECT_EQ(reading.status, 0u);
  EXPECT_DOUBLE_EQ(reading.force_n[2], 3.0);
  EXPECT_TRUE(client.healthy());
  EXPECT_EQ(client.stats().faulted, 2u);
}

TEST(OptoForceEmulatorTest, CounterWrapsAcrossTheStream) {
  FakeBackend backend;
  OptoForceUdpEmulatorOptions options = External();
  options.initial_counter = 0xFFFFFFFDu;
  OptoForceUdpEmulator emulator(backend, options);
  OptoForceUdpClient client(ClientFor(emulator));
  StartStream(client, emulator);
  Publish(emulator, 5);
  EXPECT_EQ(client.WaitForSample(1, kLong).counter, 2u);
  EXPECT_THAT(Counters(client.Drain()), ElementsAre(0xFFFFFFFEu, 0xFFFFFFFFu, 0u, 1u, 2u));
  EXPECT_EQ(client.stats().missed, 0u);
  EXPECT_EQ(client.stats().reordered, 0u);
}

TEST(OptoForceEmulatorTest, GarbageDoesNotDisturbTheEmulator) {
  FakeBackend backend;
  OptoForceUdpEmulator emulator(backend, External());
  RawSender raw(emulator.port());
  const std::vector<Bytes> garbage{
      {},                                                      // empty
      {0x12, 0x34, 0x00, 0x02, 0x00, 0x00, 0x00},              // 7 bytes
      {0x12, 0x34, 0x00, 0x02, 0x00, 0x00, 0x00, 0x00, 0x00},  // 9 bytes
      Bytes(1000, 0x12),                                       // oversized
      {0x43, 0x21, 0x00, 0x02, 0x00, 0x00, 0x00, 0x00},        // wrong header
      {0x12, 0x34, 0x00, 0x99, 0x00, 0x00, 0x00, 0x00},        // unknown command
      {0x12, 0x34, 0x00, 0x81, 0x00, 0x00, 0x00, 0x07},        // filter index 7
      {0x12, 0x34, 0x00, 0x82, 0x00, 0x00, 0x00, 0x05},        // speed 5 ms: not offered
      {0x12, 0x34, 0x00, 0x42, 0x00, 0x00, 0x00, 0x01},        // bias word neither FF nor 0
  };
  for (const Bytes& bytes : garbage) raw.Send(bytes);
  ASSERT_TRUE(emulator.WaitForRequests(garbage.size(), kLong));
  EXPECT_EQ(emulator.stats().bad_requests, garbage.size());
  EXPECT_FALSE(emulator.streaming());
  EXPECT_EQ(emulator.filter_index(), 4);
  EXPECT_EQ(emulator.sample_period_ms(), 1);
  EXPECT_EQ(emulator.ApplyPendingCommands(), 0u);
  EXPECT_TRUE(backend.events().empty());

  // A stream runs undisturbed while the garbage keeps coming.
  OptoForceUdpClient client(ClientFor(emulator));
  const std::uint32_t c0 = StartStream(client, emulator);
  for (int i = 0; i < 10; ++i) {
    raw.Send(garbage[static_cast<std::size_t>(i) % garbage.size()]);
    emulator.PublishSample();
  }
  EXPECT_EQ(client.WaitForSample(c0 + 9, kLong).counter, c0 + 10);
  EXPECT_EQ(client.stats().received, 10u);
  EXPECT_EQ(client.stats().missed, 0u);
  EXPECT_TRUE(emulator.WaitForRequests(garbage.size() + 1 + 10, kLong));
  EXPECT_EQ(emulator.stats().bad_requests, garbage.size() + 10);
}

TEST(OptoForceEmulatorTest, RejectsBadOptionsAndFaults) {
  FakeBackend backend;
  OptoForceUdpEmulatorOptions options;
  options.sample_period_ms = 2;
  EXPECT_THROW(OptoForceUdpEmulator(backend, options), Error);
  OptoForceUdpEmulator emulator(backend, External());
  OptoForceUdpFaults faults;
  faults.drop_probability = 1.5;
  EXPECT_THROW(emulator.SetFaults(faults), Error);
  faults.drop_probability = 0.0;
  faults.latency = -1ms;
  EXPECT_THROW(emulator.SetFaults(faults), Error);
}

}  // namespace
}  // namespace liftgym::bridge::optoforce
