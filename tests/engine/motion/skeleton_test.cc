#include "engine/motion/skeleton.h"

#include <gtest/gtest.h>

#include "tests/engine/motion/test_clips.h"

namespace circumplex {
namespace {

using C = ChannelType;

JointDesc J(std::string name, int parent, std::vector<ChannelType> ch = {C::kZrotation}) {
  return JointDesc{std::move(name), parent, Eigen::Vector3d(0, 1, 0), std::move(ch), std::nullopt};
}

TEST(SkeletonValidity, RefusesBrokenHierarchies) {
  struct Case {
    const char* what;
    std::vector<JointDesc> joints;
    const char* message;
  };
  std::vector<Case> cases;
  cases.push_back({"empty", {}, "no joints"});
  cases.push_back({"root with parent", {J("r", 0)}, "first joint must be the root"});
  cases.push_back({"second root", {J("r", -1), J("s", -1)}, "one root only"});
  cases.push_back({"forward parent", {J("r", -1), J("a", 2), J("b", 0)}, "earlier joint"});
  cases.push_back({"duplicate", {J("r", -1), J("a", 0), J("a", 0)}, "duplicate joint name 'a'"});
  cases.push_back({"no name", {J("r", -1), J("", 0)}, "has no name"});
  cases.push_back(
      {"repeated channel", {J("r", -1, {C::kXrotation, C::kXrotation})}, "Xrotation repeated"});
  cases.push_back({"seven channels",
                   {J("r", -1,
                      {C::kXposition, C::kYposition, C::kZposition, C::kXrotation, C::kYrotation,
                       C::kZrotation, C::kZrotation})},
                   "at most 6"});
  JointDesc nan = J("r", -1);
  nan.offset.x() = std::nan("");
  cases.push_back({"nan offset", {nan}, "not finite"});
  for (auto& c : cases) {
    auto s = Skeleton::Create(std::move(c.joints));
    ASSERT_FALSE(s.ok()) << c.what;
    EXPECT_NE(s.status().message().find(c.message), std::string::npos)
        << c.what << ": " << s.status().message();
  }
  std::vector<JointDesc> many;
  for (int j = 0; j <= Skeleton::kMaxJoints; ++j) many.push_back(J("j" + std::to_string(j), j - 1));
  auto s = Skeleton::Create(std::move(many));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kOutOfRange);
}

TEST(Skeleton, DerivesLayout) {
  const Skeleton s = testing::TwoBoneSkeleton();
  EXPECT_EQ(s.num_joints(), 3);
  EXPECT_EQ(s.num_channels(), 12);
  EXPECT_EQ(s.num_translated_joints(), 1);
  EXPECT_TRUE(s.has_translation(0));
  EXPECT_FALSE(s.has_translation(1));
  EXPECT_EQ(s.euler_order(0).count, 3);
  EXPECT_EQ(s.euler_order(0).axes[0], Axis::kZ);
  EXPECT_EQ(s.euler_order(0).axes[1], Axis::kX);
  EXPECT_EQ(s.FindJoint("b"), 2);
  EXPECT_EQ(s.FindJoint("B"), -1);
  EXPECT_DOUBLE_EQ(s.bone_length(2), 2.0);
}

}  // namespace
}  // namespace circumplex
