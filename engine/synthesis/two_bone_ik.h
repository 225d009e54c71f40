// Analytic two-bone IK: places an arm's hand or a leg's ankle exactly on a
// goal by turning the shoulder (hip) and the elbow (knee).
//
// The full-body IK (ik.h) solves the torso with Ceres and then each limb in
// closed form, as FinalIK's biped solver does: a limb chain in Ceres starts
// out nearly straight in most mocap frames (a stance leg, a hanging arm),
// where the Jacobian loses rank and Levenberg-Marquardt crawls, while the
// closed form is exact, instant and keeps pins exact.
//
// Method, with H, K, A the root (shoulder/hip), middle (elbow/knee) and end
// (wrist/ankle) world positions, a = |K - H|, b = |A - K| and G the goal:
//  1. the distance to reach is d = clamp(|G - H|, min, max);
//  2. bend: the interior angle at K goes from acos((a^2 + b^2 - |A - H|^2)
//     / 2ab) to acos((a^2 + b^2 - d^2) / 2ab), turning the middle joint
//     about the normal of the plane (H, K, A), so the limb keeps bending in
//     the plane it bent in (the input's "pole");
//  3. swing: the root joint turns by the smallest rotation taking the new
//     A - H onto G - H;
//  4. the end joint keeps its local rotation (a hand follows its forearm), or
//     takes a given world rotation (a planted foot keeps its orientation),
//     turned by the smallest rotation that also brings the tip (toe) to its
//     goal.
// Joints between root and middle or middle and end (twist bones) keep their
// local rotations. When nothing needs to change (G = A), every rotation is
// returned bit-for-bit.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_TWO_BONE_IK_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_TWO_BONE_IK_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "engine/common/span.h"
#include "engine/motion/skeleton.h"

namespace circumplex {

struct LimbJoints {
  int root = -1;    // shoulder / hip (the ball joint)
  int middle = -1;  // elbow / knee, a descendant of root
  int end = -1;     // wrist / ankle, a descendant of middle
  int tip = -1;     // toe, a descendant of end, or -1
};

struct LimbGoal {
  Eigen::Vector3d end = Eigen::Vector3d::Zero();  // world, file units
  std::optional<Eigen::Vector3d> tip;             // world; needs tip >= 0
  // When set, the end joint's world rotation (before the tip alignment).
  std::optional<Eigen::Quaterniond> end_world_rotation;
  // Reach range of |goal - root| (file units), 0 < min <= max <= a + b.
  double min_reach_units = 0.0;
  double max_reach_units = 0.0;
};

// The limb's segment lengths a = |middle - root| and b = |end - middle| in a
// pose (world positions of one frame).
double UpperSegmentLength(Span<const Eigen::Vector3d> world_positions, const LimbJoints& limb);
double LowerSegmentLength(Span<const Eigen::Vector3d> world_positions, const LimbJoints& limb);

// Rewrites local_rotations[root], [middle] and [end] of one frame so the end
// joint reaches goal.end (as closely as the reach range allows).
// world_positions / world_rotations: forward kinematics of local_rotations
// for that frame (not updated). The skeleton and limb are trusted (checked
// by the caller's rig).
void SolveTwoBoneIk(const Skeleton& skeleton, const LimbJoints& limb, const LimbGoal& goal,
                    Span<const Eigen::Vector3d> world_positions,
                    Span<const Eigen::Quaterniond> world_rotations,
                    Span<Eigen::Quaterniond> local_rotations);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_TWO_BONE_IK_H_
