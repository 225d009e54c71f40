// ParseBvh throughput on real clips (target: >= 100 MB/s on one core).
//
// Run from a Release build:
//   build-release/bench/bvh_parse_bench --benchmark_repetitions=5
// Reads one Bandai-Namco clip (6 channels per joint, short numbers) and one
// CMU clip (3 channels per joint, 120 Hz) from CIRCUMPLEX_DATA_DIR (default:
// the shared data beside the checkout). When the data is missing it parses a
// synthetic clip of the same shape instead, so the program always measures
// something. BuildClip is measured separately: it is Euler maths, not text.
#include <fstream>
#include <sstream>
#include <string>

#include <benchmark/benchmark.h>

#include "bench/support/bench_data.h"
#include "engine/motion/bvh.h"

namespace circumplex {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A 25-joint chain of 6-channel joints, 2000 frames, values like Bandai's.
std::string SyntheticClip() {
  constexpr int kJoints = 25, kFrames = 2000;
  std::string text = "HIERARCHY\nROOT J0\n{\n";
  for (int j = 0; j < kJoints; ++j) {
    if (j > 0) text += "JOINT J" + std::to_string(j) + "\n{\n";
    text +=
        "OFFSET 1.5 -2.25 3.125\n"
        "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  }
  text += "End Site\n{\nOFFSET 0 1 0\n}\n";
  for (int j = 0; j < kJoints; ++j) text += "}\n";
  text += "MOTION\nFrames: " + std::to_string(kFrames) + "\nFrame Time: 0.0333333\n";
  unsigned state = 12345;
  for (int f = 0; f < kFrames; ++f) {
    for (int c = 0; c < kJoints * 6; ++c) {
      state = state * 1664525u + 1013904223u;
      text += std::to_string(static_cast<int>(state >> 16) % 36000 / 100.0 - 180.0).substr(0, 8);
      text += c + 1 < kJoints * 6 ? ' ' : '\n';
    }
  }
  return text;
}

// The clip's text, or the synthetic one (with a note in the label).
std::string ClipText(const std::string& relative, benchmark::State& state) {
  std::string text = ReadFile(bench::DataDir() + "/" + relative);
  if (text.empty()) {
    state.SetLabel("synthetic (no " + relative + ")");
    return SyntheticClip();
  }
  state.SetLabel(relative);
  return text;
}

void ParseClip(benchmark::State& state, const std::string& relative) {
  const std::string text = ClipText(relative, state);
  for (auto _ : state) {
    Result<RawBvh> raw = ParseBvh(text, "bench");
    if (!raw.ok()) {
      state.SkipWithError(raw.status().ToString().c_str());
      break;
    }
    benchmark::DoNotOptimize(raw->values.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(text.size()));
}

void BM_ParseBvh_Bandai(benchmark::State& state) {
  ParseClip(state, "bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh");
}
void BM_ParseBvh_Cmu(benchmark::State& state) { ParseClip(state, "cmu-131/131_01.bvh"); }

void BM_BuildClip_Cmu(benchmark::State& state) {
  const std::string text = ClipText("cmu-131/131_01.bvh", state);
  Result<RawBvh> raw = ParseBvh(text, "bench");
  if (!raw.ok()) {
    state.SkipWithError(raw.status().ToString().c_str());
    return;
  }
  for (auto _ : state) {
    Result<Clip> clip = BuildClip(*raw);
    benchmark::DoNotOptimize(clip.ok());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * raw->num_frames);
}

BENCHMARK(BM_ParseBvh_Bandai)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ParseBvh_Cmu)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BuildClip_Cmu)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace circumplex

BENCHMARK_MAIN();
