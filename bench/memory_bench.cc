// Resident memory per decoded byte of AnalyzeClip and Stylize, the engine's
// part of what the server charges a call against its in-flight budget
// (server/inflight_budget.h). A clip (kPeakCases) is tiled to `frames`
// frames; the counter resident_per_decoded is the rise of the process's
// peak resident set (VmHWM, reset through /proc/self/clear_refs after
// trimming the heap) over the clip's decoded size (frames x channels x 8
// bytes), and bytes_per_value the same rise per channel value. One
// iteration each: a second would reuse the heap the first left. The
// allocator is tuned as the server tunes it (bench/support/bench_main.cc);
// CIRCUMPLEX_DEFAULT_MALLOC=1 measures glibc's defaults. Run from a
// Release build:
//   build-release/bench/memory_bench
//
// What Stylize returns counts too. Its output clip (quaternions and
// translations, 56 bytes a joint-frame against the 48 decoded of a
// 6-channel joint, so 1.17x the decoded input at the same tempo) is in the
// rise, and a slower edit returns more frames than it was given
// (output_frames says). resident_per_decoded_in_out divides the rise by the
// decoded values of the input and the output together, the figure that
// stays comparable whatever the tempo.
//
// What an edit holds at its peak. The analyses of a clip longer than one
// span never hold its world positions or its whole body track: each span's
// track is made by forward kinematics (Analyze: 0.28x in all), and so are
// the rules' tracks of a clip of more than 1,024 keyframes (RuleTracks). A
// later pass edits its input in place, each pass warps its output in place
// (made with room for the slowest tempo the edit allows), the keyframes'
// changes are held compactly from the IK on, and the warped input that
// later passes are judged against is made frame by frame. Both edits now
// peak in their second pass while it changes its input in place (1.17x or
// 1.25x): that pass's changes and the first pass's (kept to remake it,
// 0.1x each), the input's feet (pins for LockFeet and floor bounds, 0.2x)
// and the analyses' small per-window and per-keyframe vectors.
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

// `run` returns the frames of the clip it returns (0 for none), or -1 when
// the engine failed.
// The clips the benchmarks tile, and the word each Stylize aims at: a walk
// whose edit keeps the tempo, and a dev-set arm raise whose edit slows it
// and whose first pass is redone with the tempo alone (its spatial edit
// adds a rotation jump at the tiles' seams), the loop's costliest path.
struct PeakCase {
  const char* clip;
  const char* word;
};
constexpr PeakCase kPeakCases[] = {
    {"bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh", "sad"},
    {"bandai-namco-2-dev/bvh/dataset-2_raise-up-left-hand_active_001.bvh", "tired"},
};

template <typename Run>
void MeasurePeak(benchmark::State& state, Run run) {
  const std::shared_ptr<const Model> model = [] {
    auto m = LoadBundle(std::string(CIRCUMPLEX_SOURCE_DIR) + "/models/default.bundle");
    return m.ok() ? *m : nullptr;
  }();
  if (model == nullptr) return state.SkipWithError("no models/default.bundle");
  const PeakCase& peak_case = kPeakCases[state.range(1)];
  Result<Clip> source = LoadBvhClip(bench::DataDir() + "/" + peak_case.clip);
  if (!source.ok()) return state.SkipWithError("no shared data");
  const Clip clip = bench::Tiled(*source, static_cast<int>(state.range(0)));
  const int64_t values = static_cast<int64_t>(clip.num_frames()) * clip.skeleton().num_channels();
  int64_t rise = 0;
  int output_frames = 0;
  for (auto _ : state) {
    const int64_t before = ResetPeak();
    output_frames = run(*model, clip, peak_case);
    if (output_frames < 0) return state.SkipWithError("the engine failed");
    rise = StatusBytes("VmHWM") - before;
  }
  const int64_t output_values =
      static_cast<int64_t>(output_frames) * clip.skeleton().num_channels();
  state.counters["resident_per_decoded"] = static_cast<double>(rise) / (8.0 * values);
  state.counters["resident_per_decoded_in_out"] =
      static_cast<double>(rise) / (8.0 * (values + output_values));
  state.counters["output_frames"] = output_frames;
  state.counters["bytes_per_value"] = static_cast<double>(rise) / values;
  state.counters["peak_rise_MiB"] = static_cast<double>(rise) / (1 << 20);
}

void BM_AnalyzePeak(benchmark::State& state) {
  MeasurePeak(state, [](const Model& model, const Clip& clip, const PeakCase&) {
    auto report = AnalyzeClip(model, clip, {});
    benchmark::DoNotOptimize(report);
    return report.ok() ? 0 : -1;
  });
}
BENCHMARK(BM_AnalyzePeak)->Args({20000, 0})->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_StylizePeak(benchmark::State& state) {
  MeasurePeak(state, [](const Model& model, const Clip& clip, const PeakCase& peak_case) {
    StylizeOptions options;
    options.target = WordPoint(*FindWord(peak_case.word));
    auto result = Stylize(model, clip, options);
    benchmark::DoNotOptimize(result);
    return result.ok() ? result->clip.num_frames() : -1;
  });
}
BENCHMARK(BM_StylizePeak)
    ->Args({20000, 0})
    ->Args({20000, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace circumplex

// main(): bench/support/bench_main.cc.
