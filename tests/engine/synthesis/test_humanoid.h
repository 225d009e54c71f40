// A small humanoid built in code, for the synthesis tests (and the
// hand-made map of the Bandai-Namco skeleton, tests/support/bandai_map.h).
//
// The constructed body is Y up, in centimetres, with identity rest rotations
// (a T-pose): pelvis at 100 cm, spine/chest/neck/head above it, clavicle ->
// shoulder -> elbow -> hand -> finger arms along +-X, hip -> knee -> ankle ->
// toe legs down -Y with the toe 12 cm forward (+Z). StandingPose() drops the
// arms, bends elbows and knees a little (so no chain starts straight, where
// the IK's Jacobian is singular), like a relaxed standing frame.
#ifndef CIRCUMPLEX_TESTS_ENGINE_SYNTHESIS_TEST_HUMANOID_H_
#define CIRCUMPLEX_TESTS_ENGINE_SYNTHESIS_TEST_HUMANOID_H_

#include <cmath>
#include <string>
#include <vector>

#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"
#include "tests/support/bandai_map.h"

namespace circumplex::testing {

enum TestJoint : int {
  kHips = 0,
  kSpine,
  kChest,
  kNeck,
  kHead,
  kLCollar,
  kLShoulder,
  kLElbow,
  kLHand,
  kLFinger,
  kRCollar,
  kRShoulder,
  kRElbow,
  kRHand,
  kRFinger,
  kLHip,
  kLKnee,
  kLFoot,
  kLToe,
  kRHip,
  kRKnee,
  kRFoot,
  kRToe,
  kNumTestJoints,
};

inline Skeleton TestHumanoidSkeleton() {
  using C = ChannelType;
  const std::vector<ChannelType> rot = {C::kZrotation, C::kXrotation, C::kYrotation};
  const std::vector<ChannelType> root = {C::kXposition, C::kYposition, C::kZposition,
                                         C::kZrotation, C::kXrotation, C::kYrotation};
  struct J {
    const char* name;
    int parent;
    Eigen::Vector3d offset;
  };
  const J joints[kNumTestJoints] = {
      {"Hips", -1, {0, 100, 0}},
      {"Spine", kHips, {0, 10, 0}},
      {"Chest", kSpine, {0, 15, 0}},
      {"Neck", kChest, {0, 20, 0}},
      {"Head", kNeck, {0, 10, 0}},
      {"LeftCollar", kChest, {3, 17, 0}},
      {"LeftShoulder", kLCollar, {13, 0, 0}},
      {"LeftElbow", kLShoulder, {28, 0, 0}},
      {"LeftHand", kLElbow, {25, 0, 0}},
      {"LeftFinger", kLHand, {8, 0, 0}},
      {"RightCollar", kChest, {-3, 17, 0}},
      {"RightShoulder", kRCollar, {-13, 0, 0}},
      {"RightElbow", kRShoulder, {-28, 0, 0}},
      {"RightHand", kRElbow, {-25, 0, 0}},
      {"RightFinger", kRHand, {-8, 0, 0}},
      {"LeftHip", kHips, {9, -5, 0}},
      {"LeftKnee", kLHip, {0, -42, 0}},
      {"LeftFoot", kLKnee, {0, -42, 0}},
      {"LeftToe", kLFoot, {0, -8, 12}},
      {"RightHip", kHips, {-9, -5, 0}},
      {"RightKnee", kRHip, {0, -42, 0}},
      {"RightFoot", kRKnee, {0, -42, 0}},
      {"RightToe", kRFoot, {0, -8, 12}},
  };
  std::vector<JointDesc> desc;
  for (const J& j : joints) {
    desc.push_back({j.name, j.parent, j.offset, j.parent < 0 ? root : rot, std::nullopt});
  }
  return std::move(Skeleton::Create(std::move(desc))).value();
}

inline HumanoidMap TestHumanoidMap() {
  HumanoidMap m;
  auto set = [&](BodyPart p, int j) { m.joint[static_cast<int>(p)] = j; };
  set(BodyPart::kPelvis, kHips);
  set(BodyPart::kChest, kChest);
  set(BodyPart::kNeck, kNeck);
  set(BodyPart::kHead, kHead);
  set(BodyPart::kLeftShoulder, kLShoulder);
  set(BodyPart::kLeftElbow, kLElbow);
  set(BodyPart::kLeftHand, kLHand);
  set(BodyPart::kRightShoulder, kRShoulder);
  set(BodyPart::kRightElbow, kRElbow);
  set(BodyPart::kRightHand, kRHand);
  set(BodyPart::kLeftHip, kLHip);
  set(BodyPart::kLeftKnee, kLKnee);
  set(BodyPart::kLeftFoot, kLFoot);
  set(BodyPart::kLeftToe, kLToe);
  set(BodyPart::kRightHip, kRHip);
  set(BodyPart::kRightKnee, kRKnee);
  set(BodyPart::kRightFoot, kRFoot);
  set(BodyPart::kRightToe, kRToe);
  return m;
}

inline Eigen::Quaterniond AxisAngleDeg(double deg, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()));
}

// Local rotations of a relaxed standing frame (see the header comment).
inline std::vector<Eigen::Quaterniond> StandingPose() {
  std::vector<Eigen::Quaterniond> q(kNumTestJoints, Eigen::Quaterniond::Identity());
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  q[kSpine] = AxisAngleDeg(4, x);
  q[kNeck] = AxisAngleDeg(-6, x);
  q[kLShoulder] = AxisAngleDeg(-70, z);  // arm down from +X
  q[kLElbow] = AxisAngleDeg(-25, y);     // forearm forward (+Z)
  q[kRShoulder] = AxisAngleDeg(70, z);
  q[kRElbow] = AxisAngleDeg(25, y);
  q[kLHip] = AxisAngleDeg(-12, x);  // thigh forward
  q[kLKnee] = AxisAngleDeg(22, x);  // shin back
  q[kLFoot] = AxisAngleDeg(-10, x);
  q[kRHip] = AxisAngleDeg(-12, x);
  q[kRKnee] = AxisAngleDeg(22, x);
  q[kRFoot] = AxisAngleDeg(-10, x);
  return q;
}

// A clip of `frames` copies of StandingPose, the pelvis at 97 cm.
inline Clip StandingClip(int frames = 1) {
  std::vector<Eigen::Quaterniond> rotations;
  std::vector<Eigen::Vector3d> translations;
  for (int f = 0; f < frames; ++f) {
    const std::vector<Eigen::Quaterniond> pose = StandingPose();
    rotations.insert(rotations.end(), pose.begin(), pose.end());
    translations.push_back(Eigen::Vector3d(0, 97, 0));
  }
  return std::move(Clip::Create(TestHumanoidSkeleton(), 1.0 / 30, frames, rotations, translations))
      .value();
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_ENGINE_SYNTHESIS_TEST_HUMANOID_H_
