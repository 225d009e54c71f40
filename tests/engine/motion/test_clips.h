// Small clips built in code, for tests that need exact known answers.
#ifndef CIRCUMPLEX_TESTS_ENGINE_MOTION_TEST_CLIPS_H_
#define CIRCUMPLEX_TESTS_ENGINE_MOTION_TEST_CLIPS_H_

#include <vector>

#include "engine/motion/clip.h"

namespace circumplex::testing {

// A chain root -> a -> b with offsets (0,0,0), (1,0,0), (0,2,0); the root
// has 6 channels (XYZ position, ZXY rotation), the others 3 (ZXY).
inline Skeleton TwoBoneSkeleton() {
  using C = ChannelType;
  std::vector<JointDesc> joints(3);
  joints[0] = {
      "root",
      -1,
      Eigen::Vector3d::Zero(),
      {C::kXposition, C::kYposition, C::kZposition, C::kZrotation, C::kXrotation, C::kYrotation},
      std::nullopt};
  joints[1] = {"a",
               0,
               Eigen::Vector3d(1, 0, 0),
               {C::kZrotation, C::kXrotation, C::kYrotation},
               std::nullopt};
  joints[2] = {"b",
               1,
               Eigen::Vector3d(0, 2, 0),
               {C::kZrotation, C::kXrotation, C::kYrotation},
               Eigen::Vector3d(0, 1, 0)};
  return std::move(Skeleton::Create(std::move(joints))).value();
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_ENGINE_MOTION_TEST_CLIPS_H_
