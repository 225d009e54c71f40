// IdleMemoryTrimmer: gives the allocator's free memory back to the kernel
// once the server has been idle for a while.
//
// The engine's allocator tuning (engine/common/allocator_tuning.h) keeps
// freed buffers in the heap so busy calls reuse warm pages; the price is
// that the process stays at its peak, arena by arena (the soak's mixed load
// took VmRSS from 116 to 125 MB over two minutes with glibc's default
// arenas). When no work has been pending or run for `idle_delay`, and some
// ran since the last trim, this calls `trim` (ReleaseFreeMemory) once: an
// idle server's resident memory is its live heap again, and a busy one
// never pays the page faults. Memory freed after that trim without new work
// (connections of refused or finished calls torn down late) is trimmed too:
// an idle server trims again when its live heap has fallen kHeapDropToTrim
// below the highest it was since the last trim. Polls every idle_delay / 4
// (50 ms at least).
#ifndef CIRCUMPLEX_SERVER_IDLE_MEMORY_TRIMMER_H_
#define CIRCUMPLEX_SERVER_IDLE_MEMORY_TRIMMER_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>

namespace circumplex::server {

class IdleMemoryTrimmer final {
 public:
  struct Activity {
    int pending = 0;          // work reserved, queued or running now
    int64_t completed = 0;    // work finished so far (monotonic)
    int64_t heap_bytes = -1;  // live heap bytes now (HeapBytesInUse); -1: unknown
  };
  static constexpr int64_t kHeapDropToTrim = int64_t{16} << 20;

  // idle_delay > 0. `activity` and `trim` are called from the trimmer's
  // own thread and must be thread-safe.
  IdleMemoryTrimmer(std::chrono::milliseconds idle_delay, std::function<Activity()> activity,
                    std::function<void()> trim);
  ~IdleMemoryTrimmer();  // stops and joins the thread
  IdleMemoryTrimmer(const IdleMemoryTrimmer&) = delete;
  IdleMemoryTrimmer& operator=(const IdleMemoryTrimmer&) = delete;

  int64_t trims() const;  // trims done so far

 private:
  void Run();

  const std::chrono::milliseconds idle_delay_;
  const std::function<Activity()> activity_;
  const std::function<void()> trim_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;  // guarded by mu_
  int64_t trims_ = 0;      // guarded by mu_
  std::thread thread_;
};

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_IDLE_MEMORY_TRIMMER_H_
