#include "engine/synthesis/keyframe_interpolation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/humanoid.h"
#include "engine/synthesis/compact_deltas.h"
#include "engine/synthesis/foot_contacts.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

// Root (translated) and one child, both turning slowly about z, at 30 Hz.
Clip TwoJointClip(int frames, double rate_hz = 30.0) {
  std::vector<JointDesc> joints(2);
  joints[0].name = "root";
  joints[0].channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition,
                        ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kYrotation};
  joints[1].name = "child";
  joints[1].parent = 0;
  joints[1].offset = Eigen::Vector3d(0, 1, 0);
  joints[1].channels = {ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kYrotation};
  const Skeleton skeleton = std::move(Skeleton::Create(joints)).value();
  std::vector<Eigen::Quaterniond> rotations;
  std::vector<Eigen::Vector3d> translations;
  for (int f = 0; f < frames; ++f) {
    const double t = f / rate_hz;
    rotations.emplace_back(Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d::UnitZ()));
    rotations.emplace_back(Eigen::AngleAxisd(-0.5 * t, Eigen::Vector3d::UnitX()));
    translations.emplace_back(t, 0.0, 0.0);
  }
  return std::move(Clip::Create(skeleton, 1.0 / rate_hz, frames, rotations, translations)).value();
}

KeyframeDelta Delta(const Clip& clip, double time_s, double child_angle, double root_dx) {
  KeyframeDelta d = KeyframeDelta::Identity(clip.skeleton(), time_s);
  d.rotation[1] = Eigen::Quaterniond(Eigen::AngleAxisd(child_angle, Eigen::Vector3d::UnitY()));
  d.translation[0] = Eigen::Vector3d(root_dx, 0, 0);
  return d;
}

TEST(KeyframeInterpolationTest, IdentityDeltasCopyTheClipExactly) {
  const Clip clip = TwoJointClip(20);
  const std::vector<KeyframeDelta> keys = {KeyframeDelta::Identity(clip.skeleton(), 0.0),
                                           KeyframeDelta::Identity(clip.skeleton(), 0.3)};
  EXPECT_TRUE(keys[0].IsIdentity());
  for (DeltaInterpolation mode : {DeltaInterpolation::kSlerp, DeltaInterpolation::kCubic}) {
    const Result<Clip> out = ApplyKeyframeDeltas(clip, keys, mode);
    ASSERT_TRUE(out.ok());
    for (int f = 0; f < 20; ++f) {
      for (int j = 0; j < 2; ++j) {
        EXPECT_EQ(out->local_rotation(f, j).coeffs(), clip.local_rotation(f, j).coeffs());
      }
      EXPECT_EQ(out->translations()[f], clip.translations()[f]);
    }
  }
}

TEST(KeyframeInterpolationTest, KeyframesGetTheirChangeExactly) {
  const Clip clip = TwoJointClip(21);
  const std::vector<KeyframeDelta> keys = {
      Delta(clip, 0.0, 0.2, 0.1), Delta(clip, 1.0 / 6, -0.1, 0.3), Delta(clip, 2.0 / 6, 0.4, -0.2),
      Delta(clip, 0.5, 0.0, 0.0), Delta(clip, 20.0 / 30, 0.1, 0.05)};
  for (DeltaInterpolation mode : {DeltaInterpolation::kSlerp, DeltaInterpolation::kCubic}) {
    const Result<Clip> out = ApplyKeyframeDeltas(clip, keys, mode);
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    for (const KeyframeDelta& k : keys) {
      const int f = static_cast<int>(std::lround(k.time_s * 30));
      EXPECT_QUAT_NEAR(out->local_rotation(f, 1), clip.local_rotation(f, 1) * k.rotation[1], 1e-12);
      EXPECT_NEAR((out->translations()[f] - clip.translations()[f] - k.translation[0]).norm(), 0.0,
                  1e-12);
    }
  }
}

