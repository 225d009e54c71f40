// WorkPool: bounded admission, every accepted task runs, drain on destroy.
#include "server/work_pool.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

namespace circumplex::server {
namespace {

// A latch the test opens to release blocked tasks.
class Gate {
 public:
  void Wait() {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [this] { return open_; });
  }
  void Open() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      open_ = true;
    }
    cv_.notify_all();
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool open_ = false;
};

TEST(WorkPoolValidity, RefusesWhenThreadsAndQueueAreFull) {
  Gate gate;
  std::atomic<int> ran{0};
  {
    WorkPool pool(2, 3);
    EXPECT_EQ(pool.num_threads(), 2);
    EXPECT_EQ(pool.queue_length(), 3);
    for (int i = 0; i < 5; ++i) {
      EXPECT_TRUE(pool.TryPost([&] {
        gate.Wait();
        ++ran;
      })) << i;
    }
    EXPECT_FALSE(pool.HasCapacity());
    EXPECT_FALSE(pool.TryPost([&] { ++ran; }));
    EXPECT_EQ(pool.pending(), 5);
    gate.Open();
  }  // the destructor drains
  EXPECT_EQ(ran, 5);
}

TEST(WorkPoolValidity, ZeroQueueAcceptsOnlyIdleThreads) {
  Gate gate;
  WorkPool pool(1, 0);
  EXPECT_TRUE(pool.TryPost([&] { gate.Wait(); }));
  EXPECT_FALSE(pool.TryPost([] {}));
  gate.Open();
  // The slot frees once the task returns.
  const auto start = std::chrono::steady_clock::now();
  while (pool.pending() > 0 && std::chrono::steady_clock::now() - start < std::chrono::seconds(5)) {
    std::this_thread::yield();
  }
  EXPECT_EQ(pool.pending(), 0);
  EXPECT_TRUE(pool.TryPost([] {}));
}

TEST(WorkPoolValidity, ReservedSlotsCountAndFreeWhenDropped) {
  WorkPool pool(1, 1);
  WorkPool::Slot a = pool.TryReserve();
  WorkPool::Slot b = pool.TryReserve();
  ASSERT_TRUE(a.valid());
  ASSERT_TRUE(b.valid());
  EXPECT_FALSE(pool.TryReserve().valid());
  EXPECT_FALSE(pool.TryPost([] {}));
  EXPECT_EQ(pool.pending(), 2);
  { WorkPool::Slot dropped = std::move(b); }  // never posted: the place frees
  EXPECT_FALSE(b.valid());
  EXPECT_EQ(pool.pending(), 1);
  std::atomic<bool> ran{false};
  pool.Post(std::move(a), [&] { ran = true; });
  EXPECT_FALSE(a.valid());
  const auto start = std::chrono::steady_clock::now();
  while (pool.pending() > 0 && std::chrono::steady_clock::now() - start < std::chrono::seconds(5)) {
    std::this_thread::yield();
  }
  EXPECT_TRUE(ran);
  EXPECT_EQ(pool.pending(), 0);
}

TEST(WorkPool, NonPositiveSizesAreClamped) {
  WorkPool pool(0, -4);
  EXPECT_EQ(pool.num_threads(), 1);
  EXPECT_EQ(pool.queue_length(), 0);
}

TEST(WorkPool, RunsManyTasksOnItsOwnThreads) {
  std::atomic<int> ran{0};
  std::atomic<bool> on_caller{false};
  const auto caller = std::this_thread::get_id();
  {
    WorkPool pool(2, 1000);
    for (int i = 0; i < 1000; ++i) {
      ASSERT_TRUE(pool.TryPost([&] {
        if (std::this_thread::get_id() == caller) on_caller = true;
        ++ran;
      }));
    }
  }
  EXPECT_EQ(ran, 1000);
  EXPECT_FALSE(on_caller);
}

TEST(WorkPool, CapturesAreReleasedBeforeTheSlotFrees) {
  // A full pool must never hold more clips than its capacity: a task's
  // captures die before pending() drops.
  auto payload = std::make_shared<int>(1);
  std::weak_ptr<int> weak = payload;
  WorkPool pool(1, 0);
  ASSERT_TRUE(pool.TryPost([p = std::move(payload)] {}));
  const auto start = std::chrono::steady_clock::now();
  while (pool.pending() > 0 && std::chrono::steady_clock::now() - start < std::chrono::seconds(5)) {
    std::this_thread::yield();
  }
  EXPECT_TRUE(weak.expired());
}

}  // namespace
}  // namespace circumplex::server
