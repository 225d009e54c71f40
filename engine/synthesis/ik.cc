#include "engine/synthesis/ik.h"

#include <ceres/iteration_callback.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "engine/synthesis/costs/end_effector_cost.h"
#include "engine/synthesis/costs/joint_limit_cost.h"
#include "engine/synthesis/costs/kinematic_chain.h"
#include "engine/synthesis/costs/limb_reach_cost.h"
#include "engine/synthesis/costs/pose_regularization_cost.h"

namespace circumplex {
namespace {

constexpr const char* kEffectorNames[kNumIkEffectors] = {"pelvis",     "head",      "left_hand",
                                                         "right_hand", "left_foot", "left_toe",
                                                         "right_foot", "right_toe"};

constexpr BodyPart kEffectorParts[kNumIkEffectors] = {
    BodyPart::kPelvis,   BodyPart::kHead,    BodyPart::kLeftHand,  BodyPart::kRightHand,
    BodyPart::kLeftFoot, BodyPart::kLeftToe, BodyPart::kRightFoot, BodyPart::kRightToe};

// Limb i is driven by kLimbEnd[i] (and its tip by kLimbTip[i], or none).
constexpr IkEffector kLimbEnd[4] = {IkEffector::kLeftHand, IkEffector::kRightHand,
                                    IkEffector::kLeftFoot, IkEffector::kRightFoot};
constexpr int kNoTip = -1;
constexpr int kLimbTip[4] = {kNoTip, kNoTip, static_cast<int>(IkEffector::kLeftToe),
                             static_cast<int>(IkEffector::kRightToe)};
bool IsLeg(int limb) { return limb >= 2; }

Status CheckWeight(const char* name, double value, bool must_be_positive) {
  const bool ok = std::isfinite(value) && (must_be_positive ? value > 0.0 : value >= 0.0);
  if (ok) return Status::Ok();
  return InvalidArgumentError(std::string("IkOptions.") + name + " must be finite and " +
                              (must_be_positive ? "> 0" : ">= 0") + ", got " +
                              std::to_string(value));
}

double Stiffness(const IkStiffness& s, JointRole role) {
  switch (role) {
    case JointRole::kPelvis:
      return s.pelvis;
    case JointRole::kNeck:
      return s.neck;
    case JointRole::kClavicle:
      return s.clavicle;
    default:
      return s.spine;
  }
}

// Stops the solve when the caller cancels or the deadline passes. Ceres runs
// it after every iteration (and after the initial evaluation), so a cancelled
// solve ends within one iteration, a few microseconds.
class AbortCallback final : public ceres::IterationCallback {
 public:
  explicit AbortCallback(const IkOptions& options) : options_(options) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (options_.cancel != nullptr && options_.cancel->load(std::memory_order_relaxed)) {
      cancelled_ = true;
      return ceres::SOLVER_ABORT;
    }
    if (options_.deadline && std::chrono::steady_clock::now() >= *options_.deadline) {
      deadline_passed_ = true;
      return ceres::SOLVER_ABORT;
    }
    return ceres::SOLVER_CONTINUE;
  }

  bool cancelled() const { return cancelled_; }
  bool deadline_passed() const { return deadline_passed_; }

 private:
  const IkOptions& options_;
  bool cancelled_ = false;
  bool deadline_passed_ = false;
};

Status CheckStop(const IkOptions& options) {
  if (options.cancel != nullptr && options.cancel->load(std::memory_order_relaxed)) {
    return CancelledError("IK solve cancelled");
  }
  if (options.deadline && std::chrono::steady_clock::now() >= *options.deadline) {
    return DeadlineExceededError("IK solve deadline passed");
  }
  return Status::Ok();
}

// World positions and rotations of every joint of one frame for the given
// local rotations, with the translation joint's local translation replaced.
struct FramePose {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Quaterniond> rotations;

