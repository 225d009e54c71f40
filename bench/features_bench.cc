// Feature extraction time: ComputeWindowFeatures (forward kinematics, 37
// basic features, 121 windowed statistics) on one core.
// Goal: well under 5 ms for a 680-frame 30 Hz clip, the paper's synthesis
// example (5 ms is the whole analysis budget, clustering and regression
// included). Report the median of the 5 repetitions:
//   build-release/bench/features_bench
// Also the one-window evaluator the stylizer differentiates
// (EvaluateWindowFeatures on a 35-frame window, all 121 columns or a
// 20-column subset, double and Jet<double, 8>): the stylizer's budget for a
// 680-frame clip (136 keyframes, several solver iterations each) is 100 ms
// including IK, so one evaluation must cost microseconds.
// Uses a real Bandai-Namco clip when ../shared/data is present (or
// CIRCUMPLEX_DATA_DIR says where), else a synthetic clip of the same size.
#include <benchmark/benchmark.h>
#include <ceres/jet.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "bench/support/bench_data.h"
#include "engine/features/basic_features.h"
#include "engine/features/body_track.h"
#include "engine/features/features.h"
#include "engine/features/window_evaluator.h"
#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/humanoid.h"
#include "engine/motion/resample.h"

namespace circumplex {
namespace {

using bench::DataDir;
using bench::Tiled;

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

// The 37 basic features' per-frame series alone on the same 680 frames
// (no forward kinematics), the part shared with the window evaluator.
void BM_FrameSeries680Frames(benchmark::State& state) {
  const Input& in = GetInput();
  static const Clip* clip = new Clip(Tiled(*in.clip, 680));
  auto track = BuildBodyTrack(*clip, in.map, in.body);
  if (!track.ok()) {
    state.SkipWithError(track.status().ToString().c_str());
    return;
  }
  for (auto _ : state) {
    auto series = features_internal::ComputeFrameSeries(*track);
    benchmark::DoNotOptimize(series);
  }
}
BENCHMARK(BM_FrameSeries680Frames)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();

// ---- One window (the stylizer's cost function) ----

using Jet8 = ceres::Jet<double, 8>;

// A plausible cluster's selection: Body, Effort, Shape and Space columns.
std::vector<int> Subset20() {
  std::vector<int> columns;
  for (const char* name : {"hip_ground_distance.mean",
                           "hip_ground_minus_foot_hip.std",
                           "hand_hand_distance.max",
                           "hand_head_distance_left.mean",
                           "hand_head_distance_right.min",
                           "hand_hip_distance_left.std",
                           "hand_chest_distance_right.mean",
                           "torso_height.mean",
                           "hand_speed_left.max",
                           "hand_speed_right.mean",
                           "pelvis_speed.std",
                           "hand_acceleration_left.max",
                           "jerk.std",
                           "volume_5_joints.mean",
                           "volume_upper_body.max",
                           "volume_all_joints.std",
                           "area_per_second.mean",
                           "total_distance.value",
                           "total_volume.value",
                           "deceleration_peaks.value"}) {
    columns.push_back(FindFeature(name));
  }
  return columns;
}

const BodyTrack& GetTrack680() {
  static const BodyTrack* track = [] {
    const Input& in = GetInput();
    const Clip clip = Tiled(*in.clip, 680);
    return new BodyTrack(std::move(BuildBodyTrack(clip, in.map, in.body)).value());
  }();
  return *track;
}

// The window of keyframe 340 with the context `columns` need.
WindowTrack BaseWindow(const std::vector<int>& columns) {
  const BodyTrack& track = GetTrack680();
  const int context = WindowContextFrames(Span<const int>(columns), track.frame_time_s);
  const int begin = 340 - kWindowFrames / 2;
  return std::move(MakeWindowTrack(track, begin, begin + kWindowFrames, context)).value();
}

// Rule g3's shape: 4 coefficients per hand, each moving its hand over the
// window (a cosine bump); only the hands are displaced.
WindowTrackT<Jet8> HandsJetWindow(const WindowTrack& base) {
  WindowTrackT<Jet8> w(base);
  const BodyPart hands[2] = {BodyPart::kLeftHand, BodyPart::kRightHand};
  for (int h = 0; h < 2; ++h) {
    w.Displace(hands[h]);
    for (int f = 0; f < w.num_frames(); ++f) {
      const double bump = 0.5 - 0.5 * std::cos(2.0 * M_PI * (f + 1) / (w.num_frames() + 1));
      Eigen::Matrix<Jet8, 3, 1>& p = w.displaced(f, hands[h]);
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d dir = 0.01 * bump * Eigen::Vector3d(1 + k, 2 - k, 0.5 * k);
        for (int a = 0; a < 3; ++a) p[a] += Jet8(0.0, 4 * h + k) * dir[a];
      }
    }
  }
  return w;
}

template <typename W, typename T>
void RunWindow(benchmark::State& state, const W& w, const std::vector<int>& columns, T*) {
  std::vector<T> out(columns.size());
  for (auto _ : state) {
    EvaluateWindowFeatures(w, Span<const int>(columns), out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::to_string(columns.size()) + " columns");
}

void BM_WindowDoubleAll(benchmark::State& state) {
  const std::vector<int> columns = AllFeatureColumns();
  RunWindow(state, BaseWindow(columns), columns, static_cast<double*>(nullptr));
}
void BM_WindowDoubleSubset20(benchmark::State& state) {
  const std::vector<int> columns = Subset20();
  RunWindow(state, BaseWindow(columns), columns, static_cast<double*>(nullptr));
}
void BM_WindowJet8All(benchmark::State& state) {
  const std::vector<int> columns = AllFeatureColumns();
  const WindowTrack base = BaseWindow(columns);
  RunWindow(state, HandsJetWindow(base), columns, static_cast<Jet8*>(nullptr));
}
void BM_WindowJet8Subset20(benchmark::State& state) {
  const std::vector<int> columns = Subset20();
  const WindowTrack base = BaseWindow(columns);
  RunWindow(state, HandsJetWindow(base), columns, static_cast<Jet8*>(nullptr));
}
// Building the hands' Jet window per evaluation, as a cost functor does.
void BM_WindowJet8Build(benchmark::State& state) {
  const WindowTrack base = BaseWindow(Subset20());
  for (auto _ : state) {
    WindowTrackT<Jet8> w = HandsJetWindow(base);
    benchmark::DoNotOptimize(w.displaced_positions().data());
  }
}
// One rule's prepared evaluator (columns the rule cannot move are held
// constant): rule g3 (hands, Jet<double, 8>), g1 (pelvis, Jet<double, 1>)
// and g4 (tempo: the frame time, Jet<double, 1>).
using Jet1 = ceres::Jet<double, 1>;

template <typename T>
void RunRule(benchmark::State& state, const WindowTrack& base, const std::vector<int>& columns,
             uint32_t parts, bool tempo, const WindowTrackT<T>& w) {
  auto evaluator = WindowFeatureEvaluator::Create(base, Span<const int>(columns), parts, tempo);
  if (!evaluator.ok()) {
    state.SkipWithError(evaluator.status().ToString().c_str());
    return;
  }
  std::vector<T> out(columns.size());
  for (auto _ : state) {
    evaluator->Evaluate(w, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::to_string(evaluator->varying_columns().size()) + " of " +
                 std::to_string(columns.size()) + " columns vary");
}

void BM_RuleHandsJet8Subset20(benchmark::State& state) {
  const std::vector<int> columns = Subset20();
  const WindowTrack base = BaseWindow(columns);
  RunRule(state, base, columns, PartBit(BodyPart::kLeftHand) | PartBit(BodyPart::kRightHand), false,
          HandsJetWindow(base));
}
void BM_RuleHandsJet8All(benchmark::State& state) {
  const std::vector<int> columns = AllFeatureColumns();
  const WindowTrack base = BaseWindow(columns);
  RunRule(state, base, columns, PartBit(BodyPart::kLeftHand) | PartBit(BodyPart::kRightHand), false,
          HandsJetWindow(base));
}
void BM_RulePelvisJet1Subset20(benchmark::State& state) {
  const std::vector<int> columns = Subset20();
  const WindowTrack base = BaseWindow(columns);
  WindowTrackT<Jet1> w(base);
  w.Displace(BodyPart::kPelvis);
  for (int f = 0; f < w.num_frames(); ++f) {
    const double bump = 0.5 - 0.5 * std::cos(2.0 * M_PI * (f + 1) / (w.num_frames() + 1));
    w.displaced(f, BodyPart::kPelvis).z() += Jet1(0.0, 0) * (-0.05 * bump);
  }
  RunRule(state, base, columns, PartBit(BodyPart::kPelvis), false, w);
}
void BM_RuleTempoJet1Subset20(benchmark::State& state) {
  const std::vector<int> columns = Subset20();
  const WindowTrack base = BaseWindow(columns);
  WindowTrackT<Jet1> w(base);
  w.set_frame_time_s(Jet1(base.frame_time_s, 0));
  RunRule(state, base, columns, 0, true, w);
}
BENCHMARK(BM_RuleHandsJet8Subset20)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();
BENCHMARK(BM_RuleHandsJet8All)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();
BENCHMARK(BM_RulePelvisJet1Subset20)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();
BENCHMARK(BM_RuleTempoJet1Subset20)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();

BENCHMARK(BM_WindowDoubleAll)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();
BENCHMARK(BM_WindowDoubleSubset20)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();
BENCHMARK(BM_WindowJet8All)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly();
BENCHMARK(BM_WindowJet8Subset20)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();
BENCHMARK(BM_WindowJet8Build)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();

}  // namespace
}  // namespace circumplex

BENCHMARK_MAIN();
