#include "engine/synthesis/joint_limits.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/motion/bvh.h"
#include "tests/engine/motion/test_clips.h"
#include "tests/engine/synthesis/test_humanoid.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

namespace tj = testing;

Eigen::Quaterniond About(const Eigen::Vector3d& axis, double rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(rad, axis.normalized()));
}

// The two-bone test skeleton with joint "a" turning about Z from 0 to
// `max_rad` over `frames` frames; root and "b" at identity.
Clip SwingClip(double max_rad, int frames = 31) {
  std::vector<Eigen::Quaterniond> rot;
  std::vector<Eigen::Vector3d> tr;
  for (int f = 0; f < frames; ++f) {
    rot.push_back(Eigen::Quaterniond::Identity());
    rot.push_back(About(Eigen::Vector3d::UnitZ(), max_rad * f / (frames - 1)));
    rot.push_back(Eigen::Quaterniond::Identity());
    tr.push_back(Eigen::Vector3d::Zero());
  }
  return std::move(Clip::Create(tj::TwoBoneSkeleton(), 1.0 / 30, frames, rot, tr)).value();
}

TEST(JointLimitsValidity, RefusesBadInputs) {
  const Clip clip = SwingClip(1.0);
  const Clip* clips[] = {&clip};
  const JointLimits none;
  // No clips, a null clip.
  EXPECT_EQ(LearnJointLimits(Span<const Clip* const>(), none).status().code(),
            StatusCode::kInvalidArgument);
  const Clip* null_clip[] = {nullptr};
  EXPECT_EQ(LearnJointLimits(Span<const Clip* const>(null_clip, 1), none).status().code(),
            StatusCode::kInvalidArgument);
  // A clip with no frames.
  auto empty = Clip::Create(tj::TwoBoneSkeleton(), 1.0 / 30, 0, {}, {});
  ASSERT_TRUE(empty.ok());
  const Clip* with_empty[] = {&clip, &*empty};
  EXPECT_EQ(LearnJointLimits(Span<const Clip* const>(with_empty, 2), none).status().code(),
            StatusCode::kInvalidArgument);
  // Clips of different skeletons.
  const Clip other = tj::StandingClip();
  const Clip* mixed[] = {&clip, &other};
  EXPECT_EQ(LearnJointLimits(Span<const Clip* const>(mixed, 2), none).status().code(),
            StatusCode::kInvalidArgument);
  // Bad options.
  LearnJointLimitsOptions options;
  options.margin_rad = -0.1;
  EXPECT_EQ(LearnJointLimits(Span<const Clip* const>(clips, 1), none, options).status().code(),
            StatusCode::kInvalidArgument);
  options = {};
  options.frame_stride = 0;
  EXPECT_EQ(options.Validate().code(), StatusCode::kInvalidArgument);
  options = {};
  options.max_angle_rad = 4.0;
  EXPECT_EQ(options.Validate().code(), StatusCode::kInvalidArgument);
  // A fallback sized for another skeleton.
  JointLimits wrong;
  wrong.joints.resize(7);
  EXPECT_EQ(LearnJointLimits(Span<const Clip* const>(clips, 1), wrong).status().code(),
            StatusCode::kInvalidArgument);
  // ValidateFor: size and ordering.
  JointLimits limits;
  EXPECT_TRUE(limits.ValidateFor(clip.skeleton()).ok());  // empty: no limits
  limits.joints.resize(3);
  EXPECT_TRUE(limits.ValidateFor(clip.skeleton()).ok());
  limits.joints[1].enabled = true;
  limits.joints[1].lower_rad = Eigen::Vector3d(0.1, 0, 0);
  limits.joints[1].upper_rad = Eigen::Vector3d(0.0, 0, 0);
  EXPECT_EQ(limits.ValidateFor(clip.skeleton()).code(), StatusCode::kInvalidArgument);
  limits.joints[1].lower_rad = Eigen::Vector3d(std::nan(""), 0, 0);
  EXPECT_EQ(limits.ValidateFor(clip.skeleton()).code(), StatusCode::kInvalidArgument);
}

