#include "engine/motion/clip.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/engine/motion/test_clips.h"

namespace circumplex {
namespace {

TEST(ClipValidity, RefusesBadFrames) {
  const auto make = [](double dt, int frames, size_t rotations, size_t translations) {
    return Clip::Create(testing::TwoBoneSkeleton(), dt, frames,
                        std::vector<Eigen::Quaterniond>(rotations, Eigen::Quaterniond::Identity()),
                        std::vector<Eigen::Vector3d>(translations, Eigen::Vector3d::Zero()));
  };
  EXPECT_FALSE(make(0.0, 1, 3, 1).ok());
  EXPECT_FALSE(make(-1.0, 1, 3, 1).ok());
  EXPECT_FALSE(make(std::nan(""), 1, 3, 1).ok());
  EXPECT_NE(make(0.1, 2, 3, 2).status().message().find("expected 6 rotations"), std::string::npos);
  EXPECT_NE(make(0.1, 2, 6, 1).status().message().find("expected 2 translations"),
            std::string::npos);
  std::vector<Eigen::Quaterniond> zero(3, Eigen::Quaterniond(0, 0, 0, 0));
  auto bad = Clip::Create(testing::TwoBoneSkeleton(), 0.1, 1, zero, {Eigen::Vector3d::Zero()});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("joint 'root'"), std::string::npos);
  EXPECT_TRUE(make(0.1, 0, 0, 0).ok()) << "zero frames is a valid, empty clip";
}

TEST(Clip, CopyIsDeepAndTranslationsFallBackToOffsets) {
  std::vector<Eigen::Quaterniond> rot(3, Eigen::Quaterniond::Identity());
  auto clip = Clip::Create(testing::TwoBoneSkeleton(), 0.5, 1, rot, {Eigen::Vector3d(1, 2, 3)});
  ASSERT_TRUE(clip.ok());
  Clip copy = clip->Copy();
  copy.mutable_translation(0, 0) = Eigen::Vector3d(9, 9, 9);
  EXPECT_TRUE(clip->local_translation(0, 0).isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(clip->local_translation(0, 2).isApprox(Eigen::Vector3d(0, 2, 0)));  // offset
  EXPECT_DOUBLE_EQ(clip->frame_rate_hz(), 2.0);
  EXPECT_DOUBLE_EQ(clip->duration_s(), 0.0);
}

TEST(Clip, GrowsWithinTheRoomItWasCopiedWith) {
  std::vector<Eigen::Quaterniond> rot(6, Eigen::Quaterniond(0, 0, 0, 2));
  auto clip = Clip::Create(testing::TwoBoneSkeleton(), 0.5, 2, rot,
                           {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 5, 6)});
  ASSERT_TRUE(clip.ok());
  EXPECT_EQ(clip->frame_capacity(), 2);
  Clip roomy = clip->CopyWithRoom(5);
  EXPECT_EQ(roomy.num_frames(), 2);
  EXPECT_EQ(roomy.frame_capacity(), 5);
  const Eigen::Quaterniond* buffer = roomy.local_rotations().data();
  ASSERT_TRUE(roomy.ResizeWithinCapacity(5).ok());
  EXPECT_EQ(roomy.local_rotations().data(), buffer) << "grew by reallocating";
  EXPECT_EQ(roomy.local_rotation(1, 0).coeffs(), clip->local_rotation(1, 0).coeffs());
  EXPECT_EQ(roomy.local_rotation(4, 2).coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_EQ(roomy.local_translation(4, 0), Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(roomy.duration_s(), 2.0);
  const Status too_many = roomy.ResizeWithinCapacity(6);
  EXPECT_FALSE(too_many.ok());
  EXPECT_NE(too_many.message().find("room for 5"), std::string::npos) << too_many.ToString();
  EXPECT_EQ(roomy.num_frames(), 5);
  ASSERT_TRUE(roomy.ResizeWithinCapacity(1).ok());
  EXPECT_EQ(roomy.frame_capacity(), 5) << "shrinking keeps the room";
}

TEST(Clip, NormalizeFrameIsCreatesArithmetic) {
  std::vector<Eigen::Quaterniond> rot(6, Eigen::Quaterniond::Identity());
  auto clip = Clip::Create(testing::TwoBoneSkeleton(), 0.5, 2, rot,
                           {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  ASSERT_TRUE(clip.ok());
  const Eigen::Quaterniond raw(0.3, -1.2, 0.7, 2.9);
  clip->mutable_frame_rotations(1)[2] = raw;
  ASSERT_TRUE(clip->NormalizeFrame(1).ok());
  auto created = Clip::Create(testing::TwoBoneSkeleton(), 0.5, 1, {rot[0], rot[1], raw},
                              {Eigen::Vector3d::Zero()});
  ASSERT_TRUE(created.ok());
  EXPECT_EQ(clip->local_rotation(1, 2).coeffs(), created->local_rotation(0, 2).coeffs());
  clip->mutable_frame_rotations(1)[0] = Eigen::Quaterniond(0, 0, 0, 0);
  const Status zero = clip->NormalizeFrame(1);
  EXPECT_NE(zero.message().find("frame 1, joint 'root'"), std::string::npos) << zero.ToString();
  clip->mutable_frame_rotations(1)[0] = Eigen::Quaterniond::Identity();
  clip->mutable_frame_translations(1)[0] = Eigen::Vector3d(std::nan(""), 0, 0);
  const Status nan = clip->NormalizeFrame(1);
  EXPECT_NE(nan.message().find("frame 1: translation is not finite"), std::string::npos)
      << nan.ToString();
  EXPECT_FALSE(clip->NormalizeFrame(2).ok());
}

}  // namespace
}  // namespace circumplex
