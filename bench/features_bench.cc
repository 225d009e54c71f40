// Feature extraction time: ComputeWindowFeatures (forward kinematics, 37
// basic features, 121 windowed statistics) on one core.
// Goal: well under 5 ms for a 680-frame 30 Hz clip, the paper's synthesis
// example (5 ms is the whole analysis budget, clustering and regression
// included). Report the median of the 5 repetitions:
//   build-release/bench/features_bench
// Uses a real Bandai-Namco clip when ../shared/data is present (or
// CIRCUMPLEX_DATA_DIR says where), else a synthetic clip of the same size.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "engine/features/features.h"
#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/humanoid.h"
#include "engine/motion/resample.h"

namespace circumplex {
namespace {

std::string DataDir() {
  const char* env = std::getenv("CIRCUMPLEX_DATA_DIR");
  return env && *env ? env : CIRCUMPLEX_DEFAULT_DATA_DIR;
}

struct Input {
  std::optional<Clip> clip;  // at 30 Hz
  HumanoidMap map;
  BodyMetrics body;
  std::string source;
};

// Real data: a Bandai-Namco walk, mapped, measured and resampled.
std::optional<Input> LoadBandai() {
  auto clip = LoadBvhClip(DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_happy_001.bvh");
  if (!clip.ok()) return std::nullopt;
  auto map = MapHumanoid(clip->skeleton());
  if (!map.ok()) return std::nullopt;
  const std::vector<Eigen::Vector3d> world = WorldPositions(*clip);
  auto body = MeasureBody(*clip, *map, Span<const Eigen::Vector3d>(world));
  if (!body.ok()) return std::nullopt;
  auto clip_30hz = ResampleClip(*clip, kAnalysisRateHz);
  if (!clip_30hz.ok()) return std::nullopt;
  Input in;
  in.clip.emplace(std::move(clip_30hz).value());
  in.map = *map;
  in.body = *body;
  in.source = "bandai";
  return in;
}

// Fallback: a star skeleton (every part directly under the pelvis, 6
// channels each) swinging its limbs, 1.7 m tall, Y up, metres.
Input Synthetic(int frames) {
  using C = ChannelType;
  std::vector<JointDesc> joints(kNumBodyParts);
  for (int p = 0; p < kNumBodyParts; ++p) {
    joints[p].name = BodyPartName(static_cast<BodyPart>(p));
    joints[p].parent = p == 0 ? -1 : 0;
    joints[p].channels = {C::kXposition, C::kYposition, C::kZposition,
                          C::kZrotation, C::kXrotation, C::kYrotation};
    joints[p].offset = Eigen::Vector3d(0.1 * (p % 3 - 1), 0.1 * (p % 7) - 0.4, 0.05 * (p % 2));
  }
  Skeleton skeleton = std::move(Skeleton::Create(std::move(joints))).value();
  std::vector<Eigen::Quaterniond> rotations(static_cast<size_t>(frames) * kNumBodyParts,
                                            Eigen::Quaterniond::Identity());
  std::vector<Eigen::Vector3d> translations(rotations.size());
  for (int f = 0; f < frames; ++f) {
    const double t = f / kAnalysisRateHz;
    for (int p = 0; p < kNumBodyParts; ++p) {
      const Eigen::Vector3d swing(0.05 * std::sin(3 * t + p), 0.03 * std::cos(5 * t + p),
                                  0.2 * std::sin(2 * M_PI * t + 0.5 * p));
      translations[static_cast<size_t>(f) * kNumBodyParts + p] =
          p == 0 ? Eigen::Vector3d(0.3 * std::sin(0.5 * t), 0.95, 1.2 * t)
                 : skeleton.offset(p) + swing;
    }
    rotations[static_cast<size_t>(f) * kNumBodyParts] =
        Eigen::AngleAxisd(0.4 * t, Eigen::Vector3d::UnitY());
  }
  Input in;
  in.clip.emplace(std::move(Clip::Create(std::move(skeleton), 1.0 / kAnalysisRateHz, frames,
                                         std::move(rotations), std::move(translations)))
                      .value());
  for (int p = 0; p < kNumBodyParts; ++p) in.map.joint[p] = p;
  in.body.height_units = 1.7;
  in.body.height_m = 1.7;
  in.body.metres_per_unit = 1.0;
  in.source = "synthetic";
  return in;
}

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
  return std::move(Clip::Create(clip.skeleton(), clip.frame_time_s(), frames, std::move(rotations),
                                std::move(translations)))
      .value();
}

void Run(benchmark::State& state, const Input& in, const Clip& clip) {
  auto probe = ComputeWindowFeatures(clip, in.map, in.body);
  if (!probe.ok()) {
    state.SkipWithError(probe.status().ToString().c_str());
    return;
  }
  for (auto _ : state) {
    auto features = ComputeWindowFeatures(clip, in.map, in.body);
    benchmark::DoNotOptimize(features);
  }
  state.SetLabel(in.source + ", " + std::to_string(clip.num_frames()) + " frames, " +
                 std::to_string(clip.num_joints()) + " joints");
}

const Input& GetInput() {
  static const Input* input = [] {
    std::optional<Input> bandai = LoadBandai();
    return new Input(bandai ? std::move(*bandai) : Synthetic(180));
  }();
  return *input;
}

// The clip as it is (about 6 s of a Bandai-Namco walk).
void BM_FeaturesClip(benchmark::State& state) {
  const Input& in = GetInput();
  Run(state, in, *in.clip);
}
BENCHMARK(BM_FeaturesClip)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly();

// 680 frames, the length of the paper's timing example.
void BM_Features680Frames(benchmark::State& state) {
  const Input& in = GetInput();
  static const Clip* clip = new Clip(Tiled(*in.clip, 680));
  Run(state, in, *clip);
}
BENCHMARK(BM_Features680Frames)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();

// Forward kinematics alone on the same 680 frames, to separate its share.
void BM_ForwardKinematics680Frames(benchmark::State& state) {
  const Input& in = GetInput();
  static const Clip* clip = new Clip(Tiled(*in.clip, 680));
  std::vector<Eigen::Vector3d> out(static_cast<size_t>(clip->num_frames()) * clip->num_joints());
  for (auto _ : state) {
    ComputeWorldPositions(*clip, Span<Eigen::Vector3d>(out));
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ForwardKinematics680Frames)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();

}  // namespace
}  // namespace circumplex

BENCHMARK_MAIN();
