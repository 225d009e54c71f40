// circumplex-offline stylize, run as a user runs it: the flags reach the
// engine (the file written equals Stylize's output with the same options),
// and bad flags end with a one-line reason naming the flag.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/model/bundle.h"
#include "engine/model/emotion_space.h"
#include "engine/motion/bvh.h"
#include "engine/synthesis/stylize.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::OfflineTool;
using testing::RunCommand;

std::string BundlePath() { return testing::SourceDir() + "/models/default.bundle"; }
using testing::SampleClip;

TEST(OfflineStylize, RangesAndPassesReachTheEngine) {
  const std::string out = ::testing::TempDir() + "/offline_calm_ranges.bvh";
  std::remove(out.c_str());
  const auto r = RunCommand(OfflineTool() + " stylize --json --model " + BundlePath() +
                            " --to calm --passes 2 --tempo-range 0.8 1.05 --torso-range 0.9 1.1 " +
                            SampleClip() + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);

  auto model = LoadBundle(BundlePath());
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  auto raw = ReadBvhFile(SampleClip());
  ASSERT_TRUE(raw.ok());
  auto clip = BuildClip(*raw);
  ASSERT_TRUE(clip.ok());
  StylizeOptions o;
  o.target = WordPoint(*FindWord("calm"));
  o.max_passes = 2;
  o.tempo_range.min = 0.8;
  o.tempo_range.max = 1.05;
  o.torso_range.min = 0.9;
  o.torso_range.max = 1.1;
  auto want = Stylize(**model, *clip, o);
  ASSERT_TRUE(want.ok()) << want.status().ToString();
  EXPECT_DOUBLE_EQ(j["tempo"].get<double>(), want->diagnostics.tempo);
  EXPECT_LE(j["tempo"].get<double>(), 1.05 + 1e-12);
  EXPECT_GE(j["tempo"].get<double>(), 0.8 - 1e-12);
  EXPECT_EQ(j["passes"].get<int>(), want->diagnostics.passes);
  EXPECT_DOUBLE_EQ(j["distance_after"].get<double>(),
                   std::hypot(want->achieved.valence - o.target.valence,
                              want->achieved.arousal - o.target.arousal));
  EXPECT_TRUE(testing::ReadFileOrDie(out) == FormatBvh(ClipToRawBvh(want->clip, &*raw)))
      << "the file written differs from the engine's output";
}

TEST(OfflineStylizeValidity, BadFlagsNameTheFlag) {
  const std::string base = OfflineTool() + " stylize --model " + BundlePath() + " " + SampleClip() +
                           " -o " + ::testing::TempDir() + "/offline_bad.bvh ";
  const auto tempo = RunCommand(base + "--to sad --tempo-range 0.2 1.5");
  EXPECT_EQ(tempo.exit_code, 1);
  EXPECT_NE(tempo.out.find("--tempo-range MIN must be in [0.25, 1], got 0.2"), std::string::npos)
      << tempo.out;
  const auto hand = RunCommand(base + "--to sad --hand-range 1.1 1.5");
  EXPECT_EQ(hand.exit_code, 1);
  EXPECT_NE(hand.out.find("--hand-range MIN must be in [0.1, 1], got 1.1"), std::string::npos)
      << hand.out;
  const auto passes = RunCommand(base + "--to sad --passes 0");
  EXPECT_EQ(passes.exit_code, 1);
  EXPECT_NE(passes.out.find("--passes must be in [1, 10], got 0"), std::string::npos) << passes.out;
  const auto word = RunCommand(base + "--to jolly");
  EXPECT_EQ(word.exit_code, 1);
  EXPECT_NE(word.out.find("unknown emotion word 'jolly'"), std::string::npos) << word.out;
}

}  // namespace
}  // namespace circumplex
