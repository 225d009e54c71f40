#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "engine/features/features.h"

namespace circumplex {
namespace {

TEST(FeatureSchema, Has121UniqueNamesInTableOrder) {
  const auto& schema = FeatureSchema();
  std::set<std::string> names;
  int previous_basic = 1;
  for (const FeatureInfo& info : schema) {
    ASSERT_NE(info.name, nullptr);
    EXPECT_TRUE(names.insert(info.name).second) << "duplicate " << info.name;
    EXPECT_GE(info.basic, previous_basic) << info.name;
    EXPECT_LE(info.basic, previous_basic + 1) << info.name;
    previous_basic = info.basic;
    // The name is "<basic feature>.<stat>".
    const std::string name = info.name;
    ASSERT_NE(name.find('.'), std::string::npos) << name;
    EXPECT_EQ(name.substr(name.find('.') + 1), info.stat);
  }
  EXPECT_EQ(names.size(), static_cast<size_t>(kNumDerivedFeatures));
  EXPECT_EQ(schema.front().basic, 1);
  EXPECT_EQ(schema.back().basic, kNumBasicFeatures);
}

TEST(FeatureSchema, ColumnsPerBasicFeatureFollowTheTable) {
  std::map<int, int> count;
  for (const FeatureInfo& info : FeatureSchema()) ++count[info.basic];
  ASSERT_EQ(count.size(), static_cast<size_t>(kNumBasicFeatures));
  for (int b = 1; b <= kNumBasicFeatures; ++b) {
    int expected = 4;                                 // max min std mean
    if (b == 15 || b == 35 || b == 37) expected = 1;  // one value
    if (b >= 16 && b <= 20) expected = 3;             // max std mean
    if (b >= 21 && b <= 26) expected = 2;             // max std
    if (b == 30) expected = 3;                        // up middle down
    EXPECT_EQ(count[b], expected) << "basic feature " << b;
  }
}

TEST(FeatureSchema, StatsInOrderAndComponents) {
  const auto& schema = FeatureSchema();
  EXPECT_STREQ(schema[0].name, "foot_hip_distance_left.max");
  EXPECT_STREQ(schema[1].name, "foot_hip_distance_left.min");
  EXPECT_STREQ(schema[2].name, "foot_hip_distance_left.std");
  EXPECT_STREQ(schema[3].name, "foot_hip_distance_left.mean");
  EXPECT_STREQ(schema[56].name, "deceleration_peaks.value");
  EXPECT_STREQ(schema[57].name, "pelvis_speed.max");
  EXPECT_STREQ(schema[58].name, "pelvis_speed.std");
  EXPECT_STREQ(schema[59].name, "pelvis_speed.mean");
  EXPECT_STREQ(schema[120].name, "total_volume.value");
  for (const FeatureInfo& info : schema) {
    LabanComponent expected = LabanComponent::kBody;
    if (info.basic >= 15) expected = LabanComponent::kEffort;
    if (info.basic >= 27) expected = LabanComponent::kShape;
    if (info.basic >= 35) expected = LabanComponent::kSpace;
    EXPECT_EQ(info.component, expected) << info.name;
  }
}

TEST(FeatureSchema, FindFeatureByName) {
  EXPECT_EQ(FindFeature("foot_hip_distance_left.max"), 0);
  EXPECT_EQ(FindFeature("deceleration_peaks.value"), 56);
  EXPECT_EQ(FindFeature("total_volume.value"), kNumDerivedFeatures - 1);
  const int up = FindFeature("hands_level.up");
  ASSERT_GE(up, 0);
  EXPECT_EQ(FindFeature("hands_level.middle"), up + 1);
  EXPECT_EQ(FindFeature("hands_level.down"), up + 2);
  EXPECT_EQ(FeatureSchema()[up].basic, 30);
  for (int c = 0; c < kNumDerivedFeatures; ++c) {
    EXPECT_EQ(FindFeature(FeatureSchema()[c].name), c);
  }
  EXPECT_EQ(FindFeature(""), -1);
  EXPECT_EQ(FindFeature("pelvis_speed.min"), -1);  // speeds keep no min
  EXPECT_EQ(FindFeature("hands_level"), -1);
}

}  // namespace
}  // namespace circumplex
