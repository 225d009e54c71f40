// Features of real Bandai-Namco clips: finite everywhere, plausible ranges.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/features/features.h"
#include "tests/engine/features/analysed_file.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

double Column(const WindowFeatures& wf, const std::string& name, int window) {
  const int c = FindFeature(name);
  EXPECT_GE(c, 0) << name;
  return c < 0 ? std::nan("") : wf.values(window, c);
}

TEST(FeaturesRealData, WalkIsPlausible) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string path = testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh";
  auto analysed = testing::AnalyseFile(path);
  ASSERT_TRUE(analysed.ok()) << analysed.status().ToString();
  const WindowFeatures& wf = analysed->features;
  ASSERT_GT(wf.num_windows(), 100);
  ASSERT_TRUE(wf.values.allFinite());
  for (int k = 0; k < wf.num_windows(); ++k) {
    SCOPED_TRACE("window " + std::to_string(k));
    // The pelvis of a walking adult sits about half a body height up.
    EXPECT_GT(Column(wf, "hip_ground_distance.mean", k), 0.4);
    EXPECT_LT(Column(wf, "hip_ground_distance.mean", k), 0.65);
    EXPECT_GT(Column(wf, "hand_hand_distance.min", k), 0.05);
    EXPECT_LT(Column(wf, "hand_hand_distance.max", k), 1.0);
    // Legs are about a quarter to a half of the height long.
    EXPECT_GT(Column(wf, "foot_hip_distance_left.mean", k), 0.3);
    EXPECT_LT(Column(wf, "foot_hip_distance_left.max", k), 0.55);
    EXPECT_GT(Column(wf, "torso_height.mean", k), 0.2);
    EXPECT_LT(Column(wf, "torso_height.mean", k), 0.45);
    // Hands hang by the hips while walking.
    EXPECT_LT(Column(wf, "hands_level.up", k), 1e-9);
    EXPECT_GT(Column(wf, "volume_all_joints.mean", k), 0.0);
    EXPECT_LT(Column(wf, "volume_all_joints.mean", k), 0.2);
    EXPECT_GE(Column(wf, "total_volume.value", k), Column(wf, "volume_all_joints.max", k));
  }
  // Somewhere in the clip it walks at a human pace: 0.3 to 1.5 body heights/s.
  double fastest = 0.0;
  for (int k = 0; k < wf.num_windows(); ++k) {
    fastest = std::max(fastest, Column(wf, "pelvis_speed.mean", k));
  }
  EXPECT_GT(fastest, 0.3);
  EXPECT_LT(fastest, 1.5);
}

TEST(FeaturesRealData, EveryBandaiClipIsFinite) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::vector<std::string> paths = testing::ListBvh("bandai-namco-1/bvh");
  ASSERT_FALSE(paths.empty());
  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    auto analysed = testing::AnalyseFile(path);
    ASSERT_TRUE(analysed.ok()) << analysed.status().ToString();
    const WindowFeatures& wf = analysed->features;
    ASSERT_GE(wf.num_windows(), 1);
    EXPECT_TRUE(wf.values.allFinite());
    // Everything but hip-ground minus foot-hip (11) is a length, speed,
    // volume, share or rate, never negative.
    for (int c = 0; c < kNumDerivedFeatures; ++c) {
      if (FeatureSchema()[c].basic == 11) continue;
      EXPECT_GE(wf.values.col(c).minCoeff(), 0.0) << FeatureSchema()[c].name;
    }
  }
}

}  // namespace
}  // namespace circumplex
