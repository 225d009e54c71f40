// Features of constructed poses and motions whose answers are known.
#include "engine/features/features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/engine/features/star_clip.h"

namespace circumplex {
namespace {

using P = BodyPart;
using testing::At;
using testing::MakeStarClip;
using testing::StandingPose;
using testing::StarBody;
using testing::StarMap;
using testing::StarPose;
using testing::Translating;

constexpr double kDt = 1.0 / 30.0;
constexpr double kTol = 1e-9;

int Col(const std::string& name) {
  const int c = FindFeature(name);
  EXPECT_GE(c, 0) << "no feature " << name;
  return c;
}

WindowFeatures Features(const std::vector<StarPose>& poses, FeatureOptions options = {},
                        const BodyMetrics& body = StarBody()) {
  const Clip clip = MakeStarClip(poses);
  auto result = ComputeWindowFeatures(clip, StarMap(), body, options);
  EXPECT_TRUE(result.ok()) << result.status().ToString();
  return result.ok() ? std::move(result).value() : WindowFeatures{};
}

// One window over the whole clip.
FeatureOptions WholeClip(int frames) {
  FeatureOptions o;
  o.window_frames = frames;
  return o;
}

TEST(Features, StaticPoseDistances) {
  StarPose pose = StandingPose();
  At(pose, P::kLeftHand) = {0.5, 0.95, 0.0};  // hands 1 m apart on a 2 m figure
  At(pose, P::kRightHand) = {-0.5, 0.95, 0.0};
  const WindowFeatures wf = Features(std::vector<StarPose>(40, pose));
  ASSERT_EQ(wf.num_windows(), 6);
  for (int k = 0; k < wf.num_windows(); ++k) {
    const auto v = wf.values.row(k);
    EXPECT_NEAR(v(Col("hand_hand_distance.mean")), 0.5, kTol);
    EXPECT_NEAR(v(Col("hand_hand_distance.max")), 0.5, kTol);
    EXPECT_NEAR(v(Col("hand_hand_distance.min")), 0.5, kTol);
    EXPECT_NEAR(v(Col("hand_hand_distance.std")), 0.0, kTol);
    EXPECT_NEAR(v(Col("foot_hip_distance_left.mean")), 0.87 / 2, kTol);
    EXPECT_NEAR(v(Col("foot_hip_distance_right.mean")), 0.87 / 2, kTol);
    EXPECT_NEAR(v(Col("hand_shoulder_distance_left.mean")), std::hypot(0.3, 0.55) / 2, kTol);
    EXPECT_NEAR(v(Col("hand_head_distance_right.mean")), std::hypot(0.5, 0.75) / 2, kTol);
    EXPECT_NEAR(v(Col("hand_hip_distance_left.mean")), 0.4 / 2, kTol);
    EXPECT_NEAR(v(Col("hip_ground_distance.mean")), 0.5, kTol);
    EXPECT_NEAR(v(Col("hip_ground_minus_foot_hip.mean")), 0.5 - 0.87 / 2, kTol);
    EXPECT_NEAR(v(Col("foot_foot_distance.mean")), 0.1, kTol);
    EXPECT_NEAR(v(Col("hand_chest_distance_left.mean")), std::hypot(0.5, 0.35) / 2, kTol);
    EXPECT_NEAR(v(Col("torso_height.mean")), 0.35, kTol);
    // Nothing moves.
    EXPECT_NEAR(v(Col("pelvis_speed.max")), 0.0, kTol);
    EXPECT_NEAR(v(Col("hand_acceleration_left.max")), 0.0, kTol);
    EXPECT_NEAR(v(Col("jerk.max")), 0.0, kTol);
    EXPECT_EQ(v(Col("deceleration_peaks.value")), 0.0);
    EXPECT_NEAR(v(Col("total_distance.value")), 0.0, kTol);
    EXPECT_NEAR(v(Col("area_per_second.max")), 0.0, kTol);
  }
}

TEST(Features, ConstantVelocity) {
  // 2 m/s along +Z (forwards) on a 2 m figure: 1 body height per second.
  const int frames = 60;
  const WindowFeatures wf =
      Features(Translating(StandingPose(), frames, Eigen::Vector3d(0, 0, 2.0)));
  ASSERT_EQ(wf.num_windows(), frames - kWindowFrames + 1);
  for (int k = 0; k < wf.num_windows(); ++k) {
    const auto v = wf.values.row(k);
    for (const char* joint : {"pelvis", "hand", "foot"}) {
      const std::string left = std::string(joint) == "pelvis" ? "" : "_left";
      const std::string speed = std::string(joint) + "_speed" + left;
      const std::string accel = std::string(joint) + "_acceleration" + left;
      EXPECT_NEAR(v(Col(speed + ".mean")), 1.0, 1e-9) << speed;
      EXPECT_NEAR(v(Col(speed + ".max")), 1.0, 1e-9) << speed;
      EXPECT_NEAR(v(Col(speed + ".std")), 0.0, 1e-9) << speed;
      EXPECT_NEAR(v(Col(accel + ".max")), 0.0, 1e-6) << accel;
    }
    EXPECT_NEAR(v(Col("jerk.max")), 0.0, 1e-8);  // rounding times 1/dt^3
    // 34 steps of 2/30 m each, in body heights.
    EXPECT_NEAR(v(Col("total_distance.value")), 34 * (2.0 / 30.0) / 2.0, 1e-9);
    // A straight path covers no area; the posture does not change.
    EXPECT_NEAR(v(Col("area_per_second.max")), 0.0, 1e-9);
    EXPECT_NEAR(v(Col("hip_ground_distance.std")), 0.0, 1e-9);
    EXPECT_EQ(v(Col("deceleration_peaks.value")), 0.0);
  }
}

TEST(Features, CubicMotionHasConstantJerk) {
  // x = c t^3 with c = 1 m/s^3: jerk 6 m/s^3 = 3 body heights/s^3 at every
  // frame (the finite differences are exact for cubics), acceleration 6 c t.
  const int frames = 40;
  std::vector<StarPose> poses(frames, StandingPose());
  for (int f = 0; f < frames; ++f) {
    const double t = f * kDt;
    for (auto& p : poses[f]) p.x() += t * t * t;
  }
  const WindowFeatures wf = Features(poses, WholeClip(frames));
  ASSERT_EQ(wf.num_windows(), 1);
  const auto v = wf.values.row(0);
  EXPECT_NEAR(v(Col("jerk.max")), 3.0, 1e-6);
  EXPECT_NEAR(v(Col("jerk.std")), 0.0, 1e-6);
  // The last frame repeats its neighbour's acceleration: 6 * (38 / 30) / 2.
  EXPECT_NEAR(v(Col("pelvis_acceleration.max")), 3.0 * 38.0 / 30.0, 1e-9);
  EXPECT_NEAR(v(Col("foot_acceleration_right.max")), 3.0 * 38.0 / 30.0, 1e-9);
}

TEST(Features, HandsLevelShares) {
  const int frames = 40;
  std::vector<StarPose> poses(frames, StandingPose());  // hands hang below the pelvis
  for (int f = 0; f < frames / 2; ++f) At(poses[f], P::kLeftHand).y() = 1.9;  // above the head
  WindowFeatures wf = Features(poses, WholeClip(frames));
  ASSERT_EQ(wf.num_windows(), 1);
  EXPECT_NEAR(wf.values(0, Col("hands_level.up")), 0.25, kTol);
  EXPECT_NEAR(wf.values(0, Col("hands_level.middle")), 0.0, kTol);
  EXPECT_NEAR(wf.values(0, Col("hands_level.down")), 0.75, kTol);

  for (int f = 0; f < frames / 2; ++f) At(poses[f], P::kRightHand).y() = 1.9;
  for (int f = frames / 2; f < frames; ++f) At(poses[f], P::kRightHand).y() = 1.2;  // chest
  wf = Features(poses, WholeClip(frames));
  EXPECT_NEAR(wf.values(0, Col("hands_level.up")), 0.5, kTol);
  EXPECT_NEAR(wf.values(0, Col("hands_level.middle")), 0.25, kTol);
  EXPECT_NEAR(wf.values(0, Col("hands_level.down")), 0.25, kTol);
}

// Every part inside the unit cube [0, 1]^3, with head, hands and feet
// reaching all six faces; hips along +X so the heading is +Z.
StarPose CubePose() {
  StarPose p;
  At(p, P::kPelvis) = {0.5, 0.5, 0.5};
  At(p, P::kChest) = {0.5, 0.7, 0.5};
  At(p, P::kNeck) = {0.5, 0.85, 0.5};
  At(p, P::kHead) = {0.5, 1.0, 0.5};
  At(p, P::kLeftShoulder) = {0.7, 0.8, 0.5};
  At(p, P::kLeftElbow) = {0.8, 0.7, 0.4};
  At(p, P::kLeftHand) = {1.0, 0.7, 0.0};
  At(p, P::kRightShoulder) = {0.3, 0.8, 0.5};
  At(p, P::kRightElbow) = {0.2, 0.7, 0.6};
  At(p, P::kRightHand) = {0.0, 0.7, 1.0};
  At(p, P::kLeftHip) = {0.6, 0.5, 0.5};
  At(p, P::kLeftKnee) = {0.6, 0.25, 0.5};
  At(p, P::kLeftFoot) = {0.7, 0.0, 0.2};
  At(p, P::kLeftToe) = {0.7, 0.0, 0.3};
  At(p, P::kRightHip) = {0.4, 0.5, 0.5};
  At(p, P::kRightKnee) = {0.4, 0.25, 0.5};
  At(p, P::kRightFoot) = {0.3, 0.0, 0.8};
  At(p, P::kRightToe) = {0.3, 0.0, 0.9};
  return p;
}

TEST(Features, UnitCubeVolumes) {
  const int frames = 10;
  const BodyMetrics unit_body = StarBody(1.0);
  const WindowFeatures wf =
      Features(std::vector<StarPose>(frames, CubePose()), WholeClip(frames), unit_body);
  const auto v = wf.values.row(0);
  EXPECT_NEAR(v(Col("volume_5_joints.mean")), 1.0, kTol);
  EXPECT_NEAR(v(Col("volume_all_joints.mean")), 1.0, kTol);
  EXPECT_NEAR(v(Col("total_volume.value")), 1.0, kTol);
  // Upper body: x 0..1, y 0.5..1, z 0..1. Lower body: x 0.3..0.7, y 0..0.5,
  // z 0.2..0.9. Left side: x 0.5..1 (head, chest, pelvis at 0.5), y 0..1,
  // z 0..0.5.
  EXPECT_NEAR(v(Col("volume_upper_body.mean")), 0.5, kTol);
  EXPECT_NEAR(v(Col("volume_lower_body.mean")), 0.4 * 0.5 * 0.7, kTol);
  EXPECT_NEAR(v(Col("volume_left_side.mean")), 0.5 * 1.0 * 0.5, kTol);
  EXPECT_NEAR(v(Col("volume_right_side.mean")), 0.5 * 1.0 * 0.5, kTol);

  // Twice the height: volumes are in body heights^3.
  const WindowFeatures half =
      Features(std::vector<StarPose>(frames, CubePose()), WholeClip(frames), StarBody(2.0));
  EXPECT_NEAR(half.values(0, Col("volume_all_joints.mean")), 1.0 / 8.0, kTol);

  // Turned 30 degrees about the up axis: boxes follow the hips, not the
  // world axes (a world-aligned box would grow).
  const Eigen::Isometry3d turn(Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitY()));
  const Clip clip = MakeStarClip(std::vector<StarPose>(frames, CubePose()), kDt, turn);
  auto turned = ComputeWindowFeatures(clip, StarMap(), unit_body, WholeClip(frames));
  ASSERT_TRUE(turned.ok()) << turned.status().ToString();
  EXPECT_NEAR(turned->values(0, Col("volume_all_joints.mean")), 1.0, kTol);
  EXPECT_NEAR(turned->values(0, Col("total_volume.value")), 1.0, kTol);
}

TEST(Features, TotalVolumeSweepsTheWindow) {
  // The cube figure slides 1 m sideways (along its hips) over the clip: the
  // swept box is 2 m wide while each frame's stays 1 m.
  const int frames = 31;
  const WindowFeatures wf = Features(Translating(CubePose(), frames, Eigen::Vector3d(1.0, 0, 0)),
                                     WholeClip(frames), StarBody(1.0));
  EXPECT_NEAR(wf.values(0, Col("volume_all_joints.max")), 1.0, kTol);
  EXPECT_NEAR(wf.values(0, Col("total_volume.value")), 2.0, kTol);
  EXPECT_NEAR(wf.values(0, Col("total_distance.value")), 1.0, kTol);
}

TEST(Features, AreaPerSecondOfACircle) {
  // The pelvis circles at radius 0.4 m, one turn per second: each 1 s span
  // holds 30 equally spaced points, a regular 30-gon of area
  // 15 r^2 sin(12 deg), in (body heights)^2 per second.
  const int frames = 90;
  const double r = 0.4;
  std::vector<StarPose> poses(frames, StandingPose());
  for (int f = 0; f < frames; ++f) {
    const double a = 2 * M_PI * f * kDt;
    for (auto& p : poses[f]) p += Eigen::Vector3d(r * std::cos(a), 0, r * std::sin(a));
  }
  const WindowFeatures wf = Features(poses);
  const double expected = 15 * r * r * std::sin(2 * M_PI / 30) / (2.0 * 2.0);
  for (int k = 0; k < wf.num_windows(); ++k) {
    EXPECT_NEAR(wf.values(k, Col("area_per_second.mean")), expected, 1e-9);
    EXPECT_NEAR(wf.values(k, Col("area_per_second.std")), 0.0, 1e-9);
  }
}

TEST(Features, DecelerationPeaksPerSecond) {
  // Head, hands and feet swing +-0.2 m at 1 Hz: the body-wide speed falls to
  // zero twice per period, so about 2 deceleration peaks per second.
  const int frames = 300;
  std::vector<StarPose> poses(frames, StandingPose());
  for (int f = 0; f < frames; ++f) {
    const double swing = 0.2 * std::sin(2 * M_PI * f * kDt);
    for (P part : {P::kHead, P::kLeftHand, P::kRightHand, P::kLeftFoot, P::kRightFoot}) {
      At(poses[f], part).z() += swing;
    }
  }
  const WindowFeatures whole = Features(poses, WholeClip(frames));
  EXPECT_NEAR(whole.values(0, Col("deceleration_peaks.value")), 2.0, 0.15);
  // 35-frame windows (1.17 s) hold 2 or 3 peaks.
  const WindowFeatures wf = Features(poses);
  for (int k = 0; k < wf.num_windows(); ++k) {
    const double count = wf.values(k, Col("deceleration_peaks.value")) * kWindowFrames * kDt;
    EXPECT_NEAR(count, std::round(count), 1e-9);
    EXPECT_GE(count, 2.0);
    EXPECT_LE(count, 3.0);
  }
}

TEST(Features, WindowCountAndCentres) {
  const StarPose pose = StandingPose();
  FeatureOptions options;
  WindowFeatures wf = Features(std::vector<StarPose>(100, pose), options);
  EXPECT_EQ(wf.num_windows(), 66);
  EXPECT_EQ(wf.values.rows(), 66);
  EXPECT_EQ(wf.values.cols(), kNumDerivedFeatures);
  EXPECT_EQ(wf.center_frames.front(), 17);
  EXPECT_EQ(wf.center_frames.back(), 65 + 17);
  options.window_stride = 10;
  wf = Features(std::vector<StarPose>(100, pose), options);
  EXPECT_EQ(wf.num_windows(), 7);
  EXPECT_EQ(wf.center_frames[1], 27);
  // Shorter than a window: one window over everything.
  wf = Features(std::vector<StarPose>(20, pose));
  ASSERT_EQ(wf.num_windows(), 1);
  EXPECT_EQ(wf.center_frames[0], 10);
  wf = Features(std::vector<StarPose>(kMinFeatureFrames, pose));
  EXPECT_EQ(wf.num_windows(), 1);
  EXPECT_TRUE(wf.values.allFinite());
}

TEST(Features, RefusesBadInput) {
  const StarPose pose = StandingPose();
  const auto status = [&](int frames, double dt, const HumanoidMap& map, const BodyMetrics& body,
                          FeatureOptions options = {}) {
    const Clip clip = MakeStarClip(std::vector<StarPose>(frames, pose), dt);
    return ComputeWindowFeatures(clip, map, body, options).status();
  };
  const Status short_clip = status(3, kDt, StarMap(), StarBody());
  EXPECT_EQ(short_clip.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(short_clip.message().find("at least 4 frames"), std::string::npos)
      << short_clip.message();
  EXPECT_EQ(status(40, 1.0 / 120, StarMap(), StarBody()).code(), StatusCode::kInvalidArgument);
  HumanoidMap missing = StarMap();
  missing.joint[static_cast<int>(P::kLeftHand)] = -1;
  const Status no_hand = status(40, kDt, missing, StarBody());
  EXPECT_EQ(no_hand.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(no_hand.message().find("left_hand"), std::string::npos) << no_hand.message();
  HumanoidMap outside = StarMap();
  outside.joint[static_cast<int>(P::kHead)] = 99;
  EXPECT_EQ(status(40, kDt, outside, StarBody()).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status(40, kDt, StarMap(), StarBody(0.0)).code(), StatusCode::kInvalidArgument);
  BodyMetrics bad_axis = StarBody();
  bad_axis.up_axis = 3;
  EXPECT_EQ(status(40, kDt, StarMap(), bad_axis).code(), StatusCode::kInvalidArgument);
  FeatureOptions zero_stride;
  zero_stride.window_stride = 0;
  EXPECT_EQ(status(40, kDt, StarMap(), StarBody(), zero_stride).code(),
            StatusCode::kInvalidArgument);
  FeatureOptions one_frame;
  one_frame.window_frames = 1;
  EXPECT_EQ(status(40, kDt, StarMap(), StarBody(), one_frame).code(), StatusCode::kInvalidArgument);
}

TEST(Features, ToesAreOptional) {
  HumanoidMap map = StarMap();
  map.joint[static_cast<int>(P::kLeftToe)] = -1;
  map.joint[static_cast<int>(P::kRightToe)] = -1;
  const Clip clip = MakeStarClip(std::vector<StarPose>(40, StandingPose()));
  auto wf = ComputeWindowFeatures(clip, map, StarBody());
  ASSERT_TRUE(wf.ok()) << wf.status().ToString();
  // Without the toes (0.15 m ahead of the ankles) the lower body has no depth.
  EXPECT_NEAR(wf->values(0, Col("volume_lower_body.mean")), 0.0, kTol);
  auto with_toes = ComputeWindowFeatures(clip, StarMap(), StarBody());
  ASSERT_TRUE(with_toes.ok());
  EXPECT_NEAR(with_toes->values(0, Col("volume_lower_body.mean")), (0.2 * 1.0 * 0.15) / 8.0, kTol);
}

}  // namespace
}  // namespace circumplex
