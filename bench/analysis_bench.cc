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

#include "engine/common/allocator_tuning.h"
#include "engine/model/analyzer.h"
#include "engine/model/bundle.h"
#include "engine/model/clip_analysis.h"
#include "engine/model/trainer.h"
#include "engine/motion/bvh.h"

namespace circumplex {
namespace {

constexpr int kFrames = 680;

std::string DataDir() {
  const char* env = std::getenv("CIRCUMPLEX_DATA_DIR");
  return env && *env ? env : CIRCUMPLEX_DEFAULT_DATA_DIR;
}

struct Input {
  std::shared_ptr<const Model> model;
  std::optional<Clip> clip;
  std::string error;
};

// The clip's frames repeated until there are `frames` of them.
Clip Tiled(const Clip& clip, int frames) {
  const size_t joints = static_cast<size_t>(clip.num_joints());
  const size_t translated = static_cast<size_t>(clip.skeleton().num_translated_joints());
  std::vector<Eigen::Quaterniond> rotations;
  std::vector<Eigen::Vector3d> translations;
  for (int f = 0; f < frames; ++f) {
    const size_t src = static_cast<size_t>(f % clip.num_frames());
    rotations.insert(rotations.end(), clip.local_rotations().begin() + src * joints,
                     clip.local_rotations().begin() + (src + 1) * joints);
    translations.insert(translations.end(), clip.translations().begin() + src * translated,
                        clip.translations().begin() + (src + 1) * translated);
  }
  return std::move(Clip::Create(clip.skeleton(), clip.frame_time_s(), frames,
                                std::move(rotations), std::move(translations)))
      .value();
}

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
    ClipPrediction p = PredictClip(*in.model, *features);
    benchmark::DoNotOptimize(p);
  }
  state.SetLabel(std::to_string(features->windows.num_windows()) + " windows");
}
BENCHMARK(BM_PredictClip)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace circumplex

// The allocator is tuned as in the server and the CLIs (allocator_tuning.h);
// CIRCUMPLEX_DEFAULT_MALLOC=1 measures glibc's defaults instead.
int main(int argc, char** argv) {
  circumplex::TuneAllocatorForEngine();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
