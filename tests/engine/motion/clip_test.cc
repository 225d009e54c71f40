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

}  // namespace
}  // namespace circumplex
