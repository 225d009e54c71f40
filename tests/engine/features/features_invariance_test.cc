// The features see the motion, not where it happens, which way it faces,
// the file's up axis or its length unit.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/features/features.h"
#include "tests/engine/features/star_clip.h"

namespace circumplex {
namespace {

using P = BodyPart;
using testing::MakeStarClip;
using testing::StarBody;
using testing::StarMap;
using testing::StarPose;

constexpr double kDt = 1.0 / 30.0;

// A turning, bobbing, arm-swinging walk of a 2 m figure (metres, Y up), so
// every feature is non-trivial and the heading changes through the clip.
std::vector<StarPose> TurningWalk(int frames) {
  std::vector<StarPose> poses(frames, testing::StandingPose());
  for (int f = 0; f < frames; ++f) {
    const double t = f * kDt;
    const double yaw = 0.6 * t;  // rad, turning left
    const Eigen::AngleAxisd turn(yaw, Eigen::Vector3d::UnitY());
    const Eigen::Vector3d root(1.5 * std::sin(yaw), 0.03 * std::sin(4 * M_PI * t),
                               1.5 * (1 - std::cos(yaw)));
    StarPose& p = poses[f];
    const double swing = std::sin(2 * M_PI * t);
    p[static_cast<int>(P::kLeftHand)] +=
        Eigen::Vector3d(0.1 * swing, 0.3 * swing * swing, 0.3 * swing);
    p[static_cast<int>(P::kRightHand)] +=
        Eigen::Vector3d(0, 0.5 * std::max(0.0, -swing), -0.3 * swing);
    p[static_cast<int>(P::kLeftFoot)] +=
        Eigen::Vector3d(0, 0.1 * std::max(0.0, swing), 0.25 * swing);
    p[static_cast<int>(P::kRightFoot)] +=
        Eigen::Vector3d(0, 0.1 * std::max(0.0, -swing), -0.25 * swing);
    p[static_cast<int>(P::kHead)] += Eigen::Vector3d(0.05 * std::sin(3 * t), 0, 0.05 * swing);
    for (auto& q : p) q = turn * q + root;
  }
  return poses;
}

WindowFeatures Compute(const Clip& clip, const BodyMetrics& body) {
  auto result = ComputeWindowFeatures(clip, StarMap(), body);
  EXPECT_TRUE(result.ok()) << result.status().ToString();
  return result.ok() ? std::move(result).value() : WindowFeatures{};
}

void ExpectSameFeatures(const WindowFeatures& a, const WindowFeatures& b, double tol) {
  ASSERT_EQ(a.num_windows(), b.num_windows());
  ASSERT_EQ(a.values.cols(), b.values.cols());
  for (int k = 0; k < a.num_windows(); ++k) {
    for (int c = 0; c < kNumDerivedFeatures; ++c) {
      // Relative for the large derivative features (jerk reaches ~100).
      const double scale = std::max(1.0, std::abs(a.values(k, c)));
      ASSERT_NEAR(a.values(k, c), b.values(k, c), tol * scale)
          << FeatureSchema()[c].name << " window " << k;
    }
  }
}

class Invariance : public ::testing::Test {
 protected:
  const int frames_ = 90;
  const std::vector<StarPose> poses_ = TurningWalk(frames_);
  const WindowFeatures reference_ = Compute(MakeStarClip(poses_), StarBody());
};

TEST_F(Invariance, ReferenceIsNonTrivial) {
  ASSERT_EQ(reference_.num_windows(), frames_ - kWindowFrames + 1);
  EXPECT_TRUE(reference_.values.allFinite());
  const auto& v = reference_.values;
  EXPECT_GT(v(0, FindFeature("total_distance.value")), 0.1);
  EXPECT_GT(v(0, FindFeature("area_per_second.mean")), 1e-4);
  EXPECT_GT(v(0, FindFeature("volume_all_joints.std")), 1e-4);
  EXPECT_GT(v(0, FindFeature("hands_level.middle")), 0.0);
}

TEST_F(Invariance, TranslationAndHeading) {
  for (double yaw_deg : {0.0, 37.0, 180.0, -100.0}) {
    Eigen::Isometry3d moved = Eigen::Isometry3d::Identity();
    moved.translate(Eigen::Vector3d(3.0, 0.0, -2.0));
    moved.rotate(Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()));
    const WindowFeatures w = Compute(MakeStarClip(poses_, kDt, moved), StarBody());
    SCOPED_TRACE("yaw " + std::to_string(yaw_deg));
    ExpectSameFeatures(reference_, w, 1e-9);
  }
}

TEST_F(Invariance, LengthUnit) {
  // The same motion in centimetres with a 200 cm body.
  std::vector<StarPose> cm = poses_;
  for (auto& pose : cm) {
    for (auto& p : pose) p *= 100.0;
  }
  BodyMetrics body = StarBody(200.0);
  body.metres_per_unit = 0.01;
  ExpectSameFeatures(reference_, Compute(MakeStarClip(cm), body), 1e-9);
}

TEST_F(Invariance, UpAxisAndFloor) {
  // Z up (a +90 degree turn about X takes +Y to +Z), floor raised to 0.7.
  Eigen::Isometry3d z_up(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  z_up.pretranslate(Eigen::Vector3d(0, 0, 0.7));
  BodyMetrics body = StarBody();
  body.up_axis = 2;
  body.floor_height_units = 0.7;
  ExpectSameFeatures(reference_, Compute(MakeStarClip(poses_, kDt, z_up), body), 1e-9);
  // -Z up, floor at 0: heights are -z.
  const Eigen::Isometry3d z_down(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));
  body.up_sign = -1.0;
  body.floor_height_units = 0.0;
  ExpectSameFeatures(reference_, Compute(MakeStarClip(poses_, kDt, z_down), body), 1e-9);
}

}  // namespace
}  // namespace circumplex
