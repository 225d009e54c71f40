// The feature table: names, stats and Laban components of the 37 basic
// features, and the 121 derived columns generated from it.
#include <string>

#include "engine/features/feature_layout.h"
#include "engine/features/features.h"

namespace circumplex {
namespace features_internal {
namespace {

using C = LabanComponent;

// ALGORITHM.md section 2, one row per basic feature, in table order.
constexpr BasicFeatureDef kBasicFeatures[kNumBasicFeatures] = {
    {"foot_hip_distance_left", kStatsAll, C::kBody},        // 1
    {"foot_hip_distance_right", kStatsAll, C::kBody},       // 2
    {"hand_shoulder_distance_left", kStatsAll, C::kBody},   // 3
    {"hand_shoulder_distance_right", kStatsAll, C::kBody},  // 4
    {"hand_hand_distance", kStatsAll, C::kBody},            // 5
    {"hand_head_distance_left", kStatsAll, C::kBody},       // 6
    {"hand_head_distance_right", kStatsAll, C::kBody},      // 7
    {"hand_hip_distance_left", kStatsAll, C::kBody},        // 8
    {"hand_hip_distance_right", kStatsAll, C::kBody},       // 9
    {"hip_ground_distance", kStatsAll, C::kBody},           // 10
    {"hip_ground_minus_foot_hip", kStatsAll, C::kBody},     // 11
    {"foot_foot_distance", kStatsAll, C::kBody},            // 12
    {"hand_chest_distance_left", kStatsAll, C::kBody},      // 13
    {"hand_chest_distance_right", kStatsAll, C::kBody},     // 14
    {"deceleration_peaks", kStatValue, C::kEffort},         // 15
    {"pelvis_speed", kStatsSpeed, C::kEffort},              // 16
    {"hand_speed_left", kStatsSpeed, C::kEffort},           // 17
    {"hand_speed_right", kStatsSpeed, C::kEffort},          // 18
    {"foot_speed_left", kStatsSpeed, C::kEffort},           // 19
    {"foot_speed_right", kStatsSpeed, C::kEffort},          // 20
    {"pelvis_acceleration", kStatsAccel, C::kEffort},       // 21
    {"hand_acceleration_left", kStatsAccel, C::kEffort},    // 22
    {"hand_acceleration_right", kStatsAccel, C::kEffort},   // 23
    {"foot_acceleration_left", kStatsAccel, C::kEffort},    // 24
    {"foot_acceleration_right", kStatsAccel, C::kEffort},   // 25
    {"jerk", kStatsAccel, C::kEffort},                      // 26
    {"volume_5_joints", kStatsAll, C::kShape},              // 27
    {"volume_all_joints", kStatsAll, C::kShape},            // 28
    {"torso_height", kStatsAll, C::kShape},                 // 29
    {"hands_level", kStatLevels, C::kShape},                // 30
    {"volume_upper_body", kStatsAll, C::kShape},            // 31
    {"volume_lower_body", kStatsAll, C::kShape},            // 32
    {"volume_right_side", kStatsAll, C::kShape},            // 33
    {"volume_left_side", kStatsAll, C::kShape},             // 34
    {"total_distance", kStatValue, C::kSpace},              // 35
    {"area_per_second", kStatsAll, C::kSpace},              // 36
    {"total_volume", kStatValue, C::kSpace},                // 37
};

struct StatName {
  unsigned bit;
  const char* names[3];
  int count;
};
// Column order within a basic feature.
constexpr StatName kStatNames[] = {
    {kStatMax, {"max"}, 1},     {kStatMin, {"min"}, 1},
    {kStatStd, {"std"}, 1},     {kStatMean, {"mean"}, 1},
    {kStatValue, {"value"}, 1}, {kStatLevels, {"up", "middle", "down"}, 3},
};

struct Schema {
  std::array<FeatureInfo, kNumDerivedFeatures> info;
  std::array<std::string, kNumDerivedFeatures> names;  // storage for info[].name
  std::array<int, kNumBasicFeatures + 1> first_column;
};

Schema BuildSchema() {
  Schema s;
  int column = 0;
  for (int b = 1; b <= kNumBasicFeatures; ++b) {
    const BasicFeatureDef& def = kBasicFeatures[b - 1];
    s.first_column[b - 1] = column;
    for (const StatName& stat : kStatNames) {
      if ((def.stats & stat.bit) == 0) continue;
      for (int i = 0; i < stat.count; ++i) {
        s.names[column] = std::string(def.name) + "." + stat.names[i];
        s.info[column] = {nullptr, b, stat.names[i], def.component};
        ++column;
      }
    }
  }
  s.first_column[kNumBasicFeatures] = column;
  // Pointers taken only once every string is in place.
  for (int c = 0; c < kNumDerivedFeatures; ++c) s.info[c].name = s.names[c].c_str();
  return s;
}

// Built once, on first use (thread-safe static initialisation).
const Schema& GetSchema() {
  static const Schema* const schema = new Schema(BuildSchema());
  return *schema;
}

constexpr int StatCountImpl(unsigned stats) {
  int n = 0;
  for (const StatName& stat : kStatNames) {
    if ((stats & stat.bit) != 0) n += stat.count;
  }
  return n;
}

// The table must expand to exactly the advertised column count.
constexpr int CountColumns() {
  int n = 0;
  for (const BasicFeatureDef& def : kBasicFeatures) n += StatCountImpl(def.stats);
  return n;
}
static_assert(CountColumns() == kNumDerivedFeatures, "feature table must give 121 columns");

}  // namespace

int StatCount(unsigned stats) { return StatCountImpl(stats); }

const BasicFeatureDef& BasicFeature(int basic) { return kBasicFeatures[basic - 1]; }

int FirstColumn(int basic) { return GetSchema().first_column[basic - 1]; }

}  // namespace features_internal

const std::array<FeatureInfo, kNumDerivedFeatures>& FeatureSchema() {
  return features_internal::GetSchema().info;
}

int FindFeature(const std::string& name) {
  const auto& info = FeatureSchema();
  for (int c = 0; c < kNumDerivedFeatures; ++c) {
    if (name == info[c].name) return c;
  }
  return -1;
}

}  // namespace circumplex
