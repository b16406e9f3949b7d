#pragma once

// Polling with a safety-net timeout, for tests that wait on threads, sockets or emulators.

#include <chrono>
#include <functional>
#include <thread>

namespace liftgym::testing {

/// Checks `pred` every millisecond until it holds or `timeout` passes; returns its last value.
/// The timeout is a safety net, never a statement about speed.
inline bool PollUntil(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

}  // namespace liftgym::testing
