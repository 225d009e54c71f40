#include "server/idle_memory_trimmer.h"

#include <algorithm>
#include <utility>

namespace circumplex::server {

IdleMemoryTrimmer::IdleMemoryTrimmer(std::chrono::milliseconds idle_delay,
                                     std::function<Activity()> activity, std::function<void()> trim)
    : idle_delay_(std::max(idle_delay, std::chrono::milliseconds(1))),
      activity_(std::move(activity)),
      trim_(std::move(trim)) {
  thread_ = std::thread([this] { Run(); });
}

IdleMemoryTrimmer::~IdleMemoryTrimmer() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

int64_t IdleMemoryTrimmer::trims() const {
  std::lock_guard<std::mutex> lock(mu_);
  return trims_;
}

void IdleMemoryTrimmer::Run() {
  using Clock = std::chrono::steady_clock;
  const auto tick = std::max(idle_delay_ / 4, std::chrono::milliseconds(50));
  const Activity start = activity_();
  int64_t seen = start.completed;        // completions when last looked
  int64_t trimmed_at = start.completed;  // completions at the last trim
  int64_t heap_high = start.heap_bytes;  // the most live heap since the last trim
  Clock::time_point idle_since = Clock::now();
  std::unique_lock<std::mutex> lock(mu_);
  while (!cv_.wait_for(lock, tick, [this] { return stopping_; })) {
    lock.unlock();
    const Activity now = activity_();
    const Clock::time_point t = Clock::now();
    heap_high = std::max(heap_high, now.heap_bytes);
    const bool heap_fell = now.heap_bytes >= 0 && heap_high - now.heap_bytes >= kHeapDropToTrim;
    if (now.pending > 0 || now.completed != seen) {
      // Busy, or work came and went between two looks: idle starts anew.
      seen = now.completed;
      idle_since = t;
    } else if ((now.completed != trimmed_at || heap_fell) && t - idle_since >= idle_delay_) {
      trim_();
      trimmed_at = now.completed;
      heap_high = now.heap_bytes;
      lock.lock();
      ++trims_;
      continue;
    }
    lock.lock();
  }
}

}  // namespace circumplex::server
