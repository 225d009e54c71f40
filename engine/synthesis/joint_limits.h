// Joint limits: how far each joint's local rotation may go, learned from data.
//
// A limit is a box on the joint's rotation vector r = Log(q_local), the axis
// times the angle in radians (the full angle, not the half angle of
// QuaternionLog), expressed in the joint's parent frame relative to the rest
// pose, which in BVH is the identity rotation. A box on r is crude next to a
// swing/twist cone, but it is what a soft IK penalty needs: it is zero inside,
// grows linearly outside, has a simple derivative, and learning it is a
// min/max over frames. Each component is independent, so the box bounds the
// twist about the bone and the two swing components separately whenever the
// bone lies along a frame axis (Bandai-Namco's +X, CMU's mostly +-Y).
//
// Boxes are only meaningful away from |r| = pi, where the rotation vector
// wraps round; a joint seen rotating that far (a root carrying the heading)
// is left unlimited. The IK (ik.h) never makes a joint worse than its input:
// it widens each box to contain the input rotation before penalising, so a
// pose that already exceeds a learned limit is not pulled back by an edit that
// does not touch it.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_JOINT_LIMITS_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_JOINT_LIMITS_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "engine/common/span.h"
#include "engine/common/status.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"
#include "engine/motion/skeleton.h"

namespace circumplex {

struct JointLimit {
  bool enabled = false;  // false: the joint may rotate freely
  // Box on the rotation vector of the local rotation, radians, lower <= upper
  // componentwise, each within [-pi, pi].
  Eigen::Vector3d lower_rad = Eigen::Vector3d::Constant(-M_PI);
  Eigen::Vector3d upper_rad = Eigen::Vector3d::Constant(M_PI);
};

struct JointLimits {
  // One per skeleton joint, or empty for "no limits at all".
  std::vector<JointLimit> joints;

  // OK when empty or sized for `skeleton` with finite, ordered boxes.
  Status ValidateFor(const Skeleton& skeleton) const;
};

struct LearnJointLimitsOptions {
  // Added on both sides of the range seen in the data, radians (0.1 rad is
  // ~6 deg): clips never show the whole range a performer can reach.
  double margin_rad = 0.1;
  // A joint whose rotation angle ever exceeds this is left unlimited, since
  // its rotation vector wraps near pi and a box would be meaningless.
  double max_angle_rad = 0.9 * M_PI;
  // Learn from every frame_stride-th frame (1 = all); consecutive frames
  // add little to a min/max.
  int frame_stride = 1;

  Status Validate() const;
};

// Rotation vector (axis * angle, radians, angle in [0, pi]) of a unit
// quaternion, taking the shorter of q and -q.
Eigen::Vector3d RotationVector(const Eigen::Quaterniond& q);

// How far a rotation lies outside a limit: the Euclidean norm of the
// per-component excess of its rotation vector, radians (0 inside or when the
// limit is disabled).
double LimitExcessRad(const JointLimit& limit, const Eigen::Quaterniond& local_rotation);

// Loose limits from the joint's role, for when no clips are available:
// elbows and knees within 2.8 rad (160 deg) per component, spine and neck
// joints within 1.2 rad (69 deg), clavicles within 0.8 rad (46 deg); ball
// joints (shoulders, hips), the pelvis, hands, feet and unmapped joints are
// unlimited. Spine and clavicle joints are those strictly between the pelvis
// and the head, and between the chest branch and a shoulder.
JointLimits DefaultJointLimits(const Skeleton& skeleton, const HumanoidMap& map);

// Per-joint ranges of the rotation vector over every frame of `clips`, widened
// by options.margin_rad. The clips must share one skeleton (same joint names
// and parents); a joint that turns past options.max_angle_rad takes the
// `fallback` limit (pass DefaultJointLimits, or an empty JointLimits to leave
// it unlimited).
Result<JointLimits> LearnJointLimits(Span<const Clip* const> clips, const JointLimits& fallback,
                                     const LearnJointLimitsOptions& options = {});

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_JOINT_LIMITS_H_
