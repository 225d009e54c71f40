// Forward kinematics: local rotations and translations to world space.
//
// World frame = the file's frame (lengths in file units, the file's up
// axis). world_from_joint(j) = world_from_joint(parent) * [t_j, R_j], so
// position_j = position_parent + rotation_parent * t_j and
// rotation_j = rotation_parent * R_j. Because joints are stored parent-first,
// one forward pass per frame suffices. Outputs go to caller-owned buffers.
#ifndef CIRCUMPLEX_ENGINE_MOTION_FORWARD_KINEMATICS_H_
#define CIRCUMPLEX_ENGINE_MOTION_FORWARD_KINEMATICS_H_

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/common/span.h"
#include "engine/motion/clip.h"

namespace circumplex {

// World position and rotation of every joint at one frame. Both outputs must
// hold clip.num_joints() elements; world_rotations may be empty to skip it
// (rotations are still computed internally into a small scratch).
void ComputeFramePose(const Clip& clip, int frame, Span<Eigen::Vector3d> world_positions,
                      Span<Eigen::Quaterniond> world_rotations);

// The same for a pose given as its local rotations (num_joints) and
// translations (num_translated_joints, Skeleton::translation_slot order),
// such as a sampled frame (SampleClipAt); both outputs must hold
// skeleton.num_joints() elements.
void ComputePose(const Skeleton& skeleton, const Eigen::Quaterniond* local_rotations,
                 const Eigen::Vector3d* translations, Span<Eigen::Vector3d> world_positions,
                 Span<Eigen::Quaterniond> world_rotations);

// World positions of every joint at every frame, frame-major:
// out[frame * num_joints + joint]. `out` must hold num_frames * num_joints.
void ComputeWorldPositions(const Clip& clip, Span<Eigen::Vector3d> out);

// Convenience: allocates and returns the buffer of ComputeWorldPositions.
std::vector<Eigen::Vector3d> WorldPositions(const Clip& clip);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MOTION_FORWARD_KINEMATICS_H_
