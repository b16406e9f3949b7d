#pragma once

// Test helpers: a fake robot behind the RTDE emulator, a raw loopback socket that speaks bytes,
// and polling with a safety-net timeout.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "support/poll.h"
#include "liftgym/bridge/rtde/rtde_emulator.h"
#include "liftgym/bridge/rtde/rtde_protocol.h"

namespace liftgym::bridge::rtde::testing {

using Bytes = std::vector<std::uint8_t>;
using namespace std::chrono_literals;

/// Safety net for waits; never a statement about speed.
inline constexpr auto kSafetyNet = std::chrono::milliseconds(5000);

/// Polls pred every millisecond until true or the timeout; returns pred's last value.
inline bool WaitUntil(const std::function<bool()>& pred,
                      std::chrono::milliseconds timeout = kSafetyNet) {
  return liftgym::testing::PollUntil(pred, timeout);
}

/// A robot whose outputs the test sets and whose inputs and watchdog calls it records.
class FakeRobot : public RtdeRobotBackend {
 public:
  RtdeRobotOutputs Outputs() override {
    std::lock_guard lock(mutex_);
    ++outputs_calls_;
    RtdeRobotOutputs o = outputs_;
    o.timestamp = time_;
    return o;
  }
  void OnInputs(const RtdeRobotInputs& inputs) override {
    std::lock_guard lock(mutex_);
    last_inputs_ = inputs;
    ++input_calls_;
  }
  void OnWatchdogTimeout() override {
    std::lock_guard lock(mutex_);
    ++watchdog_timeouts_;
  }

  void Edit(const std::function<void(RtdeRobotOutputs&)>& edit) {
    std::lock_guard lock(mutex_);
    edit(outputs_);
  }
  void AdvanceTime(double dt) {
    std::lock_guard lock(mutex_);
    time_ += dt;
  }
  int outputs_calls() const {
    std::lock_guard lock(mutex_);
    return outputs_calls_;
  }
  int input_calls() const {
    std::lock_guard lock(mutex_);
    return input_calls_;
  }
  int watchdog_timeouts() const {
    std::lock_guard lock(mutex_);
    return watchdog_timeouts_;
  }
  RtdeRobotInputs last_inputs() const {
    std::lock_guard lock(mutex_);
    return last_inputs_;
  }

 private:
  mutable std::mutex mutex_;
  RtdeRobotOutputs outputs_;
  double time_ = 0.0;
  int outputs_calls_ = 0;
  int input_calls_ = 0;
  int watchdog_timeouts_ = 0;
  RtdeRobotInputs last_inputs_;
};

/// A loopback TCP connection driven byte by byte, independent of the library's client.
class RawSocket {
 public:
  explicit RawSocket(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ < 0 || ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
      throw std::runtime_error("raw socket cannot connect to port " + std::to_string(port));
    }
  }
  ~RawSocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawSocket(const RawSocket&) = delete;
  RawSocket& operator=(const RawSocket&) = delete;

  void Send(const Bytes& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) throw std::runtime_error("raw socket send failed");
      sent += static_cast<std::size_t>(n);
    }
  }
  void Send(const std::string& text) { Send(Bytes(text.begin(), text.end())); }

  /// Exactly n bytes, or fewer if the peer closed or the timeout passed.
  Bytes ReadBytes(std::size_t n, std::chrono::milliseconds timeout = kSafetyNet) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (pending_.size() < n && Fill(deadline)) {
    }
    const std::size_t take = std::min(n, pending_.size());
    Bytes out(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(take));
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(take));
    return out;
  }

  /// The next whole package (header included), framed by its size field.
  std::optional<Bytes> ReadPackageBytes(std::chrono::milliseconds timeout = kSafetyNet) {
    Bytes header = ReadBytes(2, timeout);
    if (header.size() < 2) return std::nullopt;
    const std::size_t size = static_cast<std::size_t>((header[0] << 8) | header[1]);
    Bytes rest = ReadBytes(size < 2 ? 0 : size - 2, timeout);
    header.insert(header.end(), rest.begin(), rest.end());
    if (header.size() != size) return std::nullopt;
    return header;
  }

  /// One text line without its "\n".
  std::optional<std::string> ReadLine(std::chrono::milliseconds timeout = kSafetyNet) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      for (std::size_t i = 0; i < pending_.size(); ++i) {
        if (pending_[i] == '\n') {
          std::string line(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(i));
          pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(i + 1));
          return line;
        }
      }
      if (!Fill(deadline)) return std::nullopt;
    }
  }

  /// True once the peer has closed the connection (after draining what it sent).
  bool WaitClosed(std::chrono::milliseconds timeout = kSafetyNet) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (Fill(deadline)) pending_.clear();
    return closed_;
  }

 private:
  // Reads what is there; false on close or timeout.
  bool Fill(std::chrono::steady_clock::time_point deadline) {
    if (closed_) return false;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return false;
    std::uint8_t buf[4096];
    ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
    if (n <= 0) {
      closed_ = true;
      return false;
    }
    pending_.insert(pending_.end(), buf, buf + n);
    return true;
  }

  int fd_ = -1;
  Bytes pending_;
  bool closed_ = false;
};

inline Bytes Ascii(Bytes head, const std::string& text) {
  head.insert(head.end(), text.begin(), text.end());
  return head;
}

}  // namespace liftgym::bridge::rtde::testing
