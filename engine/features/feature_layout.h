// Internal: how the 37 basic features expand into the 121 derived columns.
//
// One table (feature_schema.cc) lists each basic feature with the stats it
// keeps; FeatureSchema() and the column offsets used by the computation are
// both derived from it, so the names and the numbers cannot drift apart.
#ifndef CIRCUMPLEX_ENGINE_FEATURES_FEATURE_LAYOUT_H_
#define CIRCUMPLEX_ENGINE_FEATURES_FEATURE_LAYOUT_H_

#include "engine/features/features.h"

namespace circumplex::features_internal {

// Which derived columns a basic feature has, in this column order.
enum StatBits : unsigned {
  kStatMax = 1u << 0,
  kStatMin = 1u << 1,
  kStatStd = 1u << 2,
  kStatMean = 1u << 3,
  kStatValue = 1u << 4,   // one value per window
  kStatLevels = 1u << 5,  // hands level: up, middle, down
};
constexpr unsigned kStatsAll = kStatMax | kStatMin | kStatStd | kStatMean;
constexpr unsigned kStatsSpeed = kStatMax | kStatStd | kStatMean;
constexpr unsigned kStatsAccel = kStatMax | kStatStd;

struct BasicFeatureDef {
  const char* name;  // "foot_hip_distance_left"
  unsigned stats;    // StatBits
  LabanComponent component;
};

// Row `basic` (1..37) of the table.
const BasicFeatureDef& BasicFeature(int basic);
// Number of derived columns of a stat mask.
int StatCount(unsigned stats);
// First derived column of basic feature `basic` (1..37).
int FirstColumn(int basic);

}  // namespace circumplex::features_internal

#endif  // CIRCUMPLEX_ENGINE_FEATURES_FEATURE_LAYOUT_H_