  void Compute(const Clip& clip, int frame, const std::vector<Eigen::Quaterniond>& local,
               int translation_joint, const Eigen::Vector3d& translation) {
    const Skeleton& skeleton = clip.skeleton();
    const int n = skeleton.num_joints();
    positions.resize(n);
    rotations.resize(n);
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector3d& t =
          j == translation_joint ? translation : clip.local_translation(frame, j);
      const int p = skeleton.parent(j);
      if (p < 0) {
        positions[j] = t;
        rotations[j] = local[j];
      } else {
        positions[j] = positions[p] + rotations[p] * t;
        rotations[j] = rotations[p] * local[j];
      }
    }
  }
};

// The chain from the root to `path.back()`, with runs of fixed joints folded
// into one link: a fixed link (t1, R1) followed by (t2, R2) acts as
// (t1 + R1 t2, R1 R2), so the cost walks only as many links as there are
// free joints, plus the offset link and the end. `blocks` receives the
// parameter blocks in the chain's order.
KinematicChain BuildChain(const IkRig& rig, const Clip& clip, int frame,
                          const std::vector<int>& path, const std::vector<bool>& active,
                          double* offset, double* deltas, std::vector<double*>* blocks) {
  std::vector<ChainLink> links;
  int offset_link = -1;
  blocks->clear();
  if (rig.translation_joint() >= 0) blocks->push_back(offset);
  for (size_t i = 0; i < path.size(); ++i) {
    const int j = path[i];
    ChainLink link;
    link.translation = clip.local_translation(frame, j);
    link.rotation = clip.local_rotation(frame, j).toRotationMatrix();
    link.free = i + 1 < path.size() && active[j];
    const bool is_offset = j == rig.translation_joint();
    if (!links.empty() && !links.back().free && !is_offset) {
      ChainLink& prev = links.back();
      prev.translation += prev.rotation * link.translation;
      prev.rotation = prev.rotation * link.rotation;
      prev.free = link.free;
    } else {
      if (is_offset) offset_link = static_cast<int>(links.size());
      links.push_back(link);
    }
    if (link.free) blocks->push_back(deltas + 3 * rig.free_index(j));
  }
  // The offset joint is an ancestor of every effector, so it is on the path
  // whenever the rig has one.
  if (offset_link < 0 && rig.translation_joint() >= 0) blocks->erase(blocks->begin());
  return KinematicChain(std::move(links), offset_link);
}

}  // namespace

const char* IkEffectorName(IkEffector e) {
  const int i = static_cast<int>(e);
  return i >= 0 && i < kNumIkEffectors ? kEffectorNames[i] : "?";
}

Status IkOptions::Validate() const {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWeight("target_weight", target_weight, true));
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWeight("pin_weight", pin_weight, true));
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWeight("rotation_weight", rotation_weight, true));
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWeight("translation_weight", translation_weight, true));
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWeight("joint_limit_weight", joint_limit_weight, false));
  const std::pair<const char*, double> stiffness_values[] = {
      {"stiffness.pelvis", stiffness.pelvis},
      {"stiffness.spine", stiffness.spine},
      {"stiffness.neck", stiffness.neck},
      {"stiffness.clavicle", stiffness.clavicle}};
  for (const auto& [name, value] : stiffness_values) {
    CIRCUMPLEX_RETURN_IF_ERROR(CheckWeight(name, value, true));
  }
  if (!(max_limb_extension > 0.0 && max_limb_extension <= 1.0) ||
      !(min_limb_extension >= 0.0 && min_limb_extension < max_limb_extension)) {
    return InvalidArgumentError(
        "IkOptions limb extensions must satisfy 0 <= min_limb_extension < max_limb_extension <= 1");
  }
  if (max_iterations < 1 || max_iterations > 1000) {
    return InvalidArgumentError("IkOptions.max_iterations must lie in [1, 1000], got " +
                                std::to_string(max_iterations));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWeight("function_tolerance", function_tolerance, true));
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWeight("parameter_tolerance", parameter_tolerance, true));
  return Status::Ok();
}

