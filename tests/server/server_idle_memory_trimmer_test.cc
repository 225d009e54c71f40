// IdleMemoryTrimmer against a scripted activity: it trims once after work
// completes and the server stays idle for the delay, never while work is
// pending, not again without new work (unless the live heap falls), and
// not when work keeps arriving between its looks.
#include "server/idle_memory_trimmer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace circumplex::server {
namespace {

using std::chrono::milliseconds;

struct Script {
  std::atomic<int> pending{0};
  std::atomic<int64_t> completed{0};
  std::atomic<int> trims{0};
  std::atomic<int64_t> heap{-1};
  IdleMemoryTrimmer::Activity Now() const {
    return {pending.load(), completed.load(), heap.load()};
  }
};

// Waits up to `limit` for `trims` to reach `want`.
bool WaitForTrims(const Script& s, int want, milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (s.trims.load() < want && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  return s.trims.load() >= want;
}

TEST(IdleMemoryTrimmer, TrimsOnceAfterWorkThenIdle) {
  Script s;
  IdleMemoryTrimmer trimmer(
      milliseconds(100), [&] { return s.Now(); }, [&] { ++s.trims; });
  // Nothing has run yet: no trim however long it idles.
  std::this_thread::sleep_for(milliseconds(400));
  EXPECT_EQ(s.trims.load(), 0);
  s.pending = 1;
  std::this_thread::sleep_for(milliseconds(400));
  EXPECT_EQ(s.trims.load(), 0) << "trimmed while work was pending";
  s.completed = 1;
  s.pending = 0;
  ASSERT_TRUE(WaitForTrims(s, 1, milliseconds(5000)));
  EXPECT_EQ(trimmer.trims(), 1);
  // Idle on, with no new work: no second trim.
  std::this_thread::sleep_for(milliseconds(500));
  EXPECT_EQ(s.trims.load(), 1);
  // New work, then idle again: one more.
  s.completed = 2;
  ASSERT_TRUE(WaitForTrims(s, 2, milliseconds(5000)));
}

TEST(IdleMemoryTrimmer, WorkArrivingBetweenLooksKeepsItFromTrimming) {
  Script s;
  IdleMemoryTrimmer trimmer(
      milliseconds(400), [&] { return s.Now(); }, [&] { ++s.trims; });
  // Short calls every 30 ms: pending is 0 at most looks, but completions
  // keep changing, so the server never counts as idle.
  const auto end = std::chrono::steady_clock::now() + milliseconds(1500);
  while (std::chrono::steady_clock::now() < end) {
    ++s.completed;
    std::this_thread::sleep_for(milliseconds(30));
  }
  EXPECT_EQ(s.trims.load(), 0);
  ASSERT_TRUE(WaitForTrims(s, 1, milliseconds(5000)));
}

// Memory freed while idle, with no new work (connections torn down after
// the trim): a fall of the live heap by kHeapDropToTrim trims again, once.
TEST(IdleMemoryTrimmer, AFallingHeapWhileIdleTrimsAgain) {
  Script s;
  s.heap = 100 << 20;
  IdleMemoryTrimmer trimmer(
      milliseconds(100), [&] { return s.Now(); }, [&] { ++s.trims; });
  std::this_thread::sleep_for(milliseconds(200));  // the trimmer has taken its start
  s.completed = 1;
  ASSERT_TRUE(WaitForTrims(s, 1, milliseconds(5000)));
  // A small fall is not worth a trim.
  s.heap = (100 << 20) - IdleMemoryTrimmer::kHeapDropToTrim / 2;
  std::this_thread::sleep_for(milliseconds(400));
  EXPECT_EQ(s.trims.load(), 1);
  s.heap = 60 << 20;
  ASSERT_TRUE(WaitForTrims(s, 2, milliseconds(5000)));
  std::this_thread::sleep_for(milliseconds(400));
  EXPECT_EQ(s.trims.load(), 2) << "trimmed again without a new fall";
}

}  // namespace
}  // namespace circumplex::server
