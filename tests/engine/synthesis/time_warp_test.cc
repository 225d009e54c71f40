#include "engine/synthesis/time_warp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "engine/motion/bvh.h"
#include "engine/motion/resample.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

// One joint turning about z at 90 deg/s, and a root moving along x at 1
// unit/s, at `rate_hz`.
Clip TurningClip(int frames, double rate_hz) {
  std::vector<JointDesc> joints(1);
  joints[0].name = "root";
  joints[0].channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition,
                        ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kYrotation};
  Result<Skeleton> skeleton = Skeleton::Create(joints);
  std::vector<Eigen::Quaterniond> rotations;
  std::vector<Eigen::Vector3d> translations;
  for (int f = 0; f < frames; ++f) {
    const double t = f / rate_hz;
    rotations.emplace_back(Eigen::AngleAxisd(M_PI / 2 * t, Eigen::Vector3d::UnitZ()));
    translations.emplace_back(t, 0, 0);
  }
  return std::move(Clip::Create(*skeleton, 1.0 / rate_hz, frames, rotations, translations)).value();
}

TEST(TimeWarpTest, IdentityAndUniform) {
  const TimeWarp identity;
  EXPECT_TRUE(identity.IsIdentity());
  EXPECT_DOUBLE_EQ(identity.OutputTime(2.5), 2.5);
  const Result<TimeWarp> faster = TimeWarp::Uniform(1.25);
  ASSERT_TRUE(faster.ok());
  EXPECT_FALSE(faster->IsIdentity());
  EXPECT_NEAR(faster->OutputTime(5.0), 4.0, 1e-12);
  EXPECT_NEAR(faster->InputTime(4.0), 5.0, 1e-12);
  EXPECT_DOUBLE_EQ(faster->RateAt(3.0), 1.25);
  EXPECT_FALSE(TimeWarp::Uniform(0.0).ok());
  EXPECT_FALSE(TimeWarp::Uniform(-1.0).ok());
  EXPECT_FALSE(TimeWarp::Uniform(std::nan("")).ok());
}

// A rate rising linearly from 1 to 2 over [0, 1] s: u(t) = ln(1 + t) on it,
// then (t - 1) / 2 more.
TEST(TimeWarpTest, LinearRateHasTheLogarithmicWarp) {
  const Result<TimeWarp> warp = TimeWarp::FromKnots({0.0, 1.0}, {1.0, 2.0});
  ASSERT_TRUE(warp.ok());
  EXPECT_NEAR(warp->OutputTime(0.5), std::log(1.5), 1e-12);
  EXPECT_NEAR(warp->OutputTime(1.0), std::log(2.0), 1e-12);
  EXPECT_NEAR(warp->OutputTime(3.0), std::log(2.0) + 1.0, 1e-12);
  EXPECT_NEAR(warp->RateAt(0.25), 1.25, 1e-12);
  for (double t = 0.0; t < 3.0; t += 0.137) {
    EXPECT_NEAR(warp->InputTime(warp->OutputTime(t)), t, 1e-12) << t;
  }
}

TEST(TimeWarpTest, OutputTimeIsStrictlyIncreasing) {
  const Result<TimeWarp> warp = TimeWarp::FromKnots({0.0, 0.4, 0.9, 2.0}, {0.7, 1.4, 1.4, 0.9});
  ASSERT_TRUE(warp.ok());
  double last = -1.0;
  for (double t = 0.0; t <= 2.5; t += 0.01) {
    const double u = warp->OutputTime(t);
    EXPECT_GT(u, last);
    last = u;
    EXPECT_NEAR(warp->InputTime(u), t, 1e-10);
  }
}

TEST(TimeWarpTest, RefusesBadKnots) {
  EXPECT_FALSE(TimeWarp::FromKnots({}, {}).ok());
  EXPECT_FALSE(TimeWarp::FromKnots({0.0, 1.0}, {1.0}).ok());
  EXPECT_FALSE(TimeWarp::FromKnots({0.0, 0.0}, {1.0, 1.0}).ok());
  EXPECT_FALSE(TimeWarp::FromKnots({0.0, 1.0}, {1.0, 0.0}).ok());
}

