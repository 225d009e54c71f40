#include "engine/motion/forward_kinematics.h"

#include <cassert>

namespace circumplex {
namespace {

// One pose of FK into caller buffers: the frame's local rotations
// (num_joints) and translations (num_translated_joints, slot order).
// Inlined into the public entry points so the whole-clip loop has no
// per-frame call or allocation.
inline void PoseFk(const Skeleton& skeleton, const Eigen::Quaterniond* local,
                   const Eigen::Vector3d* translations, Eigen::Vector3d* positions,
                   Eigen::Quaterniond* rotations) {
  const int joints = skeleton.num_joints();
  // Clip::local_translation's rule: the frame's translation where the
  // joint has position channels, else its offset.
  const auto translation = [&](int j) -> const Eigen::Vector3d& {
    const int slot = skeleton.translation_slot(j);
    return slot < 0 ? skeleton.offset(j) : translations[slot];
  };
  positions[0] = translation(0);
  rotations[0] = local[0];
  for (int j = 1; j < joints; ++j) {
    const int p = skeleton.parent(j);  // p < j: already computed
    positions[j] = positions[p] + rotations[p] * translation(j);
    rotations[j] = rotations[p] * local[j];
  }
}

inline void FramePose(const Clip& clip, int frame, Eigen::Vector3d* positions,
                      Eigen::Quaterniond* rotations) {
  const Skeleton& skeleton = clip.skeleton();
  PoseFk(skeleton, &clip.local_rotation(frame, 0),
         clip.translations().data() + static_cast<size_t>(frame) * skeleton.num_translated_joints(),
         positions, rotations);
}

}  // namespace

void ComputeFramePose(const Clip& clip, int frame, Span<Eigen::Vector3d> world_positions,
                      Span<Eigen::Quaterniond> world_rotations) {
  const size_t joints = static_cast<size_t>(clip.num_joints());
  assert(world_positions.size() >= joints);
  if (world_rotations.size() >= joints) {
    FramePose(clip, frame, world_positions.data(), world_rotations.data());
    return;
  }
  std::vector<Eigen::Quaterniond> scratch(joints);
  FramePose(clip, frame, world_positions.data(), scratch.data());
}

void ComputePose(const Skeleton& skeleton, const Eigen::Quaterniond* local_rotations,
                 const Eigen::Vector3d* translations, Span<Eigen::Vector3d> world_positions,
                 Span<Eigen::Quaterniond> world_rotations) {
  const size_t joints = static_cast<size_t>(skeleton.num_joints());
  assert(world_positions.size() >= joints && world_rotations.size() >= joints);
  (void)joints;
  PoseFk(skeleton, local_rotations, translations, world_positions.data(), world_rotations.data());
}

void ComputeWorldPositions(const Clip& clip, Span<Eigen::Vector3d> out) {
  const size_t joints = static_cast<size_t>(clip.num_joints());
  assert(out.size() >= joints * static_cast<size_t>(clip.num_frames()));
  std::vector<Eigen::Quaterniond> rotations(joints);
  for (int f = 0; f < clip.num_frames(); ++f) {
    FramePose(clip, f, out.data() + static_cast<size_t>(f) * joints, rotations.data());
  }
}

std::vector<Eigen::Vector3d> WorldPositions(const Clip& clip) {
  std::vector<Eigen::Vector3d> out(static_cast<size_t>(clip.num_frames()) * clip.num_joints());
  ComputeWorldPositions(clip, out);
  return out;
}

}  // namespace circumplex
