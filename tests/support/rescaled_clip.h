// A clip with every length scaled: the same motion written in another unit,
// for tests of unit detection and unit-free measures.
#ifndef CIRCUMPLEX_TESTS_SUPPORT_RESCALED_CLIP_H_
#define CIRCUMPLEX_TESTS_SUPPORT_RESCALED_CLIP_H_

#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "engine/motion/clip.h"

namespace circumplex::testing {

// A copy of `clip` with every length multiplied by `scale` (another unit).
inline Clip Rescaled(const Clip& clip, double scale) {
  std::vector<JointDesc> joints = clip.skeleton().joints();
  for (JointDesc& j : joints) {
    j.offset *= scale;
    if (j.end_site) *j.end_site *= scale;
  }
  auto skeleton = Skeleton::Create(std::move(joints));
  EXPECT_TRUE(skeleton.ok());
  std::vector<Eigen::Vector3d> translations = clip.translations();
  for (Eigen::Vector3d& t : translations) t *= scale;
  auto out = Clip::Create(std::move(skeleton).value(), clip.frame_time_s(), clip.num_frames(),
                          clip.local_rotations(), std::move(translations));
  EXPECT_TRUE(out.ok());
  return std::move(out).value();
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_SUPPORT_RESCALED_CLIP_H_