Result<IkRig> IkRig::Create(const Skeleton& skeleton, const HumanoidMap& map) {
  CIRCUMPLEX_RETURN_IF_ERROR(ValidateHumanoidMap(skeleton, map));
  const int n = skeleton.num_joints();
  IkRig rig;
  for (int j = 0; j < n; ++j) rig.parents_.push_back(skeleton.parent(j));
  rig.roles_ = ClassifyJoints(skeleton, map);
  for (int e = 0; e < kNumIkEffectors; ++e) rig.effector_joint_[e] = map[kEffectorParts[e]];
  rig.limbs_[0] = {map[BodyPart::kLeftShoulder], map[BodyPart::kLeftElbow],
                   map[BodyPart::kLeftHand], -1};
  rig.limbs_[1] = {map[BodyPart::kRightShoulder], map[BodyPart::kRightElbow],
                   map[BodyPart::kRightHand], -1};
  rig.limbs_[2] = {map[BodyPart::kLeftHip], map[BodyPart::kLeftKnee], map[BodyPart::kLeftFoot],
                   map[BodyPart::kLeftToe]};
  rig.limbs_[3] = {map[BodyPart::kRightHip], map[BodyPart::kRightKnee], map[BodyPart::kRightFoot],
                   map[BodyPart::kRightToe]};
  for (int i = 0; i < 4; ++i) {
    const LimbJoints& l = rig.limbs_[i];
    const bool ordered =
        l.root != l.middle && l.middle != l.end && IsAncestorOrSelf(skeleton, l.root, l.middle) &&
        IsAncestorOrSelf(skeleton, l.middle, l.end) &&
        (l.tip < 0 || (l.tip != l.end && IsAncestorOrSelf(skeleton, l.end, l.tip)));
    if (!ordered) {
      return InvalidArgumentError(std::string("humanoid map: the ") +
                                  kEffectorNames[static_cast<int>(kLimbEnd[i])] +
                                  " limb's joints do not form one chain (shoulder/hip above "
                                  "elbow/knee above hand/ankle above toe)");
    }
  }
  // Torso joints: the pelvis and whatever lies between it and the head,
  // shoulders and hips, except the hip branch bones (CMU's LHipJoint),
  // which only carry the hip's offset.
  const int pelvis = map[BodyPart::kPelvis];
  const int ends[] = {map[BodyPart::kHead], rig.limbs_[0].root, rig.limbs_[1].root,
                      rig.limbs_[2].root, rig.limbs_[3].root};
  std::vector<bool> free(n, false);
  for (int end : ends) {
    for (int j = skeleton.parent(end); j >= 0; j = skeleton.parent(j)) {
      if (IsAncestorOrSelf(skeleton, pelvis, j) && rig.roles_[j] != JointRole::kHipBranch) {
        free[j] = true;
      }
    }
  }
  rig.free_index_.assign(n, -1);
  for (int j = 0; j < n; ++j) {
    if (!free[j]) continue;
    rig.free_index_[j] = static_cast<int>(rig.free_joints_.size());
    rig.free_joints_.push_back(j);
  }
  for (int j = pelvis; j >= 0; j = skeleton.parent(j)) {
    if (skeleton.has_translation(j)) {
      rig.translation_joint_ = j;
      break;
    }
  }
  double scale = 0.0;
  for (int j = map[BodyPart::kLeftFoot]; j != pelvis && j >= 0; j = skeleton.parent(j)) {
    scale += skeleton.bone_length(j);
  }
  for (int j = map[BodyPart::kHead]; j != pelvis && j >= 0; j = skeleton.parent(j)) {
    scale += skeleton.bone_length(j);
  }
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    return InvalidArgumentError("the chain from the left foot to the head has no length");
  }
  rig.body_scale_units_ = scale;
  return rig;
}

