#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>

#include "liftgym/server/thread_pool.h"

namespace liftgym::server {
namespace {

TEST(ThreadPool, ParallelForVisitsEveryIndexOnce) {
  ThreadPool pool(2);
  std::vector<std::atomic<int>> hits(1000);
  pool.ParallelFor(hits.size(), [&](std::size_t i) { hits[i].fetch_add(1); });
  for (auto& h : hits) EXPECT_EQ(h.load(), 1);
}

TEST(ThreadPool, NestedParallelForFromWorkersDoesNotDeadlock) {
  ThreadPool pool(2);
  std::atomic<int> total{0};
  std::atomic<int> outer_done{0};
  for (int k = 0; k < 8; ++k) {
    pool.Submit([&] {
      pool.ParallelFor(50, [&](std::size_t) { total.fetch_add(1); });
      outer_done.fetch_add(1);
    });
  }
  while (outer_done.load() < 8) std::this_thread::yield();
  EXPECT_EQ(total.load(), 400);
}

TEST(ThreadPool, RunsOnSeveralThreads) {
  ThreadPool pool(2);
  std::mutex m;
  std::set<std::thread::id> ids;
  std::atomic<int> arrived{0};
  // Both tasks wait for each other, which only completes when two threads run them at once.
  pool.ParallelFor(2, [&](std::size_t) {
    {
      std::lock_guard lock(m);
      ids.insert(std::this_thread::get_id());
    }
    arrived.fetch_add(1);
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (arrived.load() < 2 && std::chrono::steady_clock::now() < give_up) std::this_thread::yield();
  });
  EXPECT_EQ(ids.size(), 2u);
}

}  // namespace
}  // namespace liftgym::server
