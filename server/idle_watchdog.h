// IdleWatchdog: closes streams whose client has gone quiet.
//
// A stranger can open a stream and send nothing (or stop half-way through
// an upload): the call holds a connection slot, and after its header a
// worker place, for as long as the client likes. gRPC has no per-stream
// idle limit, so each reactor registers an IdleWatch for its upload phase
// and touches it on every message; one thread scans the watches and fires
// a watch that has seen nothing for the timeout. Firing calls the reactor's
// callback once; the reactor decides under its own lock whether the call is
// still uploading, and if so finishes it with DEADLINE_EXCEEDED naming the
// limit.
//
// Lifetime: a reactor calls Stop() in OnDone before deleting itself. Stop
// waits for a callback in progress (the watch's mutex), and after it the
// callback never runs, so the watchdog cannot touch a deleted reactor. The
// callback must not call Stop, and the reactor must not hold its own lock
// while calling Stop (the callback takes that lock under the watch's).
#ifndef CIRCUMPLEX_SERVER_IDLE_WATCHDOG_H_
#define CIRCUMPLEX_SERVER_IDLE_WATCHDOG_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace circumplex::server {

class IdleWatch final {
 public:
  explicit IdleWatch(std::function<void()> on_idle);
  // Activity now: the idle time starts again.
  void Touch();
  // No callback after this returns (waits for one in progress).
  void Stop();

 private:
  friend class IdleWatchdog;
  int64_t last_activity_ns() const { return last_ns_.load(std::memory_order_relaxed); }
  bool stopped() const { return stopped_.load(std::memory_order_relaxed); }
  // Runs the callback unless stopped; at most once.
  void Fire();

  std::mutex mu_;
  std::function<void()> on_idle_;  // guarded by mu_; reset when fired or stopped
  std::atomic<bool> stopped_{false};
  std::atomic<int64_t> last_ns_;
};

class IdleWatchdog final {
 public:
  // timeout <= 0: watches never fire and no thread runs.
  explicit IdleWatchdog(std::chrono::milliseconds timeout);
  ~IdleWatchdog();  // joins the thread; watches not yet fired never fire
  IdleWatchdog(const IdleWatchdog&) = delete;
  IdleWatchdog& operator=(const IdleWatchdog&) = delete;

  // A watch that calls `on_idle` (on the watchdog's thread) after `timeout`
  // without a Touch.
  std::shared_ptr<IdleWatch> Watch(std::function<void()> on_idle);

  std::chrono::milliseconds timeout() const { return timeout_; }

 private:
  void Run();

  const std::chrono::milliseconds timeout_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;                            // guarded by mu_
  std::vector<std::shared_ptr<IdleWatch>> watches_;  // guarded by mu_
  std::thread thread_;
};

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_IDLE_WATCHDOG_H_
