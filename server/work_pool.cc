#include "server/work_pool.h"

#include <algorithm>
#include <utility>

namespace circumplex::server {

WorkPool::WorkPool(int num_threads, int queue_length) : queue_length_(std::max(0, queue_length)) {
  num_threads = std::max(1, num_threads);
  capacity_ = num_threads + queue_length_;
  threads_.reserve(num_threads);
  for (int i = 0; i < num_threads; ++i) threads_.emplace_back([this] { Run(); });
}

WorkPool::~WorkPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (std::thread& t : threads_) t.join();
}

WorkPool::Slot& WorkPool::Slot::operator=(Slot&& other) noexcept {
  if (this != &other) {
    Release();
    pool_ = other.pool_;
    other.pool_ = nullptr;
  }
  return *this;
}

void WorkPool::Slot::Release() {
  if (pool_ == nullptr) return;
  std::lock_guard<std::mutex> lock(pool_->mu_);
  --pool_->pending_;
  pool_ = nullptr;
}

WorkPool::Slot WorkPool::TryReserve() {
  std::lock_guard<std::mutex> lock(mu_);
  if (stopping_ || pending_ >= capacity_) return Slot();
  ++pending_;
  return Slot(this);
}

void WorkPool::Post(Slot slot, std::function<void()> task) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    // The place passes from the slot to the task: Run frees it.
    slot.pool_ = nullptr;
    queue_.push_back(std::move(task));
  }
  cv_.notify_one();
}

bool WorkPool::TryPost(std::function<void()> task) {
  Slot slot = TryReserve();
  if (!slot.valid()) return false;
  Post(std::move(slot), std::move(task));
  return true;
}

bool WorkPool::HasCapacity() const {
  std::lock_guard<std::mutex> lock(mu_);
  return !stopping_ && pending_ < capacity_;
}

int WorkPool::pending() const {
  std::lock_guard<std::mutex> lock(mu_);
  return pending_;
}

int WorkPool::busy() const {
  std::lock_guard<std::mutex> lock(mu_);
  return busy_;
}

int64_t WorkPool::completed() const {
  std::lock_guard<std::mutex> lock(mu_);
  return completed_;
}

void WorkPool::Run() {
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      // Drain before stopping: an accepted task owes its call a Finish.
      if (queue_.empty()) return;
      task = std::move(queue_.front());
      queue_.pop_front();
      ++busy_;
    }
    task();
    // Destroy the task's captures before freeing its slot, so a full pool
    // never holds more clips than its capacity.
    task = nullptr;
    std::lock_guard<std::mutex> lock(mu_);
    --busy_;
    --pending_;
    ++completed_;
  }
}

}  // namespace circumplex::server
