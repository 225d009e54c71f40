// circumplex-offline inspect, run as a user runs it.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::OfflineTool;
using testing::RunCommand;

TEST(OfflineInspectValidity, RefusesBadInputWithOneLineReasons) {
  auto missing = RunCommand(OfflineTool() + " inspect /nonexistent/clip.bvh");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.out.find("error: cannot open /nonexistent/clip.bvh"), std::string::npos)
      << missing.out;

  const std::string bad = ::testing::TempDir() + "/bad.bvh";
  std::ofstream(bad) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n";
  auto parse = RunCommand(OfflineTool() + " inspect " + bad);
  EXPECT_EQ(parse.exit_code, 1);
  EXPECT_NE(parse.out.find(bad + ":4:"), std::string::npos) << parse.out;

  auto limit = RunCommand(OfflineTool() + " inspect --max-frames 10 " + testing::SourceDir() +
                          "/samples/131_01.bvh");
  EXPECT_EQ(limit.exit_code, 1);
  EXPECT_NE(limit.out.find("994"), std::string::npos) << limit.out;

  auto usage = RunCommand(OfflineTool() + " inspect");
  EXPECT_NE(usage.exit_code, 0);
}

TEST(OfflineInspect, SampleClipAsJson) {
  auto r =
      RunCommand(OfflineTool() + " inspect --json " + testing::SourceDir() + "/samples/131_01.bvh");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["joints"], 31);
  EXPECT_EQ(j["frames"], 994);
  EXPECT_NEAR(j["frame_rate_hz"].get<double>(), 120.0, 0.01);
  EXPECT_EQ(j["unit"], "cmu");
  EXPECT_EQ(j["up_axis"], "+Y");
  EXPECT_GT(j["body_height_m"].get<double>(), 1.4);
  EXPECT_LT(j["body_height_m"].get<double>(), 2.1);
  EXPECT_EQ(j["humanoid_map"]["left_hand"], "LeftWrist");
  EXPECT_EQ(j["humanoid_map"]["pelvis"], "Hips");
}

TEST(OfflineInspect, OverrideFileChangesTheMap) {
  const std::string map = ::testing::TempDir() + "/map.txt";
  std::ofstream(map)
      << "# use the hand joints below the wrists\nleft_hand = lhand\nright_hand = rhand\n";
  auto r = RunCommand(OfflineTool() + " inspect --json --map " + map + " " + testing::SourceDir() +
                      "/samples/131_01.bvh");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["humanoid_map"]["left_hand"], "lhand");
  EXPECT_EQ(j["humanoid_map"]["right_hand"], "rhand");
}

TEST(OfflineInspect, RealBandaiClip) {
  CIRCUMPLEX_REQUIRE_DATA();
  auto r = RunCommand(OfflineTool() + " inspect " + testing::DataDir() +
                      "/bandai-namco-1/bvh/dataset-1_walk_happy_001.bvh");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("units         cm"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("left_shoulder   UpperArm_L"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace circumplex
