// Body parts: the joints a humanoid map names, and the overrides that name
// them by hand when automatic matching cannot.
#ifndef CIRCUMPLEX_ENGINE_MOTION_BODY_PART_H_
#define CIRCUMPLEX_ENGINE_MOTION_BODY_PART_H_

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/common/status.h"

namespace circumplex {

// "Shoulder" is the ball joint of the upper arm (not the clavicle); "hip"
// the ball joint of the thigh; "foot" the ankle; "hand" the wrist.
enum class BodyPart : int {
  kPelvis = 0,
  kChest,
  kNeck,
  kHead,
  kLeftShoulder,
  kLeftElbow,
  kLeftHand,
  kRightShoulder,
  kRightElbow,
  kRightHand,
  kLeftHip,
  kLeftKnee,
  kLeftFoot,
  kLeftToe,  // optional
  kRightHip,
  kRightKnee,
  kRightFoot,
  kRightToe,  // optional
};
constexpr int kNumBodyParts = 18;

// "pelvis", "chest", ..., "left_hand", "right_toe": the names used in
// override files, JSON output and messages.
const char* BodyPartName(BodyPart part);
// Inverse of BodyPartName; false when unknown.
bool ParseBodyPart(std::string_view name, BodyPart* part);
// Toes are optional (some skeletons end at the ankle).
inline bool IsOptionalBodyPart(BodyPart p) {
  return p == BodyPart::kLeftToe || p == BodyPart::kRightToe;
}

// Explicit assignments "body_part = JointName" that win over automatic
// matching, for rigs whose joint names defeat it. They describe the rig, so
// a Skeleton carries them (Skeleton::humanoid_overrides) and every clip made
// from it keeps them.
struct HumanoidOverrides {
  std::vector<std::pair<BodyPart, std::string>> entries;
};

// Parses override text: one "body_part = JointName" per line, '#' comments,
// blank lines ignored. Errors name `source` and the line.
Result<HumanoidOverrides> ParseHumanoidOverrides(std::string_view text, std::string_view source);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MOTION_BODY_PART_H_
