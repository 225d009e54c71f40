// Resident memory per decoded byte of AnalyzeClip and Stylize, the engine's
// part of what the server charges a call against its in-flight budget
// (server/inflight_budget.h). A Bandai-Namco walk (30 Hz, 132 channels) is
// tiled to `frames` frames; the counter resident_per_decoded is the rise of
// the process's peak resident set (VmHWM, reset through
// /proc/self/clear_refs after trimming the heap) over the clip's decoded
// size (frames x channels x 8 bytes), and bytes_per_value the same rise per
// channel value. One iteration each: a second would reuse the heap the
// first left. The allocator is tuned as the server tunes it
// (bench/support/bench_main.cc); CIRCUMPLEX_DEFAULT_MALLOC=1 measures
// glibc's defaults. Run from a Release build:
//   build-release/bench/memory_bench
//
// What bounds Stylize from below: the output clip it returns (quaternions
// and translations, 1.17x the decoded values of a 6-channel-joint clip) is
// alive while the output is validated, and the validation's window matrix
// alone is 0.92x (121 doubles per 30 Hz frame). Under 2x therefore needs an
// analysis that never holds a whole clip's matrix (features made and
// consumed a span of windows at a time), not only fewer copies.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "bench/support/bench_data.h"
#include "engine/model/analyzer.h"
#include "engine/model/bundle.h"
#include "engine/model/emotion_space.h"
#include "engine/motion/bvh.h"
#include "engine/synthesis/stylize.h"

namespace circumplex {
namespace {

// A "Vm...:" line of /proc/self/status, in bytes; 0 when unreadable.
int64_t StatusBytes(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::stoll(line.substr(key.size() + 1)) * 1024;
  }
  return 0;
}

// Trims the heap and resets the peak to the current resident set.
int64_t ResetPeak() {
  malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
  return StatusBytes("VmRSS");
}

template <typename Run>
void MeasurePeak(benchmark::State& state, Run run) {
  const std::shared_ptr<const Model> model = [] {
    auto m = LoadBundle(std::string(CIRCUMPLEX_SOURCE_DIR) + "/models/default.bundle");
    return m.ok() ? *m : nullptr;
  }();
  if (model == nullptr) return state.SkipWithError("no models/default.bundle");
  Result<Clip> source =
      LoadBvhClip(bench::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh");
  if (!source.ok()) return state.SkipWithError("no shared data");
  const Clip clip = bench::Tiled(*source, static_cast<int>(state.range(0)));
  const int64_t values = static_cast<int64_t>(clip.num_frames()) * clip.skeleton().num_channels();
  int64_t rise = 0;
  for (auto _ : state) {
    const int64_t before = ResetPeak();
    if (!run(*model, clip)) return state.SkipWithError("the engine failed");
    rise = StatusBytes("VmHWM") - before;
  }
  state.counters["resident_per_decoded"] = static_cast<double>(rise) / (8.0 * values);
  state.counters["bytes_per_value"] = static_cast<double>(rise) / values;
  state.counters["peak_rise_MiB"] = static_cast<double>(rise) / (1 << 20);
}

void BM_AnalyzePeak(benchmark::State& state) {
  MeasurePeak(state, [](const Model& model, const Clip& clip) {
    auto report = AnalyzeClip(model, clip, {});
    benchmark::DoNotOptimize(report);
    return report.ok();
  });
}
BENCHMARK(BM_AnalyzePeak)->Arg(20000)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_StylizePeak(benchmark::State& state) {
  MeasurePeak(state, [](const Model& model, const Clip& clip) {
    StylizeOptions options;
    options.target = WordPoint(*FindWord("sad"));
    auto result = Stylize(model, clip, options);
    benchmark::DoNotOptimize(result);
    return result.ok();
  });
}
BENCHMARK(BM_StylizePeak)->Arg(20000)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace circumplex

// main(): bench/support/bench_main.cc.