TEST(KeyframeInterpolationTest, SlerpHalfwayAndHoldAfterTheLastKeyframe) {
  const Clip clip = TwoJointClip(30);
  const std::vector<KeyframeDelta> keys = {Delta(clip, 0.0, 0.0, 0.0),
                                           Delta(clip, 10.0 / 30, 0.4, 0.2)};
  const Result<Clip> out = ApplyKeyframeDeltas(clip, keys, DeltaInterpolation::kSlerp);
  ASSERT_TRUE(out.ok());
  const Eigen::Quaterniond half(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  EXPECT_QUAT_NEAR(out->local_rotation(5, 1), clip.local_rotation(5, 1) * half, 1e-12);
  EXPECT_NEAR(out->translations()[5].x() - clip.translations()[5].x(), 0.1, 1e-12);
  // Held past the last keyframe.
  const Eigen::Quaterniond full(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()));
  EXPECT_QUAT_NEAR(out->local_rotation(25, 1), clip.local_rotation(25, 1) * full, 1e-12);
  EXPECT_NEAR(out->translations()[29].x() - clip.translations()[29].x(), 0.2, 1e-12);
}

// The point of the cubic: no kink at keyframes. The change's second
// difference at a keyframe frame is a spike for slerp, and smooth (the size
// of its neighbours') for the spline.
TEST(KeyframeInterpolationTest, CubicHasNoKinkAtKeyframes) {
  const Clip clip = TwoJointClip(31);
  std::vector<KeyframeDelta> keys;
  const double angles[] = {0.0, 0.3, 0.0, 0.3, 0.0, 0.3, 0.0};
  for (int k = 0; k < 7; ++k) keys.push_back(Delta(clip, k * 5 / 30.0, angles[k], 0.0));
  auto second_difference = [&](const Clip& out, int f) {
    auto angle = [&](int g) {
      return QuaternionAngleRad(clip.local_rotation(g, 1).conjugate() * out.local_rotation(g, 1));
    };
    return std::abs(angle(f + 1) - 2 * angle(f) + angle(f - 1));
  };
  const Result<Clip> slerp = ApplyKeyframeDeltas(clip, keys, DeltaInterpolation::kSlerp);
  const Result<Clip> cubic = ApplyKeyframeDeltas(clip, keys, DeltaInterpolation::kCubic);
  ASSERT_TRUE(slerp.ok() && cubic.ok());
  // At keyframe frame 10 the slerp's rate flips from -0.06 to +0.06 per
  // frame; the spline turns round smoothly (0.3 (3a^2 - 2a^3) either side:
  // a second difference of 0.0624).
  EXPECT_NEAR(second_difference(*slerp, 10), 0.12, 1e-6);
  EXPECT_NEAR(second_difference(*cubic, 10), 0.0624, 1e-4);
}

// Keyframes in 30 Hz time apply to a clip at any rate.
TEST(KeyframeInterpolationTest, KeyframeTimesApplyAt120Hz) {
  const Clip clip = TwoJointClip(121, 120.0);
  const std::vector<KeyframeDelta> keys = {Delta(clip, 0.0, 0.0, 0.0), Delta(clip, 1.0, 0.4, 0.2)};
  const Result<Clip> out = ApplyKeyframeDeltas(clip, keys, DeltaInterpolation::kSlerp);
  ASSERT_TRUE(out.ok());
  const Eigen::Quaterniond quarter(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()));
  EXPECT_QUAT_NEAR(out->local_rotation(30, 1), clip.local_rotation(30, 1) * quarter, 1e-12);
}

TEST(KeyframeInterpolationTest, RefusesBadKeyframes) {
  const Clip clip = TwoJointClip(10);
  EXPECT_FALSE(ApplyKeyframeDeltas(clip, {}).ok());
  std::vector<KeyframeDelta> keys = {Delta(clip, 0.1, 0.1, 0), Delta(clip, 0.1, 0.2, 0)};
  EXPECT_FALSE(ApplyKeyframeDeltas(clip, keys).ok());  // times not increasing
  keys = {Delta(clip, 0.0, 0.1, 0)};
  keys[0].rotation.pop_back();
  EXPECT_FALSE(ApplyKeyframeDeltas(clip, keys).ok());  // size
  keys = {Delta(clip, 0.0, 0.1, 0)};
  keys[0].translation[0].x() = std::nan("");
  EXPECT_FALSE(ApplyKeyframeDeltas(clip, keys).ok());
}

