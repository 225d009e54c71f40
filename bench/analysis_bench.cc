// Analysis time of one clip with a trained model, on one core.
// Goal (issue 3): at most 5 ms for a 680-frame 30 Hz clip, features,
// clusters and regression included. The clip is a Bandai-Namco walk tiled
// to 680 frames; the model is models/default.bundle (or, when absent, one
// trained on the shared manifest without evaluation). Run from a Release
// build and report the median:
//   build-release/bench/analysis_bench --benchmark_repetitions=5
// BM_AnalyzeClip is the whole of AnalyzeClip (humanoid map, feature
// extraction, pose descriptors, prediction); BM_PredictClip is the model
// part alone (normalise, assign clusters, predict), on features extracted
// once.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench/support/bench_data.h"
#include "engine/model/analyzer.h"
#include "engine/model/bundle.h"
#include "engine/model/clip_analysis.h"
#include "engine/model/trainer.h"
#include "engine/motion/bvh.h"

namespace circumplex {
namespace {

using bench::DataDir;
using bench::Tiled;

constexpr int kFrames = 680;

struct Input {
  std::shared_ptr<const Model> model;
  std::optional<Clip> clip;
  std::string error;
};

Input Load() {
  Input in;
  const std::string bundle = std::string(CIRCUMPLEX_SOURCE_DIR) + "/models/default.bundle";
  if (std::filesystem::exists(bundle)) {
    auto model = LoadBundle(bundle);
    if (!model.ok()) {
      in.error = model.status().ToString();
      return in;
    }
    in.model = *model;
  } else {
    auto manifest = LoadManifest(DataDir() + "/bandai-namco-1/emotions.csv");
    if (!manifest.ok()) {
      in.error = "no models/default.bundle and no shared data";
      return in;
    }
    TrainingOptions options;
    options.evaluate = false;
    auto model = TrainModel(*manifest, options);
    if (!model.ok()) {
      in.error = model.status().ToString();
      return in;
    }
    in.model = std::make_shared<const Model>(std::move(model).value());
  }
  auto clip = LoadBvhClip(DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_happy_001.bvh");
  if (!clip.ok()) {
    in.error = clip.status().ToString();
    return in;
  }
  in.clip.emplace(Tiled(*clip, kFrames));
  return in;
}

const Input& GetInput() {
  static const Input* input = new Input(Load());
  return *input;
}

void BM_AnalyzeClip(benchmark::State& state) {
  const Input& in = GetInput();
  if (!in.error.empty()) {
    state.SkipWithError(in.error.c_str());
    return;
  }
  for (auto _ : state) {
    auto report = AnalyzeClip(*in.model, *in.clip);
    benchmark::DoNotOptimize(report);
  }
  state.SetLabel(std::to_string(kFrames) + " frames at 30 Hz, window stride 1");
}
BENCHMARK(BM_AnalyzeClip)->Unit(benchmark::kMillisecond);

void BM_PredictClip(benchmark::State& state) {
  const Input& in = GetInput();
  if (!in.error.empty()) {
    state.SkipWithError(in.error.c_str());
    return;
  }
  auto features = ExtractClipFeatures(*in.clip);
  if (!features.ok()) {
    state.SkipWithError(features.status().ToString().c_str());
    return;
  }
  for (auto _ : state) {
    Result<ClipPrediction> p = PredictClip(*in.model, *features);
    benchmark::DoNotOptimize(p);
  }
  state.SetLabel(std::to_string(features->windows.num_windows()) + " windows");
}
BENCHMARK(BM_PredictClip)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace circumplex

// main(): bench/support/bench_main.cc (the allocator tuned as in the server
// and the CLIs, then Google Benchmark).
