// Stylize cost on one core, and how it grows with clip length.
// Budget (issue): a 680-frame 30 Hz clip in at most 100 ms, goal 30 ms. The
// clips are a Bandai-Namco walk played forwards and backwards until they
// hold 170, 680 or 2720 frames (no seam, the same skeleton), edited towards
// "happy" (the costliest of the four test targets: it moves the hands most)
// with the default options and the committed model. Counters give the
// per-stage split in milliseconds per call (CPU-bound, one thread) and the
// solver work. Run from a Release build:
//   build-release/bench/stylize_bench --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true   (one command line)
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench/support/bench_data.h"
#include "engine/model/bundle.h"
#include "engine/motion/bvh.h"
#include "engine/synthesis/stylize.h"

namespace circumplex {
namespace {

using bench::DataDir;

const Model* BenchModel() {
  static const std::shared_ptr<const Model> model = [] {
    Result<std::shared_ptr<const Model>> m =
        LoadBundle(std::string(CIRCUMPLEX_SOURCE_DIR) + "/models/default.bundle");
    return m.ok() ? *m : nullptr;
  }();
  return model.get();
}

// The walk, ping-ponged to `frames` frames.
std::optional<Clip> BenchClip(int frames) {
  Result<Clip> source =
      LoadBvhClip(DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh");
  if (!source.ok() || source->num_frames() < 2) return std::nullopt;
  const Clip& s = *source;
  const int n = s.num_frames(), joints = s.num_joints();
  const int slots = s.skeleton().num_translated_joints();
  std::vector<Eigen::Quaterniond> rotations;
  std::vector<Eigen::Vector3d> translations;
  rotations.reserve(static_cast<size_t>(frames) * joints);
  translations.reserve(static_cast<size_t>(frames) * slots);
  const int period = 2 * (n - 1);
  for (int f = 0; f < frames; ++f) {
    const int p = f % period;
    const int src = p < n ? p : period - p;
    for (int j = 0; j < joints; ++j) rotations.push_back(s.local_rotation(src, j));
    for (int k = 0; k < slots; ++k) {
      translations.push_back(s.translations()[static_cast<size_t>(src) * slots + k]);
    }
  }
  Result<Clip> clip = Clip::Create(s.skeleton(), s.frame_time_s(), frames, std::move(rotations),
                                   std::move(translations));
  if (!clip.ok()) return std::nullopt;
  return std::move(clip).value();
}

void BM_Stylize(benchmark::State& state) {
  const Model* model = BenchModel();
  std::optional<Clip> clip = BenchClip(static_cast<int>(state.range(0)));
  if (model == nullptr || !clip) {
    state.SkipWithError("models/default.bundle or the shared data is missing");
    return;
  }
  StylizeOptions options;
  options.target = WordPoint(*FindWord("happy"));
  options.max_passes = static_cast<int>(state.range(1));
  StylizeTimings sum;
  StylizeDiagnostics diag;
  int calls = 0;
  for (auto _ : state) {
    Result<StylizeResult> r = Stylize(*model, *clip, options);
    if (!r.ok()) {
      state.SkipWithError(r.status().ToString().c_str());
      return;
    }
    sum.analysis_s += r->timings.analysis_s;
    sum.rules_s += r->timings.rules_s;
    sum.ik_s += r->timings.ik_s;
    sum.interpolation_s += r->timings.interpolation_s;
    sum.validation_s += r->timings.validation_s;
    diag = r->diagnostics;
    ++calls;
    benchmark::DoNotOptimize(r->achieved);
  }
  const double ms = 1e3 / calls;
  state.counters["analysis_ms"] = sum.analysis_s * ms;
  state.counters["rules_ms"] = sum.rules_s * ms;
  state.counters["ik_ms"] = sum.ik_s * ms;
  state.counters["interp_ms"] = sum.interpolation_s * ms;
  state.counters["valid_ms"] = sum.validation_s * ms;
  state.counters["keyframes"] = diag.keyframes;
  state.counters["passes"] = diag.passes;
  state.counters["rule_iters"] = diag.rule_iterations;
  state.SetComplexityN(state.range(0));
}
// Frames x passes (1: the single pass of the paper; 5: the default closed
// loop, StylizeOptions::max_passes, which stops as soon as a pass lands
// within pass_tolerance of the target). Both grow linearly with the length.
BENCHMARK(BM_Stylize)
    ->ArgsProduct({{170, 680, 2720}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK(BM_Stylize)
    ->ArgsProduct({{170, 680, 2720}, {StylizeOptions{}.max_passes}})
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

// Issue 12's emotion curve: one pass on the 680-frame clip towards a single
// target (arg 0: happy) or a 3-key curve over its 22.6 s (arg 1: neutral,
// happy, angry); each keyframe then computes its own desired shift. Budget:
// the curve costs at most 10% more.
void BM_StylizeCurve(benchmark::State& state) {
  const Model* model = BenchModel();
  std::optional<Clip> clip = BenchClip(680);
  if (model == nullptr || !clip) {
    state.SkipWithError("models/default.bundle or the shared data is missing");
    return;
  }
  StylizeOptions options;
  options.max_passes = 1;
  options.target = WordPoint(*FindWord("happy"));
  if (state.range(0) == 1) {
    options.curve.keys = {{0.0, AffectPoint{}},
                          {11.0, WordPoint(*FindWord("happy"))},
                          {22.0, WordPoint(*FindWord("angry"))}};
  }
  for (auto _ : state) {
    Result<StylizeResult> r = Stylize(*model, *clip, options);
    if (!r.ok()) {
      state.SkipWithError(r.status().ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(r->achieved);
  }
}
BENCHMARK(BM_StylizeCurve)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace circumplex

// main(): bench/support/bench_main.cc (the allocator tuned as in the server
// and the CLIs, then Google Benchmark).
