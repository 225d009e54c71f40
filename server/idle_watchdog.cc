#include "server/idle_watchdog.h"

#include <algorithm>
#include <utility>

namespace circumplex::server {
namespace {

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

IdleWatch::IdleWatch(std::function<void()> on_idle)
    : on_idle_(std::move(on_idle)), last_ns_(NowNs()) {}

void IdleWatch::Touch() { last_ns_.store(NowNs(), std::memory_order_relaxed); }

void IdleWatch::Stop() {
  std::lock_guard<std::mutex> lock(mu_);
  stopped_ = true;
  on_idle_ = nullptr;
}

void IdleWatch::Fire() {
  std::lock_guard<std::mutex> lock(mu_);
  if (stopped_ || on_idle_ == nullptr) return;
  std::function<void()> callback = std::move(on_idle_);
  on_idle_ = nullptr;
  stopped_ = true;
  callback();  // under mu_: Stop waits for it
}

IdleWatchdog::IdleWatchdog(std::chrono::milliseconds timeout) : timeout_(timeout) {
  if (timeout_.count() > 0) thread_ = std::thread([this] { Run(); });
}

IdleWatchdog::~IdleWatchdog() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::shared_ptr<IdleWatch> IdleWatchdog::Watch(std::function<void()> on_idle) {
  auto watch = std::make_shared<IdleWatch>(std::move(on_idle));
  if (timeout_.count() > 0) {
    std::lock_guard<std::mutex> lock(mu_);
    watches_.push_back(watch);
  }
  return watch;
}

void IdleWatchdog::Run() {
  // Scanning a few times per timeout bounds the overshoot to a quarter of it.
  const auto tick =
      std::clamp(timeout_ / 4, std::chrono::milliseconds(5), std::chrono::milliseconds(250));
  const int64_t timeout_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout_).count();
  std::unique_lock<std::mutex> lock(mu_);
  while (!stopping_) {
    cv_.wait_for(lock, tick, [this] { return stopping_; });
    if (stopping_) break;
    const int64_t now = NowNs();
    std::vector<std::shared_ptr<IdleWatch>> expired;
    auto keep = watches_.begin();
    for (auto& w : watches_) {
      if (w->stopped()) continue;
      if (now - w->last_activity_ns() >= timeout_ns) {
        expired.push_back(std::move(w));
      } else {
        *keep++ = std::move(w);
      }
    }
    watches_.erase(keep, watches_.end());
    // Callbacks run without the list's lock, so reactors may register
    // meanwhile.
    lock.unlock();
    for (auto& w : expired) w->Fire();
    expired.clear();
    lock.lock();
  }
}

}  // namespace circumplex::server
