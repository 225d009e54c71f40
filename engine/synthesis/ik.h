// Full-body IK for one frame: joint rotations that bring the pelvis, head and
// hands to new world positions while the feet stay where they were.
//
// The stylizer's rules move control joints of a keyframe; this module turns
// those positions back into a pose (ALGORITHM.md section 7, step 5). Only
// rotations change, plus one translation (the body's), so bone lengths are
// exact by construction. It works in two stages, as FinalIK's biped solver
// does:
//
// 1. Torso, with Ceres. Unknowns: a world translation offset of the body and
//    a rotation correction q_j = q_input_j * Exp(delta_j) for the pelvis and
//    each joint between it and the head, the shoulders and the hips (spine,
//    neck, clavicles). delta = 0 is the input pose, so "stay near the input"
//    is a plain squared norm and no manifold is needed. With L the body scale
//    (bone lengths from a foot to the head, file units):
//
//      min  sum_{pelvis, head} w_target |p_e - goal_e|^2 / L^2
//         + sum_{limbs with a goal} w_limb dist(|p_root - goal|, reach)^2 / L^2
//         + sum_j w_rot k_j |delta_j|^2 + w_trans |offset|^2 / L^2
//         + sum_j w_limit dist(Log(q_j), box_j)^2
//
//    where a limb's reach term is zero while its goal lies within reach of
//    its shoulder (hip), so a reachable hand goal leaves the torso alone and
//    an unreachable one makes the body lean towards it. w_limb is w_target
//    for the arms and w_pin for the legs, so pinned feet win over goals.
// 2. Limbs, in closed form (two_bone_ik.h): each arm or leg with a goal
//    turns its shoulder (hip) and elbow (knee) to put the hand (ankle)
//    exactly on it, bending in the plane it already bent in; a pinned foot
//    keeps its input world orientation, turned to put the toe on its pin.
//    Limbs without goals keep their local rotations and follow the torso.
//
// Why not everything in Ceres: arms and stance legs are nearly straight in
// most mocap frames, where the chain Jacobian loses rank; Levenberg-Marquardt
// then needs tens of iterations where the closed form is exact. The torso
// problem is small (~18 unknowns) and well conditioned.
//
// The translation offset goes to the pelvis when it has position channels
// (Bandai-Namco, CMU), else to its nearest ancestor that has them. It is
// regularised rather than pinned: a pelvis goal or the feet determine it
// when present, and otherwise the regulariser fixes the gauge (a hand goal
// alone would otherwise be met by sliding the whole body).
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_IK_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_IK_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "engine/common/span.h"
#include "engine/common/status.h"
#include "engine/common/stop_token.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"
#include "engine/synthesis/joint_limits.h"
#include "engine/synthesis/joint_roles.h"
#include "engine/synthesis/two_bone_ik.h"

namespace circumplex {

// The joints the IK can place: goals (pelvis, head, hands) and pins (feet
// and toes, held where they were while in contact). A hand, foot or toe is
// placed exactly whenever its limb can reach it.
enum class IkEffector : int {
  kPelvis = 0,
  kHead,
  kLeftHand,
  kRightHand,
  kLeftFoot,
  kLeftToe,
  kRightFoot,
  kRightToe,
};
constexpr int kNumIkEffectors = 8;
inline bool IsPin(IkEffector e) {
  return static_cast<int>(e) >= static_cast<int>(IkEffector::kLeftFoot);
}
const char* IkEffectorName(IkEffector e);

// World positions (the file's frame and units) for one frame; unset entries
// are free.
struct IkTargets {
  std::array<std::optional<Eigen::Vector3d>, kNumIkEffectors> position;

  std::optional<Eigen::Vector3d>& operator[](IkEffector e) { return position[static_cast<int>(e)]; }
  const std::optional<Eigen::Vector3d>& operator[](IkEffector e) const {
    return position[static_cast<int>(e)];
  }
};

// Stiffness multipliers k_j of the torso's rotation regulariser, by joint
// role. The spine resists more than the neck so a head goal bends it over
// several joints; clavicles resist most, shrugging only when an arm must
// reach further.
struct IkStiffness {
  double pelvis = 2.0;
  double spine = 2.0;     // pelvis < joint <= chest
  double neck = 1.0;      // chest < joint < head
  double clavicle = 4.0;  // torso < joint < shoulder
};

struct IkOptions {
  // Weights; positions are measured in body scales L, rotations in radians.
  // Missing a goal by 0.1% of L costs as much as turning a k = 1 joint by
  // 0.3 rad, so torso goals are met to a fraction of a millimetre; pins
  // (the legs' reach) are 100 times stiffer still, so feet in contact hold
  // even while a goal is out of reach.
  double target_weight = 1e5;
  double pin_weight = 1e7;
  double rotation_weight = 1.0;  // per rad^2, times IkStiffness
  // Moving the whole body by 10% of L costs as much as turning a joint by
  // 1 rad, so goals are met by bending first.
  double translation_weight = 1e2;
  double joint_limit_weight = 1e2;  // per rad^2 outside the box
  IkStiffness stiffness;
  // A limb's reach, as fractions of its length a + b (upper plus lower
  // segment): at most max_limb_extension (0.999 keeps ~5 deg of bend, so
  // the knee never locks and the bend plane stays defined), at least
  // max(|a - b|, min_limb_extension (a + b)). The range always includes the
  // input pose's own extension.
  double max_limb_extension = 0.999;
  double min_limb_extension = 0.15;