TEST(TimeWarpTest, FasterPlaybackKeepsTheRateAndShortensTheClip) {
  const Clip clip = TurningClip(91, 30.0);  // 3 s
  const Result<TimeWarp> warp = TimeWarp::Uniform(1.5);
  const Result<Clip> out = ApplyTimeWarp(clip, *warp);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_DOUBLE_EQ(out->frame_time_s(), clip.frame_time_s());
  EXPECT_EQ(out->num_frames(), 61);  // 2 s at 30 Hz, both ends included
  EXPECT_NEAR(out->duration_s(), 2.0, 1e-9);
  // Output frame k shows input time 1.5 k / 30: the root at x = 1.5 k / 30.
  for (int k = 0; k < out->num_frames(); k += 7) {
    EXPECT_NEAR(out->local_translation(k, 0).x(), 1.5 * k / 30.0, 1e-9);
    const Eigen::Quaterniond expected(
        Eigen::AngleAxisd(M_PI / 2 * 1.5 * k / 30.0, Eigen::Vector3d::UnitZ()));
    EXPECT_QUAT_NEAR(out->local_rotation(k, 0), expected, 1e-9);
  }
}

TEST(TimeWarpTest, SlowerPlaybackOnA120HzClip) {
  const Clip clip = TurningClip(241, 120.0);  // 2 s
  const Result<Clip> out = ApplyTimeWarp(clip, *TimeWarp::Uniform(0.8));
  ASSERT_TRUE(out.ok());
  EXPECT_DOUBLE_EQ(out->frame_rate_hz(), 120.0);
  EXPECT_EQ(out->num_frames(), 301);  // 2.5 s
  EXPECT_NEAR(out->local_translation(300, 0).x(), 2.0, 1e-9);
}

TEST(TimeWarpTest, IdentityReturnsACopy) {
  const Clip clip = TurningClip(10, 30.0);
  const Result<Clip> out = ApplyTimeWarp(clip, TimeWarp());
  ASSERT_TRUE(out.ok());
  ASSERT_EQ(out->num_frames(), 10);
  for (int f = 0; f < 10; ++f) {
    EXPECT_EQ(out->local_rotation(f, 0).coeffs(), clip.local_rotation(f, 0).coeffs());
  }
}

TEST(TimeWarpTest, RefusesTooManyFrames) {
  const Clip clip = TurningClip(100, 30.0);
  const Result<Clip> out = ApplyTimeWarp(clip, *TimeWarp::Uniform(0.01), 1000);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kOutOfRange);
}

TEST(TimeWarpTest, RealClipKeepsItsSkeletonAndLayout) {
  CIRCUMPLEX_REQUIRE_DATA();
  const Result<Clip> clip = LoadBvhClip(testing::DataDir() + "/cmu-131/131_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const Result<Clip> out = ApplyTimeWarp(*clip, *TimeWarp::Uniform(1.2));
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->num_joints(), clip->num_joints());
  EXPECT_EQ(out->skeleton().num_channels(), clip->skeleton().num_channels());
  EXPECT_DOUBLE_EQ(out->frame_time_s(), clip->frame_time_s());
  EXPECT_NEAR(out->duration_s(), clip->duration_s() / 1.2, clip->frame_time_s());
  // Frame 6 of the output is input frame 7.2.
  std::vector<Eigen::Quaterniond> r(clip->num_joints());
  std::vector<Eigen::Vector3d> t(clip->skeleton().num_translated_joints());
  SampleClipAt(*clip, 6 * 1.2 * clip->frame_time_s(), r.data(), t.data());
  for (int j = 0; j < clip->num_joints(); ++j)
    EXPECT_QUAT_NEAR(out->local_rotation(6, j), r[j], 1e-9);
}

