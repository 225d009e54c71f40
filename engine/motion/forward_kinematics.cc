#include "engine/motion/forward_kinematics.h"

#include <cassert>

namespace circumplex {
namespace {

// One frame of FK into caller buffers. Inlined into both public entry points
// so the whole-clip loop has no per-frame call or allocation.
inline void FramePose(const Clip& clip, int frame, Eigen::Vector3d* positions,
                      Eigen::Quaterniond* rotations) {
  const Skeleton& skeleton = clip.skeleton();
  const int joints = skeleton.num_joints();
  const Eigen::Quaterniond* local = &clip.local_rotation(frame, 0);
  positions[0] = clip.local_translation(frame, 0);
  rotations[0] = local[0];
  for (int j = 1; j < joints; ++j) {
    const int p = skeleton.parent(j);  // p < j: already computed
    positions[j] = positions[p] + rotations[p] * clip.local_translation(frame, j);
    rotations[j] = rotations[p] * local[j];
  }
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
