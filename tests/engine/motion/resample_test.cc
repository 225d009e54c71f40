#include "engine/motion/resample.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/engine/motion/test_clips.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

Eigen::Quaterniond AboutZ(double deg) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
}

// 121 frames at 120 Hz (1 s): root x = frame index, joint a turns 1 deg/frame.
Clip Ramp120() {
  std::vector<Eigen::Quaterniond> rot;
  std::vector<Eigen::Vector3d> tr;
  for (int f = 0; f <= 120; ++f) {
    rot.push_back(Eigen::Quaterniond::Identity());
    rot.push_back(AboutZ(f));
    rot.push_back(Eigen::Quaterniond::Identity());
    tr.push_back(Eigen::Vector3d(f, 0, 0));
  }
  return std::move(Clip::Create(testing::TwoBoneSkeleton(), 1.0 / 120, 121, rot, tr)).value();
}

TEST(ResampleValidity, RefusesBadRates) {
  const Clip clip = Ramp120();
  EXPECT_FALSE(ResampleClip(clip, 0.0).ok());
  EXPECT_FALSE(ResampleClip(clip, -30.0).ok());
  EXPECT_FALSE(ResampleClip(clip, std::nan("")).ok());
  auto huge = ResampleClip(clip, 1e9, 1000);
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.status().code(), StatusCode::kOutOfRange);
}

TEST(Resample, DownTo30HzKeepsLengthAndValues) {
  auto out = ResampleClip(Ramp120(), 30.0);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->num_frames(), 31);  // 0 .. 1 s inclusive
  EXPECT_NEAR(out->frame_time_s(), 1.0 / 30, 1e-15);
  EXPECT_NEAR(out->duration_s(), 1.0, 1e-12);
  for (int k = 0; k < 31; ++k) {
    EXPECT_NEAR(out->local_translation(k, 0).x(), 4.0 * k, 1e-9);
    EXPECT_QUAT_NEAR(out->local_rotation(k, 1), AboutZ(4.0 * k), 1e-12);
  }
}

TEST(Resample, UpsamplingInterpolates) {
  auto out = ResampleClip(Ramp120(), 240.0);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->num_frames(), 241);
  EXPECT_NEAR(out->local_translation(1, 0).x(), 0.5, 1e-9);         // lerp
  EXPECT_QUAT_NEAR(out->local_rotation(1, 1), AboutZ(0.5), 1e-12);  // slerp
}

TEST(Resample, SingleFrameClip) {
  std::vector<Eigen::Quaterniond> rot(3, Eigen::Quaterniond::Identity());
  auto clip = Clip::Create(testing::TwoBoneSkeleton(), 0.01, 1, rot, {Eigen::Vector3d(1, 2, 3)});
  ASSERT_TRUE(clip.ok());
  auto out = ResampleClip(*clip, 30.0);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->num_frames(), 1);
  EXPECT_TRUE(out->local_translation(0, 0).isApprox(Eigen::Vector3d(1, 2, 3)));
}

}  // namespace
}  // namespace circumplex