TEST(KeyframeInterpolationTest, DeltaFromPosesRoundTrips) {
  const Clip clip = TwoJointClip(10);
  const KeyframeDelta d = Delta(clip, 0.1, 0.25, -0.4);
  std::vector<Eigen::Quaterniond> edited = {clip.local_rotation(3, 0),
                                            clip.local_rotation(3, 1) * d.rotation[1]};
  std::vector<Eigen::Vector3d> moved = {clip.translations()[3] + d.translation[0]};
  const KeyframeDelta back = DeltaFromPoses(clip, 3, edited, moved, 0.1);
  EXPECT_TRUE(back.rotation[0].coeffs() == Eigen::Quaterniond::Identity().coeffs());
  EXPECT_QUAT_NEAR(back.rotation[1], d.rotation[1], 1e-12);
  EXPECT_NEAR((back.translation[0] - d.translation[0]).norm(), 0.0, 1e-12);
}

// LockFeet on a real walk: lower the whole body by 2 cm (a pelvis edit),
// then every planted frame gets its feet back exactly where they were.
TEST(KeyframeInterpolationTest, LockFeetRestoresPlantedFeet) {
  CIRCUMPLEX_REQUIRE_DATA();
  const Result<Clip> clip =
      LoadBvhClip(testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const Result<HumanoidMap> map = MapHumanoid(clip->skeleton());
  ASSERT_TRUE(map.ok());
  const std::vector<Eigen::Vector3d> world = WorldPositions(*clip);
  const Result<BodyMetrics> body = MeasureBody(*clip, *map, world);
  ASSERT_TRUE(body.ok());
  const Result<FootContacts> contacts =
      DetectFootContacts(world, clip->num_joints(), *map, *body, clip->frame_time_s());
  ASSERT_TRUE(contacts.ok());
  ASSERT_GT(contacts->CountLeft() + contacts->CountRight(), 20);
  const Result<IkRig> rig = IkRig::Create(clip->skeleton(), *map);
  ASSERT_TRUE(rig.ok());

  // Lower the pelvis 2 cm (Y up, cm), through its own translation, which is
  // in its parent's frame.
  const int tj = rig->translation_joint();
  const int slot = clip->skeleton().translation_slot(tj);
  ASSERT_GE(slot, 0);
  std::vector<Eigen::Vector3d> p0(clip->num_joints());
  std::vector<Eigen::Quaterniond> q0(clip->num_joints());
  ComputeFramePose(*clip, 0, Span<Eigen::Vector3d>(p0), Span<Eigen::Quaterniond>(q0));
  const Eigen::Quaterniond parent = clip->skeleton().parent(tj) >= 0
                                        ? q0[clip->skeleton().parent(tj)]
                                        : Eigen::Quaterniond::Identity();
  KeyframeDelta lower = KeyframeDelta::Identity(clip->skeleton(), 0.0);
  lower.translation[slot] = parent.conjugate() * Eigen::Vector3d(0, -2.0, 0);
  Result<Clip> edited = ApplyKeyframeDeltas(*clip, std::vector<KeyframeDelta>{lower});
  ASSERT_TRUE(edited.ok());
  ASSERT_TRUE(LockFeet(*clip, *contacts, *rig, &*edited).ok());

  const std::vector<Eigen::Vector3d> out = WorldPositions(*edited);
  const int n = clip->num_joints();
  const int feet[2] = {(*map)[BodyPart::kLeftFoot], (*map)[BodyPart::kRightFoot]};
  double worst = 0.0, moved_swing = 0.0;
  for (int f = 0; f < clip->num_frames(); ++f) {
    for (int side = 0; side < 2; ++side) {
      const bool planted = (side == 0 ? contacts->left[f] : contacts->right[f]) != 0;
      const double d = (out[f * n + feet[side]] - world[f * n + feet[side]]).norm();
      if (planted)
        worst = std::max(worst, d);
      else
        moved_swing = std::max(moved_swing, d);
    }
  }
  EXPECT_LT(worst, 1e-6);              // cm: planted feet exactly back
  EXPECT_NEAR(moved_swing, 2.0, 0.1);  // swinging feet just follow the body

  // An edit in place, its feet held from pins measured before the input was
  // overwritten, is the same clip to the bit (what a later stylize pass
  // does with its input, the previous pass's output, to hold one clip
  // instead of two).
  Result<FootPins> pins = MeasureFootPins(*clip, *rig);
  ASSERT_TRUE(pins.ok()) << pins.status().ToString();
  Clip in_place = clip->Copy();
  ASSERT_TRUE(ApplyKeyframeDeltasInPlace(std::vector<KeyframeDelta>{lower},
                                         DeltaInterpolation::kCubic, &in_place)
                  .ok());
  ASSERT_TRUE(LockFeet(*pins, *contacts, *rig, &in_place).ok());
  EXPECT_TRUE(in_place.local_rotations() == edited->local_rotations());
  EXPECT_TRUE(in_place.translations() == edited->translations());
  // Pins of another length are refused, as a clip of another length is.
  FootPins short_pins = *pins;
  short_pins.num_frames -= 1;
  EXPECT_FALSE(LockFeet(short_pins, *contacts, *rig, &in_place).ok());
  EXPECT_FALSE(
      ApplyKeyframeDeltasInPlace(Span<const KeyframeDelta>(), DeltaInterpolation::kCubic, &in_place)
          .ok());
  EXPECT_FALSE(
      ApplyKeyframeDeltasInPlace(CompactKeyframeDeltas(), DeltaInterpolation::kCubic, &in_place)
          .ok());
}

// Changes held compactly (compact_deltas.h) are read a few keyframes at a
// time: the same frames as from the whole vector, bit for bit, whatever
// the interpolation, over more keyframes than are kept expanded at once.
TEST(KeyframeInterpolationTest, CompactChangesGiveTheSameFrames) {
  const Clip clip = TwoJointClip(200);
  std::vector<KeyframeDelta> keys;
  for (int k = 0; k < 40; ++k) {
    // Every third keyframe an identity, others turning the child or moving
    // the root, as the IK leaves them.
    keys.push_back(k % 3 == 0 ? KeyframeDelta::Identity(clip.skeleton(), k * 5 / 30.0)
                              : Delta(clip, k * 5 / 30.0, 0.01 * (k % 7), k % 2 ? 0.02 * k : 0.0));
  }
  const Result<CompactKeyframeDeltas> compact =
      CompactKeyframeDeltas::From(Span<const KeyframeDelta>(keys));
  ASSERT_TRUE(compact.ok());
  for (DeltaInterpolation mode : {DeltaInterpolation::kSlerp, DeltaInterpolation::kCubic}) {
    Clip from_vector = clip.Copy();
    Clip from_compact = clip.Copy();
    ASSERT_TRUE(ApplyKeyframeDeltasInPlace(keys, mode, &from_vector).ok());
    ASSERT_TRUE(ApplyKeyframeDeltasInPlace(*compact, mode, &from_compact).ok());
    EXPECT_EQ(
        0, std::memcmp(from_vector.local_rotations().data(), from_compact.local_rotations().data(),
                       from_vector.local_rotations().size() * sizeof(Eigen::Quaterniond)));
    EXPECT_EQ(0, std::memcmp(from_vector.translations().data(), from_compact.translations().data(),
                             from_vector.translations().size() * sizeof(Eigen::Vector3d)));
    EXPECT_NE(from_compact.local_rotation(100, 1).coeffs(), clip.local_rotation(100, 1).coeffs());
  }
  // Refused as the vector is: times that do not increase.
  std::swap(keys[10].time_s, keys[11].time_s);
  const Result<CompactKeyframeDeltas> unordered =
      CompactKeyframeDeltas::From(Span<const KeyframeDelta>(keys));
  ASSERT_TRUE(unordered.ok());
  Clip refused = clip.Copy();
  EXPECT_FALSE(ApplyKeyframeDeltasInPlace(*unordered, DeltaInterpolation::kSlerp, &refused).ok());
}

}  // namespace
}  // namespace circumplex