// ApplyTimeWarpInPlace against ApplyTimeWarp on a copy: the same bits, in
// the clip's own buffers whenever they have room.
void ExpectInPlaceMatchesCopy(const Clip& input, const TimeWarp& warp) {
  const Result<Clip> copied = ApplyTimeWarp(input, warp);
  ASSERT_TRUE(copied.ok()) << copied.status().ToString();
  Clip clip = input.CopyWithRoom(copied->num_frames());
  const Eigen::Quaterniond* buffer = clip.local_rotations().data();
  const Status status = ApplyTimeWarpInPlace(warp, &clip);
  ASSERT_TRUE(status.ok()) << status.ToString();
  EXPECT_EQ(clip.local_rotations().data(), buffer) << "reallocated";
  ASSERT_EQ(clip.num_frames(), copied->num_frames());
  EXPECT_DOUBLE_EQ(clip.frame_time_s(), copied->frame_time_s());
  // Byte for byte: a rounding difference anywhere fails.
  ASSERT_EQ(clip.local_rotations().size(), copied->local_rotations().size());
  EXPECT_EQ(0, std::memcmp(clip.local_rotations().data(), copied->local_rotations().data(),
                           clip.local_rotations().size() * sizeof(Eigen::Quaterniond)));
  ASSERT_EQ(clip.translations().size(), copied->translations().size());
  EXPECT_EQ(0, std::memcmp(clip.translations().data(), copied->translations().data(),
                           clip.translations().size() * sizeof(Eigen::Vector3d)));
}

TEST(TimeWarpTest, InPlaceGivesTheCopysFramesFasterSlowerAndVarying) {
  const Clip clip = TurningClip(241, 120.0);
  for (const double rate : {1.5, 1.0001, 0.9999, 0.8, 0.3, 3.7}) {
    SCOPED_TRACE("rate " + std::to_string(rate));
    ExpectInPlaceMatchesCopy(clip, *TimeWarp::Uniform(rate));
  }
  // Varying rates read ahead of the slot written in one part and behind it
  // in another: the frames still read are set aside.
  const std::vector<std::vector<double>> rates = {{0.5, 2.0, 0.7}, {2.0, 0.4, 1.6}};
  for (const std::vector<double>& r : rates) {
    SCOPED_TRACE("knots " + std::to_string(r[0]) + " " + std::to_string(r[1]));
    ExpectInPlaceMatchesCopy(clip, *TimeWarp::FromKnots({0.2, 1.0, 1.8}, r));
  }
}

TEST(TimeWarpTest, InPlaceOnARealClip) {
  CIRCUMPLEX_REQUIRE_DATA();
  const Result<Clip> clip = LoadBvhClip(testing::DataDir() + "/cmu-131/131_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  ExpectInPlaceMatchesCopy(*clip, *TimeWarp::Uniform(0.94));
  ExpectInPlaceMatchesCopy(*clip, *TimeWarp::Uniform(1.2));
}

TEST(TimeWarpTest, InPlaceWithoutRoomWarpsThroughACopy) {
  const Clip input = TurningClip(91, 30.0);
  const Result<Clip> copied = ApplyTimeWarp(input, *TimeWarp::Uniform(0.7));
  ASSERT_TRUE(copied.ok());
  Clip clip = input.Copy();
  ASSERT_LT(clip.frame_capacity(), copied->num_frames());
  ASSERT_TRUE(ApplyTimeWarpInPlace(*TimeWarp::Uniform(0.7), &clip).ok());
  ASSERT_EQ(clip.num_frames(), copied->num_frames());
  for (int f = 0; f < clip.num_frames(); ++f) {
    EXPECT_EQ(clip.local_rotation(f, 0).coeffs(), copied->local_rotation(f, 0).coeffs());
  }
  Clip too_long = input.Copy();
  const Status refused = ApplyTimeWarpInPlace(*TimeWarp::Uniform(0.01), &too_long, 1000);
  EXPECT_EQ(refused.code(), StatusCode::kOutOfRange);
  EXPECT_EQ(too_long.num_frames(), 91);  // refused before any frame was written
}

}  // namespace
}  // namespace circumplex