std::vector<int> IkRig::PathTo(int joint) const {
  std::vector<int> path;
  for (int j = joint; j >= 0; j = parents_[j]) path.push_back(j);
  std::reverse(path.begin(), path.end());
  return path;
}

bool IkRig::Fits(const Skeleton& skeleton) const {
  if (skeleton.num_joints() != num_joints()) return false;
  for (int j = 0; j < num_joints(); ++j) {
    if (skeleton.parent(j) != parents_[j]) return false;
  }
  return true;
}

Result<IkSolution> SolveFrameIk(const IkRig& rig, const Clip& clip, int frame,
                                const IkTargets& targets, const JointLimits& limits,
                                const IkOptions& options, const IkSolution* warm_start) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  const Skeleton& skeleton = clip.skeleton();
  const int n = skeleton.num_joints();
  if (!rig.Fits(skeleton)) {
    return InvalidArgumentError("IK rig was built for another skeleton (" +
                                std::to_string(rig.num_joints()) + " joints, the clip has " +
                                std::to_string(n) + ")");
  }
  if (frame < 0 || frame >= clip.num_frames()) {
    return InvalidArgumentError("frame " + std::to_string(frame) + " is outside the clip's " +
                                std::to_string(clip.num_frames()) + " frames");
  }
  CIRCUMPLEX_RETURN_IF_ERROR(limits.ValidateFor(skeleton));
  for (int e = 0; e < kNumIkEffectors; ++e) {
    const auto& target = targets.position[e];
    if (!target) continue;
    if (!target->allFinite()) {
      return InvalidArgumentError(std::string("IK target for ") + kEffectorNames[e] +
                                  " is not finite");
    }
    if (rig.effector_joint(static_cast<IkEffector>(e)) < 0) {
      return InvalidArgumentError(std::string("IK target for ") + kEffectorNames[e] +
                                  ", which the skeleton lacks");
    }
  }
  for (int limb = 2; limb < 4; ++limb) {
    if (targets.position[kLimbTip[limb]] && !targets[kLimbEnd[limb]]) {
      return InvalidArgumentError(std::string("IK pin for ") + kEffectorNames[kLimbTip[limb]] +
                                  " without one for " +
                                  kEffectorNames[static_cast<int>(kLimbEnd[limb])]);
    }
  }
  if (warm_start != nullptr && static_cast<int>(warm_start->rotation_deltas_rad.size()) != n) {
    return InvalidArgumentError("warm start has " +
                                std::to_string(warm_start->rotation_deltas_rad.size()) +
                                " joints, the clip " + std::to_string(n));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(CheckStop(options));

  const int tj = rig.translation_joint();
  const std::vector<Eigen::Quaterniond> input_local(&clip.local_rotation(frame, 0),
                                                    &clip.local_rotation(frame, 0) + n);
  FramePose input_pose;
  input_pose.Compute(clip, frame, input_local, -1, Eigen::Vector3d::Zero());

  // Which torso joints take part: those on the paths to this frame's goals
  // (the pelvis and head themselves, the roots of limbs with goals). The
  // others would sit at delta = 0 under their regulariser anyway.
  struct Goal {
    int joint;   // the joint whose position is constrained in the torso stage
    bool reach;  // a limb's reach (limb index in `limb`) or a position goal
    int limb;
  };
  std::vector<Goal> goals;
  if (targets[IkEffector::kPelvis])
    goals.push_back({rig.effector_joint(IkEffector::kPelvis), false, -1});
  if (targets[IkEffector::kHead])
    goals.push_back({rig.effector_joint(IkEffector::kHead), false, -1});
  for (int limb = 0; limb < 4; ++limb) {
    if (targets[kLimbEnd[limb]]) goals.push_back({rig.limb(limb).root, true, limb});
  }
  std::vector<bool> active(n, false);
  std::vector<std::vector<int>> paths;
  for (const Goal& g : goals) {
    paths.push_back(rig.PathTo(g.joint));
    for (int j : paths.back()) {
      if (rig.is_free(j) && j != g.joint) active[j] = true;
    }
  }

  // Reach range of each limb, widened to hold the input's own extension so
  // an unedited limb is never pulled.
  double reach_min[4], reach_max[4];
  for (int limb = 0; limb < 4; ++limb) {
    const LimbJoints& l = rig.limb(limb);
    const double a = UpperSegmentLength(input_pose.positions, l);
    const double b = LowerSegmentLength(input_pose.positions, l);
    const double current = (input_pose.positions[l.end] - input_pose.positions[l.root]).norm();
    reach_min[limb] =
        std::min(std::max(std::abs(a - b), options.min_limb_extension * (a + b)), current);
    reach_max[limb] = std::max(options.max_limb_extension * (a + b), current);
  }

  // Parameters: the offset, then one delta per free joint (zero = input).
  const size_t num_free = rig.free_joints().size();
  std::vector<double> params(3 * (1 + num_free), 0.0);
  double* offset = params.data();
  double* deltas = params.data() + 3;
  if (warm_start != nullptr) {
    for (int j : rig.free_joints()) {
      if (active[j])
        std::copy_n(warm_start->rotation_deltas_rad[j].data(), 3, deltas + 3 * rig.free_index(j));
    }
    if (tj >= 0) std::copy_n(warm_start->world_offset_units.data(), 3, offset);
  }

  IkSolution solution;
  solution.frame = frame;
  solution.translation_joint = tj;
  solution.report.converged = true;

  // --- Stage 1: the torso.
  ceres::Problem problem;
  const double inv_scale = 1.0 / rig.body_scale_units();
  std::vector<double*> blocks;
  int constraint_blocks = 0;
  for (size_t g = 0; g < goals.size(); ++g) {
    const Goal& goal = goals[g];
    KinematicChain chain = BuildChain(rig, clip, frame, paths[g], active, offset, deltas, &blocks);
    if (chain.num_parameter_blocks() == 0) continue;  // nothing can move it
    ceres::CostFunction* cost = nullptr;
    if (goal.reach) {
      const double weight = IsLeg(goal.limb) ? options.pin_weight : options.target_weight;
      cost = LimbReachCost::Create(std::move(chain), *targets[kLimbEnd[goal.limb]],
                                   reach_min[goal.limb], reach_max[goal.limb],
                                   std::sqrt(weight) * inv_scale);
    } else {
      const IkEffector effector = goal.joint == rig.effector_joint(IkEffector::kPelvis)
                                      ? IkEffector::kPelvis
                                      : IkEffector::kHead;
      cost = EndEffectorCost::Create(std::move(chain), *targets[effector],
                                     std::sqrt(options.target_weight) * inv_scale);
    }
    if (cost == nullptr) return InternalError("IK chain construction failed");
    problem.AddResidualBlock(cost, nullptr, blocks);
    ++constraint_blocks;
  }
  if (constraint_blocks > 0) {
    if (tj >= 0 && problem.HasParameterBlock(offset)) {
      problem.AddResidualBlock(
          PoseRegularizationCost::Create(std::sqrt(options.translation_weight) * inv_scale),
          nullptr, offset);
    }
    for (int j : rig.free_joints()) {
      double* delta = deltas + 3 * rig.free_index(j);
      if (!active[j] || !problem.HasParameterBlock(delta)) continue;
      const double k = Stiffness(options.stiffness, rig.role(j));
      problem.AddResidualBlock(
          PoseRegularizationCost::Create(std::sqrt(options.rotation_weight * k)), nullptr, delta);
      if (limits.joints.empty() || !limits.joints[j].enabled || options.joint_limit_weight <= 0.0) {
        continue;
      }
      // Widen the box to hold the input rotation: the IK may not make a
      // joint worse than it was, but it does not correct the input either.
      const Eigen::Quaterniond& q_in = input_local[j];
      const Eigen::Vector3d r_in = RotationVector(q_in);
      problem.AddResidualBlock(
          JointLimitCost::Create(q_in, limits.joints[j].lower_rad.cwiseMin(r_in),
                                 limits.joints[j].upper_rad.cwiseMax(r_in),
                                 std::sqrt(options.joint_limit_weight)),
          nullptr, delta);
    }

    ceres::Solver::Options solver_options;
    solver_options.minimizer_type = ceres::TRUST_REGION;
    solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    solver_options.num_threads = 1;
    solver_options.max_num_iterations = options.max_iterations;
    solver_options.function_tolerance = options.function_tolerance;
    solver_options.parameter_tolerance = options.parameter_tolerance;
    solver_options.logging_type = ceres::SILENT;
    solver_options.minimizer_progress_to_stdout = false;
    AbortCallback abort(options);
    solver_options.callbacks.push_back(&abort);
    if (options.deadline) {
      const double remaining_s =
          std::chrono::duration<double>(*options.deadline - std::chrono::steady_clock::now())
              .count();
      solver_options.max_solver_time_in_seconds = std::max(remaining_s, 1e-6);
    }
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    if (abort.cancelled()) return CancelledError("IK solve cancelled");
    if (abort.deadline_passed() ||
        (options.deadline && summary.termination_type == ceres::NO_CONVERGENCE &&
         std::chrono::steady_clock::now() >= *options.deadline)) {
      return DeadlineExceededError("IK solve deadline passed");
    }
    if (!summary.IsSolutionUsable()) {
      return InternalError("IK solve failed: " + summary.BriefReport());
    }
    solution.report.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
    solution.report.converged = summary.termination_type == ceres::CONVERGENCE;
    solution.report.initial_cost = summary.initial_cost;
    solution.report.final_cost = summary.final_cost;
  }

  // An offset that took no part (no goal reached it) keeps no warm start.
  if (!problem.HasParameterBlock(offset)) std::fill_n(offset, 3, 0.0);

  // The torso's new rotations, q = q_input * Exp(delta), and translation.
  solution.local_rotations = input_local;
  for (int j : rig.free_joints()) {
    const Eigen::Map<const Eigen::Vector3d> delta(deltas + 3 * rig.free_index(j));
    const double angle = delta.norm();
    if (!active[j] || !(angle > 0.0)) continue;
    solution.local_rotations[j] =
        (input_local[j] * Eigen::Quaterniond(Eigen::AngleAxisd(angle, delta / angle))).normalized();
  }
  if (tj >= 0) {
    solution.world_offset_units = Eigen::Map<const Eigen::Vector3d>(offset);
    // The offset is a world vector; the translation joint's parent is above
    // the pelvis, so fixed, and the input pose gives its frame.
    const int parent = skeleton.parent(tj);
    const Eigen::Quaterniond parent_rotation =
        parent >= 0 ? input_pose.rotations[parent] : Eigen::Quaterniond::Identity();
    solution.local_translation = clip.local_translation(frame, tj);
    if (!solution.world_offset_units.isZero(0.0)) {
      solution.local_translation += parent_rotation.conjugate() * solution.world_offset_units;
    }
  }

  // --- Stage 2: the limbs, in closed form on the new torso.
  FramePose pose;
  pose.Compute(clip, frame, solution.local_rotations, tj, solution.local_translation);
  for (int limb = 0; limb < 4; ++limb) {
    const auto& end_target = targets[kLimbEnd[limb]];
    if (!end_target) continue;
    LimbGoal goal;
    goal.end = *end_target;
    goal.min_reach_units = reach_min[limb];
    goal.max_reach_units = reach_max[limb];
    if (IsLeg(limb)) {
      // A pinned foot keeps its input orientation in the world.
      goal.end_world_rotation = input_pose.rotations[rig.limb(limb).end];
      if (targets.position[kLimbTip[limb]]) goal.tip = *targets.position[kLimbTip[limb]];
    }
    SolveTwoBoneIk(skeleton, rig.limb(limb), goal, pose.positions, pose.rotations,
                   Span<Eigen::Quaterniond>(solution.local_rotations));
  }

  // Report: the achieved positions and every joint's change.
  pose.Compute(clip, frame, solution.local_rotations, tj, solution.local_translation);
  for (int e = 0; e < kNumIkEffectors; ++e) {
    if (!targets.position[e]) continue;
    const double error =
        (pose.positions[rig.effector_joint(static_cast<IkEffector>(e))] - *targets.position[e])
            .norm();
    double& slot = IsPin(static_cast<IkEffector>(e)) ? solution.report.max_pin_error_units
                                                     : solution.report.max_target_error_units;
    slot = std::max(slot, error);
  }
  solution.rotation_deltas_rad.assign(n, Eigen::Vector3d::Zero());
  for (int j = 0; j < n; ++j) {
    if (solution.local_rotations[j].coeffs() == input_local[j].coeffs()) continue;
    solution.rotation_deltas_rad[j] =
        RotationVector(input_local[j].conjugate() * solution.local_rotations[j]);
  }
  return solution;
}

