#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace liftgym::server {

/// A fixed set of worker threads running submitted tasks in FIFO order.
class ThreadPool {
 public:
  /// threads == 0 picks std::thread::hardware_concurrency().
  explicit ThreadPool(std::size_t threads);
  ~ThreadPool();  ///< finishes queued tasks, then joins
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  std::size_t size() const { return workers_.size(); }
  void Submit(std::function<void()> task);

  /// Runs body(i) for i in [0, count) on the calling thread and on idle workers, and returns
  /// when all are done. Safe to call from a worker: the caller never waits for an index that no
  /// thread has started, so nested use cannot deadlock. body must not throw.
  void ParallelFor(std::size_t count, const std::function<void(std::size_t)>& body);

 private:
  void WorkerLoop();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> tasks_;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace liftgym::server
