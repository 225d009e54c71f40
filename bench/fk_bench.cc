// Forward kinematics throughput, in joint transforms per second on one core.
// Goal (issue 2): at least 50 million joint transforms per second.
#include <benchmark/benchmark.h>

#include <string>

#include "bench/support/bench_data.h"
#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"

namespace circumplex {
namespace {

void RunFk(benchmark::State& state, const std::string& path) {
  Result<Clip> clip = LoadBvhClip(path);
  if (!clip.ok()) {
    state.SkipWithError(clip.status().ToString().c_str());
    return;
  }
  std::vector<Eigen::Vector3d> out(static_cast<size_t>(clip->num_frames()) * clip->num_joints());
  for (auto _ : state) {
    ComputeWorldPositions(*clip, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  const double transforms = static_cast<double>(clip->num_frames()) * clip->num_joints();
  state.counters["joint_transforms_per_s"] =
      benchmark::Counter(transforms, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_FkSample(benchmark::State& state) {
  RunFk(state, std::string(CIRCUMPLEX_SOURCE_DIR) + "/samples/131_01.bvh");
}
BENCHMARK(BM_FkSample)->Unit(benchmark::kMicrosecond);

void BM_FkBandai(benchmark::State& state) {
  RunFk(state, bench::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_happy_001.bvh");
}
BENCHMARK(BM_FkBandai)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace circumplex

BENCHMARK_MAIN();
