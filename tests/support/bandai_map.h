// The Bandai-Namco skeleton's humanoid map, named by hand, for the tests
// and benchmarks that must not depend on the name matcher (MapHumanoid finds
// the same map).
#ifndef CIRCUMPLEX_TESTS_SUPPORT_BANDAI_MAP_H_
#define CIRCUMPLEX_TESTS_SUPPORT_BANDAI_MAP_H_

#include <utility>

#include "engine/motion/humanoid.h"
#include "engine/motion/skeleton.h"

namespace circumplex::testing {

// The map by the skeleton's joint names (-1 where absent).
inline HumanoidMap BandaiMap(const Skeleton& s) {
  HumanoidMap m;
  const std::pair<BodyPart, const char*> names[] = {
      {BodyPart::kPelvis, "Hips"},
      {BodyPart::kChest, "Chest"},
      {BodyPart::kNeck, "Neck"},
      {BodyPart::kHead, "Head"},
      {BodyPart::kLeftShoulder, "UpperArm_L"},
      {BodyPart::kLeftElbow, "LowerArm_L"},
      {BodyPart::kLeftHand, "Hand_L"},
      {BodyPart::kRightShoulder, "UpperArm_R"},
      {BodyPart::kRightElbow, "LowerArm_R"},
      {BodyPart::kRightHand, "Hand_R"},
      {BodyPart::kLeftHip, "UpperLeg_L"},
      {BodyPart::kLeftKnee, "LowerLeg_L"},
      {BodyPart::kLeftFoot, "Foot_L"},
      {BodyPart::kLeftToe, "Toes_L"},
      {BodyPart::kRightHip, "UpperLeg_R"},
      {BodyPart::kRightKnee, "LowerLeg_R"},
      {BodyPart::kRightFoot, "Foot_R"},
      {BodyPart::kRightToe, "Toes_R"},
  };
  for (const auto& [part, name] : names) m.joint[static_cast<int>(part)] = s.FindJoint(name);
  return m;
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_SUPPORT_BANDAI_MAP_H_
