// Joint roles: what each joint of a mapped skeleton does in the body, for the
// IK's stiffness and the default joint limits.
//
// HumanoidMap names ~18 joints; real skeletons carry more (CMU's LowerBack
// and Neck1, Bandai-Namco's clavicles, twist bones, fingers). A role is
// given to every joint from the map and the hierarchy alone: joints strictly
// between the pelvis and the chest are spine, between the chest and the head
// neck, between the torso and a shoulder clavicle, between the pelvis and a
// hip a hip branch (CMU's LHipJoint), an unmapped joint inside a limb takes
// the role of its nearest mapped ancestor there (a forearm twist bone acts as
// the elbow), and everything else (fingers, head ends, a joint_Root above the
// pelvis) is kOther.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_JOINT_ROLES_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_JOINT_ROLES_H_

#include <cstdint>
#include <vector>

#include "engine/common/status.h"
#include "engine/motion/humanoid.h"
#include "engine/motion/skeleton.h"

namespace circumplex {

enum class JointRole : uint8_t {
  kOther = 0,
  kPelvis,
  kSpine,  // pelvis < joint <= chest
  kNeck,   // chest < joint < head
  kHead,
  kClavicle,  // torso < joint < shoulder
  kShoulder,  // the upper-arm ball joint, and twist bones below it
  kElbow,
  kHand,
  kHipBranch,  // pelvis < joint < hip
  kHip,
  kKnee,
  kFoot,
  kToe,
};

// True when `ancestor` is `joint` or one of its ancestors.
bool IsAncestorOrSelf(const Skeleton& skeleton, int ancestor, int joint);

// Checks that every required body part names a joint of `skeleton` (toes may
// be -1) and that the limbs hang below the pelvis.
Status ValidateHumanoidMap(const Skeleton& skeleton, const HumanoidMap& map);

// The role of every joint (map must pass ValidateHumanoidMap).
std::vector<JointRole> ClassifyJoints(const Skeleton& skeleton, const HumanoidMap& map);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_JOINT_ROLES_H_