  // Levenberg-Marquardt stopping rules (Ceres' meanings): at most
  // max_iterations steps; stop when |d cost| / cost < function_tolerance or
  // the step is below parameter_tolerance relative to the parameters.
  int max_iterations = 20;
  double function_tolerance = 1e-6;
  double parameter_tolerance = 1e-8;

  // Cancellation: when the token's flag becomes true or its deadline
  // passes, the solve stops at the end of the current iteration
  // (microseconds) with CANCELLED or DEADLINE_EXCEEDED.
  StopToken stop;

  Status Validate() const;
};

// The skeleton-dependent part of the problem, built once per clip: which
// joints the torso solve may turn, the limbs, roles and body scale.
class IkRig final {
 public:
  static Result<IkRig> Create(const Skeleton& skeleton, const HumanoidMap& map);

  int num_joints() const { return static_cast<int>(parents_.size()); }
  // Joint placed by an effector (-1 for a missing toe).
  int effector_joint(IkEffector e) const { return effector_joint_[static_cast<int>(e)]; }
  // Torso joints whose rotation the Ceres stage may change, parent-first.
  const std::vector<int>& free_joints() const { return free_joints_; }
  bool is_free(int joint) const { return free_index_[joint] >= 0; }
  // Index of a free joint in free_joints(), or -1.
  int free_index(int joint) const { return free_index_[joint]; }
  // The joint receiving the world translation offset, or -1 when no ancestor
  // of the pelvis (itself included) has position channels.
  int translation_joint() const { return translation_joint_; }
  JointRole role(int joint) const { return roles_[joint]; }
  // Sum of bone lengths from the left ankle up to the pelvis and on to the
  // head (file units): about 0.8 of the standing height.
  double body_scale_units() const { return body_scale_units_; }
  // Limbs: 0 left arm, 1 right arm, 2 left leg, 3 right leg.
  const LimbJoints& limb(int i) const { return limbs_[i]; }
  // Path from the root (index 0) down to joint `joint`, root first.
  std::vector<int> PathTo(int joint) const;
  // True when the rig was built for a skeleton with these parents.
  bool Fits(const Skeleton& skeleton) const;

 private:
  IkRig() = default;

  std::vector<int> parents_;
  std::vector<JointRole> roles_;
  std::array<int, kNumIkEffectors> effector_joint_{};
  std::array<LimbJoints, 4> limbs_{};
  std::vector<int> free_joints_;
  std::vector<int> free_index_;
  int translation_joint_ = -1;
  double body_scale_units_ = 0.0;
};

struct IkReport {
  // Largest distance from a goal / a pin to its effector after the solve,
  // file units (0 when there is none).
  double max_target_error_units = 0.0;
  double max_pin_error_units = 0.0;
  int iterations = 0;         // Levenberg-Marquardt steps taken
  bool converged = false;     // a tolerance was met (not the iteration cap)
  double initial_cost = 0.0;  // Ceres cost (1/2 sum r^2) at the input pose
  double final_cost = 0.0;
};

struct IkSolution {
  int frame = 0;
  // New local rotation of every joint (untouched joints keep the input's).
  std::vector<Eigen::Quaterniond> local_rotations;
  // The rotation change of every joint as a rotation vector (radians):
  // q_new = q_input * Exp(delta), zero when unchanged. Pass the solution as
  // `warm_start` to begin a neighbouring keyframe's torso solve from the
  // same corrections.
  std::vector<Eigen::Vector3d> rotation_deltas_rad;
  // The rig's translation joint (-1: none) and its new local translation
  // (file units, parent frame).
  int translation_joint = -1;
  Eigen::Vector3d local_translation = Eigen::Vector3d::Zero();
  // The same change as a world offset of the body, file units.
  Eigen::Vector3d world_offset_units = Eigen::Vector3d::Zero();
  IkReport report;
};

// Solves the IK for `frame` of `clip`. `limits` may be empty (no limits) or
// sized for the skeleton; they apply to the torso joints (the limbs' closed
// form bends within the reach range instead). The clip's frame is the
// starting and the rest pose; warm_start (may be null) replaces the starting
// torso corrections with a previous solution's. A toe pin needs its foot's
// pin. Errors: INVALID_ARGUMENT (bad frame, options, targets, limits, or a
// rig built for another skeleton), CANCELLED / DEADLINE_EXCEEDED,
// INTERNAL with Ceres' BriefReport when the solver produced nothing usable.
// Hitting max_iterations is not an error: the report says converged = false.
Result<IkSolution> SolveFrameIk(const IkRig& rig, const Clip& clip, int frame,
                                const IkTargets& targets, const JointLimits& limits,
                                const IkOptions& options, const IkSolution* warm_start = nullptr);

// Convenience for a single solve: builds the rig from `map` first.
Result<IkSolution> SolveFrameIk(const Clip& clip, int frame, const HumanoidMap& map,
                                const IkTargets& targets, const JointLimits& limits,
                                const IkOptions& options);

// Writes a solution into its frame of `clip` (rotations of all joints and
// the translation joint's translation). The clip must have the skeleton the
// solution was computed for.
Status ApplyIkSolution(const IkSolution& solution, Clip* clip);

// Pins a foot (its ankle and, if mapped, its toe) at its position in
// `frame_world_positions` (one frame of ComputeFramePose output) for each
// side whose flag is set.
void PinFeet(const IkRig& rig, Span<const Eigen::Vector3d> frame_world_positions, bool left,
             bool right, IkTargets* targets);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_IK_H_
