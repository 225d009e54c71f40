// A minimal deterministic parallel loop for training.
//
// Tasks are handed out through an atomic counter, so any thread may run any
// index, but each index writes only its own pre-sized slot, so the results
// never depend on scheduling. No pool: training spawns threads a handful of
// times, each for seconds of work, so start-up cost does not matter.
#ifndef CIRCUMPLEX_ENGINE_MODEL_PARALLEL_FOR_H_
#define CIRCUMPLEX_ENGINE_MODEL_PARALLEL_FOR_H_

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace circumplex {

// Calls fn(i) for every i in [0, n) on up to num_threads threads (the
// calling thread is one of them). fn must not throw.
template <typename Fn>
void ParallelFor(int n, int num_threads, const Fn& fn) {
  const int threads = std::max(1, std::min(num_threads, n));
  std::atomic<int> next{0};
  auto worker = [&]() {
    for (int i = next.fetch_add(1); i < n; i = next.fetch_add(1)) fn(i);
  };
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_PARALLEL_FOR_H_
