// The Bandai-Namco walk the rules' real-data tests solve on, and its
// window features (ExtractClipFeatures).
#ifndef CIRCUMPLEX_TESTS_ENGINE_SYNTHESIS_REAL_WALK_H_
#define CIRCUMPLEX_TESTS_ENGINE_SYNTHESIS_REAL_WALK_H_

#include <gtest/gtest.h>

#include <memory>
#include <utility>

#include "engine/model/clip_analysis.h"
#include "engine/motion/bvh.h"
#include "tests/support/test_data.h"

namespace circumplex::testing {

// Call under ASSERT_NO_FATAL_FAILURE, once HaveData() holds.
inline void LoadRealWalk(std::unique_ptr<Clip>* clip, std::unique_ptr<ClipFeatures>* features) {
  Result<Clip> loaded =
      LoadBvhClip(DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  *clip = std::make_unique<Clip>(std::move(loaded).value());
  Result<ClipFeatures> extracted = ExtractClipFeatures(**clip);
  ASSERT_TRUE(extracted.ok()) << extracted.status().ToString();
  *features = std::make_unique<ClipFeatures>(std::move(extracted).value());
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_ENGINE_SYNTHESIS_REAL_WALK_H_
