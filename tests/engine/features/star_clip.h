// Star-shaped test clips for the feature tests: a root "pelvis" joint with
// every other body part directly under it, all with 6 channels, so each
// part's world position is root position + root rotation * its translation,
// and a test can write the world positions it wants frame by frame.
#ifndef CIRCUMPLEX_TESTS_ENGINE_FEATURES_STAR_CLIP_H_
#define CIRCUMPLEX_TESTS_ENGINE_FEATURES_STAR_CLIP_H_

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"

namespace circumplex::testing {

// World positions (file units) of the 18 body parts, indexed by BodyPart.
using StarPose = std::array<Eigen::Vector3d, kNumBodyParts>;

inline Eigen::Vector3d& At(StarPose& pose, BodyPart part) { return pose[static_cast<int>(part)]; }

// A 2 m tall figure (metres, Y up, floor at 0) standing with its arms down,
// facing +Z, its left side towards +X.
inline StarPose StandingPose() {
  using P = BodyPart;
  StarPose p;
  At(p, P::kPelvis) = {0.0, 1.0, 0.0};
  At(p, P::kChest) = {0.0, 1.3, 0.0};
  At(p, P::kNeck) = {0.0, 1.5, 0.0};
  At(p, P::kHead) = {0.0, 1.7, 0.0};
  At(p, P::kLeftShoulder) = {0.2, 1.5, 0.0};
  At(p, P::kLeftElbow) = {0.2, 1.2, 0.0};
  At(p, P::kLeftHand) = {0.2, 0.95, 0.0};
  At(p, P::kRightShoulder) = {-0.2, 1.5, 0.0};
  At(p, P::kRightElbow) = {-0.2, 1.2, 0.0};
  At(p, P::kRightHand) = {-0.2, 0.95, 0.0};
  At(p, P::kLeftHip) = {0.1, 0.95, 0.0};
  At(p, P::kLeftKnee) = {0.1, 0.5, 0.0};
  At(p, P::kLeftFoot) = {0.1, 0.08, 0.0};
  At(p, P::kLeftToe) = {0.1, 0.0, 0.15};
  At(p, P::kRightHip) = {-0.1, 0.95, 0.0};
  At(p, P::kRightKnee) = {-0.1, 0.5, 0.0};
  At(p, P::kRightFoot) = {-0.1, 0.08, 0.0};
  At(p, P::kRightToe) = {-0.1, 0.0, 0.15};
  return p;
}

// Body metrics of StandingPose's figure: 2 m, Y up, floor at 0.
inline BodyMetrics StarBody(double height_units = 2.0) {
  BodyMetrics body;
  body.up_axis = 1;
  body.up_sign = 1.0;
  body.metres_per_unit = 1.0;
  body.unit_name = "m";
  body.height_units = height_units;
  body.height_m = height_units;
  body.floor_height_units = 0.0;
  return body;
}

// Joint j plays body part j.
inline HumanoidMap StarMap() {
  HumanoidMap map;
  for (int p = 0; p < kNumBodyParts; ++p) map.joint[p] = p;
  return map;
}

// The clip whose frame f puts every part at world_from_file * poses[f]:
// the root carries the rigid transform, the children the pose relative to
// the pelvis.
inline Clip MakeStarClip(const std::vector<StarPose>& poses, double frame_time_s = 1.0 / 30.0,
                         const Eigen::Isometry3d& world_from_file = Eigen::Isometry3d::Identity()) {
  using C = ChannelType;
  const std::vector<ChannelType> six = {C::kXposition, C::kYposition, C::kZposition,
                                        C::kZrotation, C::kXrotation, C::kYrotation};
  std::vector<JointDesc> joints(kNumBodyParts);
  for (int p = 0; p < kNumBodyParts; ++p) {
    joints[p].name = std::string("part_") + BodyPartName(static_cast<BodyPart>(p));
    joints[p].parent = p == 0 ? -1 : 0;
    joints[p].channels = six;
  }
  Skeleton skeleton = std::move(Skeleton::Create(std::move(joints))).value();
  const Eigen::Quaterniond root_rotation(world_from_file.linear());
  const int frames = static_cast<int>(poses.size());
  std::vector<Eigen::Quaterniond> rotations(static_cast<size_t>(frames) * kNumBodyParts,
                                            Eigen::Quaterniond::Identity());
  std::vector<Eigen::Vector3d> translations(static_cast<size_t>(frames) * kNumBodyParts);
  for (int f = 0; f < frames; ++f) {
    const Eigen::Vector3d& pelvis = poses[f][0];
    rotations[static_cast<size_t>(f) * kNumBodyParts] = root_rotation;
    translations[static_cast<size_t>(f) * kNumBodyParts] = world_from_file * pelvis;
    for (int p = 1; p < kNumBodyParts; ++p) {
      translations[static_cast<size_t>(f) * kNumBodyParts + p] = poses[f][p] - pelvis;
    }
  }
  return std::move(Clip::Create(std::move(skeleton), frame_time_s, frames, std::move(rotations),
                                std::move(translations)))
      .value();
}

// `frames` copies of a pose, each moved by velocity_units_per_s * t.
inline std::vector<StarPose> Translating(const StarPose& pose, int frames,
                                         const Eigen::Vector3d& velocity_units_per_s,
                                         double frame_time_s = 1.0 / 30.0) {
  std::vector<StarPose> out(frames, pose);
  for (int f = 0; f < frames; ++f) {
    for (auto& p : out[f]) p += velocity_units_per_s * (f * frame_time_s);
  }
  return out;
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_ENGINE_FEATURES_STAR_CLIP_H_
