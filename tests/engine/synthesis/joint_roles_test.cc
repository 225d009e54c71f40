#include "engine/synthesis/joint_roles.h"

#include <gtest/gtest.h>

#include "engine/motion/bvh.h"
#include "tests/engine/synthesis/test_humanoid.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

namespace tj = testing;

TEST(JointRolesValidity, RefusesMapsThatDoNotFit) {
  const Skeleton skeleton = tj::TestHumanoidSkeleton();
  EXPECT_TRUE(ValidateHumanoidMap(skeleton, tj::TestHumanoidMap()).ok());
  HumanoidMap map = tj::TestHumanoidMap();
  map.joint[static_cast<int>(BodyPart::kRightKnee)] = tj::kNumTestJoints;  // out of range
  EXPECT_EQ(ValidateHumanoidMap(skeleton, map).code(), StatusCode::kInvalidArgument);
  map = tj::TestHumanoidMap();
  map.joint[static_cast<int>(BodyPart::kHead)] = -1;  // required
  EXPECT_EQ(ValidateHumanoidMap(skeleton, map).code(), StatusCode::kInvalidArgument);
  map = tj::TestHumanoidMap();
  map.joint[static_cast<int>(BodyPart::kLeftToe)] = -1;  // optional
  EXPECT_TRUE(ValidateHumanoidMap(skeleton, map).ok());
  map = tj::TestHumanoidMap();
  map.joint[static_cast<int>(BodyPart::kPelvis)] = tj::kChest;  // feet are not below it
  EXPECT_EQ(ValidateHumanoidMap(skeleton, map).code(), StatusCode::kInvalidArgument);
}

TEST(JointRoles, IsAncestorOrSelf) {
  const Skeleton skeleton = tj::TestHumanoidSkeleton();
  EXPECT_TRUE(IsAncestorOrSelf(skeleton, tj::kHips, tj::kLToe));
  EXPECT_TRUE(IsAncestorOrSelf(skeleton, tj::kLHand, tj::kLHand));
  EXPECT_FALSE(IsAncestorOrSelf(skeleton, tj::kLHand, tj::kChest));
  EXPECT_FALSE(IsAncestorOrSelf(skeleton, tj::kLHip, tj::kRFoot));
  EXPECT_FALSE(IsAncestorOrSelf(skeleton, -1, tj::kRFoot));
}

TEST(JointRoles, ConstructedHumanoid) {
  const std::vector<JointRole> roles =
      ClassifyJoints(tj::TestHumanoidSkeleton(), tj::TestHumanoidMap());
  EXPECT_EQ(roles[tj::kHips], JointRole::kPelvis);
  EXPECT_EQ(roles[tj::kSpine], JointRole::kSpine);
  EXPECT_EQ(roles[tj::kChest], JointRole::kSpine);
  EXPECT_EQ(roles[tj::kNeck], JointRole::kNeck);
  EXPECT_EQ(roles[tj::kHead], JointRole::kHead);
  EXPECT_EQ(roles[tj::kLCollar], JointRole::kClavicle);
  EXPECT_EQ(roles[tj::kRCollar], JointRole::kClavicle);
  EXPECT_EQ(roles[tj::kLShoulder], JointRole::kShoulder);
  EXPECT_EQ(roles[tj::kLElbow], JointRole::kElbow);
  EXPECT_EQ(roles[tj::kLHand], JointRole::kHand);
  EXPECT_EQ(roles[tj::kLFinger], JointRole::kOther);
  EXPECT_EQ(roles[tj::kRHip], JointRole::kHip);
  EXPECT_EQ(roles[tj::kRKnee], JointRole::kKnee);
  EXPECT_EQ(roles[tj::kRFoot], JointRole::kFoot);
  EXPECT_EQ(roles[tj::kRToe], JointRole::kToe);
}

TEST(JointRoles, BandaiSkeleton) {
  CIRCUMPLEX_REQUIRE_DATA();
  auto clip = LoadBvhClip(testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const Skeleton& s = clip->skeleton();
  const std::vector<JointRole> roles = ClassifyJoints(s, tj::BandaiMap(s));
  EXPECT_EQ(roles[s.FindJoint("joint_Root")], JointRole::kOther);  // above the pelvis
  EXPECT_EQ(roles[s.FindJoint("Hips")], JointRole::kPelvis);
  EXPECT_EQ(roles[s.FindJoint("Spine")], JointRole::kSpine);
  EXPECT_EQ(roles[s.FindJoint("Neck")], JointRole::kNeck);
  EXPECT_EQ(roles[s.FindJoint("Shoulder_L")], JointRole::kClavicle);
  EXPECT_EQ(roles[s.FindJoint("UpperArm_R")], JointRole::kShoulder);
  EXPECT_EQ(roles[s.FindJoint("LowerLeg_L")], JointRole::kKnee);
  EXPECT_EQ(roles[s.FindJoint("Toes_R")], JointRole::kToe);
}

}  // namespace
}  // namespace circumplex
