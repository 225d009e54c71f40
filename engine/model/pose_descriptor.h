// A skeleton-independent pose for clustering (paper section 3.5).
//
// The paper compares poses by root height and local joint quaternions, which
// only works when every clip shares one skeleton. Ours do not: Bandai-Namco
// bones point along +X at rest, CMU's along their segments, and rest poses
// differ, so equal local quaternions do not mean equal poses. Instead a pose
// is built from world joint positions of the humanoid map:
//
// - height: pelvis height above the floor, in body heights (unit-free);
// - for each of kNumPoseBones canonical bones, the unit quaternion that
//   rotates the bone's T-pose direction onto its current direction, both in
//   the pelvis heading frame. That frame removes the root's planar position
//   and facing, as the paper does: its up axis is the body's up axis, "left"
//   is the right-hip-to-left-hip vector projected on the floor plane, and
//   forward = left x up. Coordinates are (x forward, y left, z up),
//   right-handed.
//
// The quaternion is the minimal (swing) rotation between the two directions:
// positions carry no twist about the bone, so the descriptor has none either.
// It is still a rotation, so Lee et al.'s distance (pose_clusters.h) applies.
#ifndef CIRCUMPLEX_ENGINE_MODEL_POSE_DESCRIPTOR_H_
#define CIRCUMPLEX_ENGINE_MODEL_POSE_DESCRIPTOR_H_

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/common/span.h"
#include "engine/common/status.h"
#include "engine/motion/humanoid.h"

namespace circumplex {

enum class PoseBone : int {
  kSpine = 0,      // pelvis -> chest, T-pose +up
  kNeck,           // chest -> head, +up
  kShoulderLine,   // right shoulder -> left shoulder, +left (torso twist)
  kLeftUpperArm,   // left shoulder -> left elbow, +left
  kLeftForearm,    // left elbow -> left hand, +left
  kRightUpperArm,  // right shoulder -> right elbow, -left
  kRightForearm,   // right elbow -> right hand, -left
  kLeftThigh,      // left hip -> left knee, -up
  kLeftShin,       // left knee -> left foot, -up
  kRightThigh,     // right hip -> right knee, -up
  kRightShin,      // right knee -> right foot, -up
};
constexpr int kNumPoseBones = 11;

struct PoseBoneInfo {
  const char* name;  // "left_upper_arm"
  BodyPart from;
  BodyPart to;
  Eigen::Vector3d tpose_dir;  // unit, heading frame (forward, left, up)
};
const PoseBoneInfo& GetPoseBoneInfo(PoseBone bone);

struct PoseDescriptor {
  double height = 0.0;  // pelvis above the floor, body heights
  // bones[b]: heading-frame rotation taking PoseBone b's T-pose direction to
  // its current direction. Unit quaternions.
  std::array<Eigen::Quaterniond, kNumPoseBones> bones;

  PoseDescriptor() { bones.fill(Eigen::Quaterniond::Identity()); }
};

// The descriptor of one frame. `world_positions` holds that frame's world
// position of every joint (file units), e.g. ComputeFramePose output. Fails
// when a required body part's joint index lies outside the span, when
// `body` is unusable (height <= 0, bad up axis) or a position is not finite.
// Degenerate geometry does not fail: a zero-length bone gives the identity,
// and when the hips are vertically aligned the shoulders (then a fixed world
// axis) give the heading.
Result<PoseDescriptor> ComputePoseDescriptor(Span<const Eigen::Vector3d> world_positions,
                                             const HumanoidMap& map, const BodyMetrics& body);

// Descriptors of frames 0, stride, 2*stride, ... of a frame-major position
// buffer (ComputeWorldPositions output: num_frames * num_joints entries).
Result<std::vector<PoseDescriptor>> ComputePoseDescriptors(
    Span<const Eigen::Vector3d> world_positions, int num_joints, const HumanoidMap& map,
    const BodyMetrics& body, int frame_stride = 1);

// Sizes right, everything finite, quaternions of unit norm (tolerance 1e-6).
Status ValidatePoseDescriptor(const PoseDescriptor& pose);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_POSE_DESCRIPTOR_H_