TEST(RotationVector, KnownRotations) {
  EXPECT_TRUE(RotationVector(Eigen::Quaterniond::Identity()).isZero(0.0));
  const Eigen::Vector3d r = RotationVector(About(Eigen::Vector3d::UnitX(), M_PI / 2));
  EXPECT_TRUE(r.isApprox(Eigen::Vector3d(M_PI / 2, 0, 0), 1e-14));
  // q and -q are the same rotation.
  Eigen::Quaterniond q = About(Eigen::Vector3d(1, 2, 3), 2.5);
  Eigen::Quaterniond minus_q(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_TRUE(RotationVector(q).isApprox(RotationVector(minus_q), 1e-14));
  EXPECT_NEAR(RotationVector(q).norm(), 2.5, 1e-14);
  // Tiny angles keep full precision.
  EXPECT_NEAR(RotationVector(About(Eigen::Vector3d::UnitY(), 1e-9)).y(), 1e-9, 1e-24);
}

TEST(LimitExcess, ZeroInsideDistanceOutside) {
  JointLimit limit;
  EXPECT_EQ(LimitExcessRad(limit, About(Eigen::Vector3d::UnitZ(), 3.0)), 0.0);  // disabled
  limit.enabled = true;
  limit.lower_rad = Eigen::Vector3d(-0.2, -0.2, -0.5);
  limit.upper_rad = Eigen::Vector3d(0.2, 0.2, 0.5);
  EXPECT_EQ(LimitExcessRad(limit, About(Eigen::Vector3d::UnitZ(), 0.4)), 0.0);
  EXPECT_NEAR(LimitExcessRad(limit, About(Eigen::Vector3d::UnitZ(), 0.7)), 0.2, 1e-12);
  EXPECT_NEAR(LimitExcessRad(limit, About(Eigen::Vector3d::UnitX(), -0.5)), 0.3, 1e-12);
}

TEST(LearnJointLimits, RangeOfOneSwingingJointPlusMargin) {
  const Clip clip = SwingClip(1.0);
  const Clip* clips[] = {&clip};
  LearnJointLimitsOptions options;
  options.margin_rad = 0.1;
  auto limits = LearnJointLimits(Span<const Clip* const>(clips, 1), JointLimits{}, options);
  ASSERT_TRUE(limits.ok()) << limits.status().ToString();
  ASSERT_EQ(limits->joints.size(), 3u);
  const JointLimit& a = limits->joints[1];
  ASSERT_TRUE(a.enabled);
  EXPECT_TRUE(a.lower_rad.isApprox(Eigen::Vector3d(-0.1, -0.1, -0.1), 1e-12));
  EXPECT_TRUE(a.upper_rad.isApprox(Eigen::Vector3d(0.1, 0.1, 1.1), 1e-12));
  // Joints that never move get a margin-wide box around identity.
  EXPECT_TRUE(limits->joints[2].upper_rad.isApprox(Eigen::Vector3d::Constant(0.1), 1e-12));
  // Every frame lies inside; a larger swing does not.
  for (int f = 0; f < clip.num_frames(); ++f) {
    EXPECT_EQ(LimitExcessRad(a, clip.local_rotation(f, 1)), 0.0);
  }
  EXPECT_NEAR(LimitExcessRad(a, About(Eigen::Vector3d::UnitZ(), 1.3)), 0.2, 1e-12);
  // A stride still finds the end points here (frames 0 and 30).
  options.frame_stride = 10;
  auto strided = LearnJointLimits(Span<const Clip* const>(clips, 1), JointLimits{}, options);
  ASSERT_TRUE(strided.ok());
  EXPECT_TRUE(strided->joints[1].upper_rad.isApprox(a.upper_rad, 1e-12));
}

TEST(LearnJointLimits, AJointNearHalfATurnFallsBack) {
  const Clip clip = SwingClip(0.95 * M_PI);  // past max_angle_rad = 0.9 pi
  const Clip* clips[] = {&clip};
  auto unlimited = LearnJointLimits(Span<const Clip* const>(clips, 1), JointLimits{});
  ASSERT_TRUE(unlimited.ok());
  EXPECT_FALSE(unlimited->joints[1].enabled);
  EXPECT_TRUE(unlimited->joints[2].enabled);
  JointLimits fallback;
  fallback.joints.resize(3);
  fallback.joints[1].enabled = true;
  fallback.joints[1].lower_rad = Eigen::Vector3d::Constant(-2.0);
  fallback.joints[1].upper_rad = Eigen::Vector3d::Constant(2.0);
  auto with_fallback = LearnJointLimits(Span<const Clip* const>(clips, 1), fallback);
  ASSERT_TRUE(with_fallback.ok());
  EXPECT_TRUE(with_fallback->joints[1].enabled);
  EXPECT_EQ(with_fallback->joints[1].upper_rad, Eigen::Vector3d::Constant(2.0));
}

TEST(DefaultJointLimits, LooseBoxesByRole) {
  const Skeleton skeleton = tj::TestHumanoidSkeleton();
  const JointLimits limits = DefaultJointLimits(skeleton, tj::TestHumanoidMap());
  ASSERT_TRUE(limits.ValidateFor(skeleton).ok());
  ASSERT_EQ(limits.joints.size(), static_cast<size_t>(tj::kNumTestJoints));
  EXPECT_NEAR(limits.joints[tj::kLElbow].upper_rad.x(), 2.8, 1e-12);
  EXPECT_NEAR(limits.joints[tj::kRKnee].lower_rad.z(), -2.8, 1e-12);
  EXPECT_NEAR(limits.joints[tj::kSpine].upper_rad.y(), 1.2, 1e-12);
  EXPECT_NEAR(limits.joints[tj::kNeck].upper_rad.y(), 1.2, 1e-12);
  EXPECT_NEAR(limits.joints[tj::kLCollar].upper_rad.z(), 0.8, 1e-12);
  for (int j : {tj::kHips, tj::kLShoulder, tj::kRHip, tj::kLHand, tj::kLFinger, tj::kHead}) {
    EXPECT_FALSE(limits.joints[j].enabled) << j;
  }
  // The standing pose is well inside.
  const std::vector<Eigen::Quaterniond> pose = tj::StandingPose();
  for (int j = 0; j < tj::kNumTestJoints; ++j) {
    EXPECT_EQ(LimitExcessRad(limits.joints[j], pose[j]), 0.0) << j;
  }
}

TEST(LearnJointLimitsBandai, LearnedLimitsHoldOnTheirClipsAndMostlyOnOthers) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string dir = testing::DataDir() + "/bandai-namco-1/bvh/";
  std::vector<Clip> train;
  for (const char* name : {"dataset-1_walk_normal_001.bvh", "dataset-1_run_normal_001.bvh",
                           "dataset-1_dance-short_normal_001.bvh"}) {
    auto clip = LoadBvhClip(dir + name);
    ASSERT_TRUE(clip.ok()) << clip.status().ToString();
    train.push_back(std::move(clip).value());
  }
  std::vector<const Clip*> pointers;
  for (const Clip& c : train) pointers.push_back(&c);
  const Skeleton& skeleton = train[0].skeleton();
  const JointLimits fallback = DefaultJointLimits(skeleton, tj::BandaiMap(skeleton));
  auto limits = LearnJointLimits(pointers, fallback);
  ASSERT_TRUE(limits.ok()) << limits.status().ToString();
  ASSERT_TRUE(limits->ValidateFor(skeleton).ok());
  int enabled = 0;
  for (const JointLimit& l : limits->joints) enabled += l.enabled ? 1 : 0;
  EXPECT_GE(enabled, skeleton.num_joints() / 2);
  // Learned boxes are tighter than the loose defaults on the elbow.
  const int elbow = skeleton.FindJoint("LowerArm_L");
  ASSERT_TRUE(limits->joints[elbow].enabled);
  EXPECT_LT((limits->joints[elbow].upper_rad - limits->joints[elbow].lower_rad).maxCoeff(), 5.6);
  for (const Clip& clip : train) {
    for (int f = 0; f < clip.num_frames(); ++f) {
      for (int j = 0; j < clip.num_joints(); ++j) {
        ASSERT_EQ(LimitExcessRad(limits->joints[j], clip.local_rotation(f, j)), 0.0)
            << skeleton.name(j) << " frame " << f;
      }
    }
  }
  // An unseen clip of another style stays mostly inside (with the margin).
  auto unseen = LoadBvhClip(dir + "dataset-1_walk_angry_001.bvh");
  ASSERT_TRUE(unseen.ok());
  int inside = 0, total = 0;
  for (int f = 0; f < unseen->num_frames(); ++f) {
    for (int j = 0; j < unseen->num_joints(); ++j) {
      inside += LimitExcessRad(limits->joints[j], unseen->local_rotation(f, j)) == 0.0 ? 1 : 0;
      ++total;
    }
  }
  EXPECT_GT(static_cast<double>(inside) / total, 0.95);
}

}  // namespace
}  // namespace circumplex
