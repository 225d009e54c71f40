// WorkPool: a fixed set of engine threads with a bounded queue.
//
// gRPC's callback threads must never run the optimiser (they also serve
// every other call's reads and writes), so reactors hand engine work to this
// pool. Admission is all-or-nothing and never blocks: TryPost refuses a task
// when every thread is busy and the queue already holds queue_length tasks,
// and the caller answers RESOURCE_EXHAUSTED at once. That bounds memory
// (each queued task holds a whole clip) and turns overload into a fast,
// retryable error instead of a growing backlog.
//
// A call reserves its slot before its clip is uploaded (TryReserve) and
// posts into it once the clip is complete (Post, which cannot fail), so the
// clips a server buffers are bounded by threads + queue_length whatever
// the clients do: a call that is still uploading counts as queued.
//
// Tasks must not throw. The destructor runs every task already accepted (a
// reactor waits for its task to call Finish, so dropping one would hang the
// call) and joins the threads; stop posting before destroying the pool.
#ifndef CIRCUMPLEX_SERVER_WORK_POOL_H_
#define CIRCUMPLEX_SERVER_WORK_POOL_H_

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace circumplex::server {

class WorkPool final {
 public:
  // num_threads >= 1; queue_length >= 0 (0: accept only when a thread is idle).
  WorkPool(int num_threads, int queue_length);
  ~WorkPool();
  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  // A claim on one of the threads + queue_length places. Move-only; a slot
  // that is never posted frees its place when destroyed.
  class Slot final {
   public:
    Slot() = default;
    Slot(Slot&& other) noexcept : pool_(other.pool_) { other.pool_ = nullptr; }
    Slot& operator=(Slot&& other) noexcept;
    ~Slot() { Release(); }
    bool valid() const { return pool_ != nullptr; }

   private:
    friend class WorkPool;
    explicit Slot(WorkPool* pool) : pool_(pool) {}
    void Release();
    WorkPool* pool_ = nullptr;
  };

  // A slot, or an invalid one when every place is taken.
  Slot TryReserve();
  // Queues `task` in `slot`'s place (slot must be valid); the place frees
  // when the task has run and its captures are destroyed.
  void Post(Slot slot, std::function<void()> task);
  // TryReserve + Post; false when full.
  bool TryPost(std::function<void()> task);

  // Whether TryReserve would succeed now (a hint: another caller may take
  // the place first).
  bool HasCapacity() const;

  int num_threads() const { return static_cast<int>(threads_.size()); }
  int queue_length() const { return queue_length_; }
  // Places taken: reserved, queued or running.
  int pending() const;
  // Threads running a task now.
  int busy() const;
  // Tasks run to the end so far.
  int64_t completed() const;

 private:
  void Run();

  const int queue_length_;
  int capacity_ = 0;  // threads + queue_length
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> queue_;  // guarded by mu_
  int pending_ = 0;                          // guarded by mu_
  int busy_ = 0;                             // guarded by mu_
  int64_t completed_ = 0;                    // guarded by mu_
  bool stopping_ = false;                    // guarded by mu_
  std::vector<std::thread> threads_;
};

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_WORK_POOL_H_
