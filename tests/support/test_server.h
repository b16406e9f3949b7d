#pragma once

#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "liftgym/server/server.h"

namespace liftgym::testing {

/// A real server on a free loopback port, run on its own thread for the duration of a test.
class TestServer {
 public:
  explicit TestServer(server::ServerOptions options = {}) {
    options.bind = options.bind == server::ServerOptions{}.bind ? "tcp://127.0.0.1:*" : options.bind;
    options.log = [this](const std::string& line) {
      std::lock_guard lock(mutex_);
      log_.push_back(line);
    };
    server_ = std::make_unique<server::Server>(std::move(options));
    thread_ = std::thread([this] { server_->Run(); });
  }
  ~TestServer() {
    server_->Stop();
    thread_.join();
  }
  const std::string& endpoint() const { return server_->endpoint(); }
  std::vector<std::string> log() {
    std::lock_guard lock(mutex_);
    return log_;
  }
  bool LogContains(const std::string& needle) {
    for (const auto& line : log()) {
      if (line.find(needle) != std::string::npos) return true;
    }
    return false;
  }

 private:
  std::unique_ptr<server::Server> server_;
  std::thread thread_;
  std::mutex mutex_;
  std::vector<std::string> log_;
};

}  // namespace liftgym::testing
