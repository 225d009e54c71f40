// Full-body IK cost per keyframe solve, on real Bandai-Namco frames.
// Budget: a 680-frame clip has 136 keyframes and the whole stylisation must
// take <= 100 ms (goal 30 ms) on one core, so one IK solve should take
// <= 0.3 ms. The edit is the stylizer's typical one: hands moved 10 cm
// outwards, pelvis and head lowered 5 cm, both feet pinned where they were.
// Run from a Release build:
//   build-release/bench/ik_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "bench/support/bench_data.h"
#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/synthesis/ik.h"
#include "engine/synthesis/joint_limits.h"
#include "tests/support/bandai_map.h"

namespace circumplex {
namespace {

// The edit described at the top, for one frame (Y up, cm).
IkTargets EditTargets(const IkRig& rig, const HumanoidMap& map, const Clip& clip, int frame) {
  std::vector<Eigen::Vector3d> p(clip.num_joints());
  ComputeFramePose(clip, frame, p, {});
  IkTargets t;
  PinFeet(rig, p, true, true, &t);
  const Eigen::Vector3d down(0, -5, 0);
  t[IkEffector::kPelvis] = p[map[BodyPart::kPelvis]] + down;
  t[IkEffector::kHead] = p[map[BodyPart::kHead]] + down;
  for (auto [effector, part] : {std::pair{IkEffector::kLeftHand, BodyPart::kLeftHand},
                                std::pair{IkEffector::kRightHand, BodyPart::kRightHand}}) {
    Eigen::Vector3d out = p[map[part]] - p[map[BodyPart::kChest]];
    out.y() = 0.0;
    t[effector] = p[map[part]] + 10.0 * out.normalized();
  }
  return t;
}

struct Fixture {
  Clip clip;
  HumanoidMap map;
  IkRig rig;
  JointLimits limits;
};

std::optional<Fixture> Load(benchmark::State& state, const std::string& name) {
  Result<Clip> clip = LoadBvhClip(bench::DataDir() + "/bandai-namco-1/bvh/" + name);
  if (!clip.ok()) {
    state.SkipWithError(clip.status().ToString().c_str());
    return std::nullopt;
  }
  const HumanoidMap map = testing::BandaiMap(clip->skeleton());
  Result<IkRig> rig = IkRig::Create(clip->skeleton(), map);
  if (!rig.ok()) {
    state.SkipWithError(rig.status().ToString().c_str());
    return std::nullopt;
  }
  const Clip* clips[] = {&*clip};
  Result<JointLimits> limits = LearnJointLimits(Span<const Clip* const>(clips, 1),
                                                DefaultJointLimits(clip->skeleton(), map));
  if (!limits.ok()) {
    state.SkipWithError(limits.status().ToString().c_str());
    return std::nullopt;
  }
  return Fixture{std::move(clip).value(), map, std::move(rig).value(), std::move(limits).value()};
}

// One solve of the edit on one mid-clip walking frame, cold start.
void BM_IkSolveBandaiFrame(benchmark::State& state) {
  std::optional<Fixture> fx = Load(state, "dataset-1_walk_normal_001.bvh");
  if (!fx) return;
  const int frame = fx->clip.num_frames() / 2;
  const IkTargets targets = EditTargets(fx->rig, fx->map, fx->clip, frame);
  const IkOptions options;
  int iterations = 0;
  double error = 0.0;
  for (auto _ : state) {
    Result<IkSolution> s = SolveFrameIk(fx->rig, fx->clip, frame, targets, fx->limits, options);
    if (!s.ok()) {
      state.SkipWithError(s.status().ToString().c_str());
      return;
    }
    iterations = s->report.iterations;
    error = std::max(s->report.max_target_error_units, s->report.max_pin_error_units);
    benchmark::DoNotOptimize(s->local_rotations.data());
  }
  state.counters["lm_iterations"] = iterations;
  state.counters["max_error_cm"] = error;
}
BENCHMARK(BM_IkSolveBandaiFrame)->Unit(benchmark::kMicrosecond);

// Every 5th frame of a clip, as the stylizer does, each warm-started from
// the previous keyframe's solution; time per solve.
void RunKeyframes(benchmark::State& state, const std::string& name, bool warm) {
  std::optional<Fixture> fx = Load(state, name);
  if (!fx) return;
  std::vector<int> keyframes;
  std::vector<IkTargets> targets;
  for (int f = 0; f < fx->clip.num_frames(); f += 5) {
    keyframes.push_back(f);
    targets.push_back(EditTargets(fx->rig, fx->map, fx->clip, f));
  }
  const IkOptions options;
  double total_iterations = 0.0;
  double worst_error = 0.0;
  for (auto _ : state) {
    std::optional<IkSolution> previous;
    total_iterations = 0.0;
    for (size_t k = 0; k < keyframes.size(); ++k) {
      Result<IkSolution> s = SolveFrameIk(fx->rig, fx->clip, keyframes[k], targets[k], fx->limits,
                                          options, warm && previous ? &*previous : nullptr);
      if (!s.ok()) {
        state.SkipWithError(s.status().ToString().c_str());
        return;
      }
      total_iterations += s->report.iterations;
      worst_error = std::max(
          worst_error, std::max(s->report.max_target_error_units, s->report.max_pin_error_units));
      previous = std::move(s).value();
    }
    benchmark::DoNotOptimize(previous->local_rotations.data());
  }
  const double n = static_cast<double>(keyframes.size());
  state.counters["keyframes"] = n;
  state.counters["per_solve_us"] = benchmark::Counter(
      n * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["lm_iterations_mean"] = total_iterations / n;
  state.counters["worst_error_cm"] = worst_error;
}

void BM_IkKeyframesWalk(benchmark::State& state) {
  RunKeyframes(state, "dataset-1_walk_normal_001.bvh", /*warm=*/true);
}
BENCHMARK(BM_IkKeyframesWalk)->Unit(benchmark::kMillisecond);

void BM_IkKeyframesWalkCold(benchmark::State& state) {
  RunKeyframes(state, "dataset-1_walk_normal_001.bvh", /*warm=*/false);
}
BENCHMARK(BM_IkKeyframesWalkCold)->Unit(benchmark::kMillisecond);

// 1901 frames of dance: 381 keyframes, more varied poses than a walk.
void BM_IkKeyframesDance(benchmark::State& state) {
  RunKeyframes(state, "dataset-1_dance-short_normal_001.bvh", /*warm=*/true);
}
BENCHMARK(BM_IkKeyframesDance)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace circumplex

BENCHMARK_MAIN();
