#include "engine/synthesis/joint_roles.h"

#include <string>

namespace circumplex {

bool IsAncestorOrSelf(const Skeleton& skeleton, int ancestor, int joint) {
  if (ancestor < 0) return false;
  // Parents precede children, so the walk can stop once below `ancestor`.
  for (int j = joint; j >= ancestor; j = skeleton.parent(j)) {
    if (j == ancestor) return true;
  }
  return false;
}

Status ValidateHumanoidMap(const Skeleton& skeleton, const HumanoidMap& map) {
  const int n = skeleton.num_joints();
  for (int i = 0; i < kNumBodyParts; ++i) {
    const BodyPart part = static_cast<BodyPart>(i);
    const int j = map.joint[i];
    const bool missing_ok = IsOptionalBodyPart(part) && j == -1;
    if (!missing_ok && (j < 0 || j >= n)) {
      return InvalidArgumentError(std::string("humanoid map: ") + BodyPartName(part) +
                                  " has joint index " + std::to_string(j) + " for a skeleton of " +
                                  std::to_string(n) + " joints");
    }
  }
  const BodyPart below_pelvis[] = {BodyPart::kChest,     BodyPart::kHead,     BodyPart::kLeftHand,
                                   BodyPart::kRightHand, BodyPart::kLeftFoot, BodyPart::kRightFoot,
                                   BodyPart::kLeftToe,   BodyPart::kRightToe};
  for (BodyPart part : below_pelvis) {
    if (map[part] >= 0 && !IsAncestorOrSelf(skeleton, map[BodyPart::kPelvis], map[part])) {
      return InvalidArgumentError(std::string("humanoid map: ") + BodyPartName(part) +
                                  " does not hang below the pelvis");
    }
  }
  return Status::Ok();
}

std::vector<JointRole> ClassifyJoints(const Skeleton& skeleton, const HumanoidMap& map) {
  const int n = skeleton.num_joints();
  std::vector<JointRole> roles(n, JointRole::kOther);
  auto strictly_between = [&](int upper, int j, int lower) {
    return upper >= 0 && lower >= 0 && j != upper && j != lower &&
           IsAncestorOrSelf(skeleton, upper, j) && IsAncestorOrSelf(skeleton, j, lower);
  };
  const int pelvis = map[BodyPart::kPelvis];
  const int chest = map[BodyPart::kChest];
  const int head = map[BodyPart::kHead];
  struct Limb {
    BodyPart root, middle, end, tip;
    JointRole branch, root_role, middle_role, end_role, tip_role;
  };
  const Limb limbs[] = {
      {BodyPart::kLeftShoulder, BodyPart::kLeftElbow, BodyPart::kLeftHand, BodyPart::kLeftHand,
       JointRole::kClavicle, JointRole::kShoulder, JointRole::kElbow, JointRole::kHand,
       JointRole::kHand},
      {BodyPart::kRightShoulder, BodyPart::kRightElbow, BodyPart::kRightHand, BodyPart::kRightHand,
       JointRole::kClavicle, JointRole::kShoulder, JointRole::kElbow, JointRole::kHand,
       JointRole::kHand},
      {BodyPart::kLeftHip, BodyPart::kLeftKnee, BodyPart::kLeftFoot, BodyPart::kLeftToe,
       JointRole::kHipBranch, JointRole::kHip, JointRole::kKnee, JointRole::kFoot, JointRole::kToe},
      {BodyPart::kRightHip, BodyPart::kRightKnee, BodyPart::kRightFoot, BodyPart::kRightToe,
       JointRole::kHipBranch, JointRole::kHip, JointRole::kKnee, JointRole::kFoot, JointRole::kToe},
  };
  for (int j = 0; j < n; ++j) {
    if (strictly_between(pelvis, j, chest)) roles[j] = JointRole::kSpine;
    if (strictly_between(chest, j, head)) roles[j] = JointRole::kNeck;
    for (const Limb& limb : limbs) {
      const int root = map[limb.root];
      const int middle = map[limb.middle];
      const int end = map[limb.end];
      const int tip = map[limb.tip];
      // The branch joint: below the torso, above the limb, and not on the
      // spine itself (which is also above every limb).
      if (strictly_between(pelvis, j, root) && !IsAncestorOrSelf(skeleton, j, head) &&
          !IsAncestorOrSelf(skeleton, j, chest)) {
        roles[j] = limb.branch;
      }
      if (strictly_between(root, j, middle)) roles[j] = limb.root_role;
      if (strictly_between(middle, j, end)) roles[j] = limb.middle_role;
      if (tip != end && strictly_between(end, j, tip)) roles[j] = limb.end_role;
    }
  }
  // Mapped joints last, so they win over the ranges above.
  roles[pelvis] = JointRole::kPelvis;
  roles[chest] = JointRole::kSpine;
  if (map[BodyPart::kNeck] != head && map[BodyPart::kNeck] != chest) {
    roles[map[BodyPart::kNeck]] = JointRole::kNeck;
  }
  roles[head] = JointRole::kHead;
  for (const Limb& limb : limbs) {
    roles[map[limb.root]] = limb.root_role;
    roles[map[limb.middle]] = limb.middle_role;
    roles[map[limb.end]] = limb.end_role;
    if (map[limb.tip] >= 0 && map[limb.tip] != map[limb.end]) roles[map[limb.tip]] = limb.tip_role;
  }
  return roles;
}

}  // namespace circumplex