Result<IkSolution> SolveFrameIk(const Clip& clip, int frame, const HumanoidMap& map,
                                const IkTargets& targets, const JointLimits& limits,
                                const IkOptions& options) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const IkRig rig, IkRig::Create(clip.skeleton(), map));
  return SolveFrameIk(rig, clip, frame, targets, limits, options);
}

Status ApplyIkSolution(const IkSolution& solution, Clip* clip) {
  if (clip == nullptr) return InvalidArgumentError("no clip to apply the IK solution to");
  const int n = clip->num_joints();
  if (static_cast<int>(solution.local_rotations.size()) != n) {
    return InvalidArgumentError("IK solution has " +
                                std::to_string(solution.local_rotations.size()) +
                                " rotations, the clip " + std::to_string(n) + " joints");
  }
  if (solution.frame < 0 || solution.frame >= clip->num_frames()) {
    return InvalidArgumentError("IK solution frame " + std::to_string(solution.frame) +
                                " is outside the clip");
  }
  int slot = -1;
  if (solution.translation_joint >= 0) {
    if (solution.translation_joint >= n ||
        (slot = clip->skeleton().translation_slot(solution.translation_joint)) < 0) {
      return InvalidArgumentError("IK solution moves a joint without position channels");
    }
    if (!solution.local_translation.allFinite()) {
      return InvalidArgumentError("IK solution translation is not finite");
    }
  }
  for (int j = 0; j < n; ++j) {
    if (!solution.local_rotations[j].coeffs().allFinite()) {
      return InvalidArgumentError("IK solution rotation of " + clip->skeleton().name(j) +
                                  " is not finite");
    }
  }
  for (int j = 0; j < n; ++j) {
    clip->mutable_local_rotation(solution.frame, j) = solution.local_rotations[j];
  }
  if (slot >= 0) clip->mutable_translation(solution.frame, slot) = solution.local_translation;
  return Status::Ok();
}

void PinFeet(const IkRig& rig, Span<const Eigen::Vector3d> frame_world_positions, bool left,
             bool right, IkTargets* targets) {
  const std::pair<IkEffector, bool> pins[] = {{IkEffector::kLeftFoot, left},
                                              {IkEffector::kLeftToe, left},
                                              {IkEffector::kRightFoot, right},
                                              {IkEffector::kRightToe, right}};
  for (const auto& [effector, on] : pins) {
    const int joint = rig.effector_joint(effector);
    if (!on || joint < 0 || static_cast<size_t>(joint) >= frame_world_positions.size()) continue;
    (*targets)[effector] = frame_world_positions[joint];
  }
}

}  // namespace circumplex
