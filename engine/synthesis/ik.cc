#include "engine/synthesis/ik.h"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>

#include "engine/synthesis/costs/end_effector_cost.h"
#include "engine/synthesis/costs/joint_limit_cost.h"
#include "engine/synthesis/costs/kinematic_chain.h"
#include "engine/synthesis/costs/limb_reach_cost.h"
#include "engine/synthesis/costs/pose_regularization_cost.h"
#include "engine/synthesis/stop_callback.h"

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
    case JointRole::kPelvis: return s.pelvis;
    case JointRole::kNeck: return s.neck;
    case JointRole::kClavicle: return s.clavicle;
    default: return s.spine;
  }
}

// Names the IK's work in its stop statuses ("IK solve cancelled").
constexpr const char* kStopWhat = "IK solve";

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

namespace {

// The arguments of SolveFrameIk are consistent with each other and with the
// rig; errors are INVALID_ARGUMENT.
Status ValidateIkInputs(const IkRig& rig, const Clip& clip, int frame, const IkTargets& targets,
                        const JointLimits& limits, const IkSolution* warm_start) {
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
  return Status::Ok();
}

// A position the torso stage constrains: a pelvis or head goal, or the root
// of a limb whose end has a goal (its reach).
struct TorsoGoal {
  int joint;   // the joint whose position is constrained in the torso stage
  bool reach;  // a limb's reach (limb index in `limb`) or a position goal
  int limb;
};

// One frame's solve, shared by the stages of SolveFrameIk.
struct FrameIk {
  FrameIk(const IkRig& rig, const Clip& clip, int frame, const IkTargets& targets,
          const JointLimits& limits, const IkOptions& options)
      : rig(rig), clip(clip), frame(frame), targets(targets), limits(limits), options(options) {}

  double* offset() { return params.data(); }
  double* deltas() { return params.data() + 3; }
  double* delta(int joint) { return deltas() + 3 * rig.free_index(joint); }

  const IkRig& rig;
  const Clip& clip;
  const int frame;
  const IkTargets& targets;
  const JointLimits& limits;
  const IkOptions& options;

  std::vector<Eigen::Quaterniond> input_local;  // the frame's local rotations
  FramePose input_pose;
  std::vector<TorsoGoal> goals;
  std::vector<std::vector<int>> paths;  // root to each goal's joint
  std::vector<bool> active;             // free joints on a path to a goal
  double reach_min[4] = {}, reach_max[4] = {};
  // The torso's unknowns: the offset, then one delta per free joint (zero =
  // input).
  std::vector<double> params;
};

// The input pose, and which torso joints take part: those on the paths to
// this frame's goals (the pelvis and head themselves, the roots of limbs
// with goals). The others would sit at delta = 0 under their regulariser
// anyway.
void CollectTorsoGoals(FrameIk* s) {
  const IkRig& rig = s->rig;
  const int n = s->clip.num_joints();
  s->input_local.assign(&s->clip.local_rotation(s->frame, 0),
                        &s->clip.local_rotation(s->frame, 0) + n);
  s->input_pose.Compute(s->clip, s->frame, s->input_local, -1, Eigen::Vector3d::Zero());
  if (s->targets[IkEffector::kPelvis])
    s->goals.push_back({rig.effector_joint(IkEffector::kPelvis), false, -1});
  if (s->targets[IkEffector::kHead])
    s->goals.push_back({rig.effector_joint(IkEffector::kHead), false, -1});
  for (int limb = 0; limb < 4; ++limb) {
    if (s->targets[kLimbEnd[limb]]) s->goals.push_back({rig.limb(limb).root, true, limb});
  }
  s->active.assign(n, false);
  for (const TorsoGoal& g : s->goals) {
    s->paths.push_back(rig.PathTo(g.joint));
    for (int j : s->paths.back()) {
      if (rig.is_free(j) && j != g.joint) s->active[j] = true;
    }
  }
}

// Reach range of each limb, widened to hold the input's own extension so
// an unedited limb is never pulled.
void ComputeReachRanges(FrameIk* s) {
  const std::vector<Eigen::Vector3d>& positions = s->input_pose.positions;
  for (int limb = 0; limb < 4; ++limb) {
    const LimbJoints& l = s->rig.limb(limb);
    const double a = UpperSegmentLength(positions, l);
    const double b = LowerSegmentLength(positions, l);
    const double current = (positions[l.end] - positions[l.root]).norm();
    s->reach_min[limb] =
        std::min(std::max(std::abs(a - b), s->options.min_limb_extension * (a + b)), current);
    s->reach_max[limb] = std::max(s->options.max_limb_extension * (a + b), current);
  }
}

// The torso's unknowns at the input pose, or at warm_start's corrections of
// the joints taking part (and its offset when the rig has one).
void InitTorsoParameters(const IkSolution* warm_start, FrameIk* s) {
  const IkRig& rig = s->rig;
  s->params.assign(3 * (1 + rig.free_joints().size()), 0.0);
  if (warm_start == nullptr) return;
  for (int j : rig.free_joints()) {
    if (s->active[j]) std::copy_n(warm_start->rotation_deltas_rad[j].data(), 3, s->delta(j));
  }
  if (rig.translation_joint() >= 0) {
    std::copy_n(warm_start->world_offset_units.data(), 3, s->offset());
  }
}

// One residual block per torso goal whose chain has something to move.
// Returns how many were added.
Result<int> AddGoalResiduals(FrameIk* s, ceres::Problem* problem) {
  const IkOptions& options = s->options;
  const double inv_scale = 1.0 / s->rig.body_scale_units();
  std::vector<double*> blocks;
  int constraint_blocks = 0;
  for (size_t g = 0; g < s->goals.size(); ++g) {
    const TorsoGoal& goal = s->goals[g];
    KinematicChain chain = BuildChain(s->rig, s->clip, s->frame, s->paths[g], s->active,
                                      s->offset(), s->deltas(), &blocks);
    if (chain.num_parameter_blocks() == 0) continue;  // nothing can move it
    ceres::CostFunction* cost = nullptr;
    if (goal.reach) {
      const double weight = IsLeg(goal.limb) ? options.pin_weight : options.target_weight;
      cost = LimbReachCost::Create(std::move(chain), *s->targets[kLimbEnd[goal.limb]],
                                   s->reach_min[goal.limb], s->reach_max[goal.limb],
                                   std::sqrt(weight) * inv_scale);
    } else {
      const IkEffector effector = goal.joint == s->rig.effector_joint(IkEffector::kPelvis)
                                      ? IkEffector::kPelvis
                                      : IkEffector::kHead;
      cost = EndEffectorCost::Create(std::move(chain), *s->targets[effector],
                                     std::sqrt(options.target_weight) * inv_scale);
    }
    if (cost == nullptr) return InternalError("IK chain construction failed");
    problem->AddResidualBlock(cost, nullptr, blocks);
    ++constraint_blocks;
  }
  return constraint_blocks;
}

// Regularisers of the unknowns the goals reached: the offset, each active
// joint's delta, and its joint-limit box.
void AddTorsoRegularizers(FrameIk* s, ceres::Problem* problem) {
  const IkRig& rig = s->rig;
  const IkOptions& options = s->options;
  const JointLimits& limits = s->limits;
  const double inv_scale = 1.0 / rig.body_scale_units();
  if (rig.translation_joint() >= 0 && problem->HasParameterBlock(s->offset())) {
    problem->AddResidualBlock(
        PoseRegularizationCost::Create(std::sqrt(options.translation_weight) * inv_scale), nullptr,
        s->offset());
  }
  for (int j : rig.free_joints()) {
    double* delta = s->delta(j);
    if (!s->active[j] || !problem->HasParameterBlock(delta)) continue;
    const double k = Stiffness(options.stiffness, rig.role(j));
    problem->AddResidualBlock(
        PoseRegularizationCost::Create(std::sqrt(options.rotation_weight * k)), nullptr, delta);
    if (limits.joints.empty() || !limits.joints[j].enabled || options.joint_limit_weight <= 0.0) {
      continue;
    }
    // Widen the box to hold the input rotation: the IK may not make a
    // joint worse than it was, but it does not correct the input either.
    const Eigen::Quaterniond& q_in = s->input_local[j];
    const Eigen::Vector3d r_in = RotationVector(q_in);
    problem->AddResidualBlock(
        JointLimitCost::Create(q_in, limits.joints[j].lower_rad.cwiseMin(r_in),
                               limits.joints[j].upper_rad.cwiseMax(r_in),
                               std::sqrt(options.joint_limit_weight)),
        nullptr, delta);
  }
}

// Levenberg-Marquardt with the caller's stopping rules, silent, on one
// thread; the deadline also caps Ceres' own solver time.
ceres::Solver::Options TorsoSolverOptions(const IkOptions& options) {
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  o.num_threads = 1;
  o.max_num_iterations = options.max_iterations;
  o.function_tolerance = options.function_tolerance;
  o.parameter_tolerance = options.parameter_tolerance;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  if (options.stop.deadline) {
    const double remaining_s =
        std::chrono::duration<double>(*options.stop.deadline - std::chrono::steady_clock::now())
            .count();
    o.max_solver_time_in_seconds = std::max(remaining_s, 1e-6);
  }
  return o;
}

// Solves the torso problem in place (the solution lands in the unknowns)
// and fills the report's solver fields.
Status SolveTorso(const IkOptions& options, ceres::Problem* problem, IkReport* report) {
  ceres::Solver::Options solver_options = TorsoSolverOptions(options);
  StopCallback stop(options.stop, kStopWhat);
  solver_options.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, problem, &summary);
  CIRCUMPLEX_RETURN_IF_ERROR(stop.stop());
  // Ceres' own time cap can end the solve before the callback sees the
  // deadline: that is a deadline stop too, not a result.
  if (options.stop.deadline && summary.termination_type == ceres::NO_CONVERGENCE &&
      options.stop.deadline_passed()) {
    return DeadlineExceededError(std::string(kStopWhat) + " deadline passed");
  }
  if (!summary.IsSolutionUsable()) {
    return InternalError("IK solve failed: " + summary.BriefReport());
  }
  report->iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  report->converged = summary.termination_type == ceres::CONVERGENCE;
  report->initial_cost = summary.initial_cost;
  report->final_cost = summary.final_cost;
  return Status::Ok();
}

// The torso's new rotations, q = q_input * Exp(delta), and translation.
void ReadTorsoSolution(const ceres::Problem& problem, FrameIk* s, IkSolution* solution) {
  const IkRig& rig = s->rig;
  const int tj = rig.translation_joint();
  // An offset that took no part (no goal reached it) keeps no warm start.
  if (!problem.HasParameterBlock(s->offset())) std::fill_n(s->offset(), 3, 0.0);
  solution->local_rotations = s->input_local;
  for (int j : rig.free_joints()) {
    const Eigen::Map<const Eigen::Vector3d> delta(s->delta(j));
    const double angle = delta.norm();
    if (!s->active[j] || !(angle > 0.0)) continue;
    solution->local_rotations[j] =
        (s->input_local[j] * Eigen::Quaterniond(Eigen::AngleAxisd(angle, delta / angle)))
            .normalized();
  }
  if (tj < 0) return;
  solution->world_offset_units = Eigen::Map<const Eigen::Vector3d>(s->offset());
  // The offset is a world vector; the translation joint's parent is above
  // the pelvis, so fixed, and the input pose gives its frame.
  const int parent = s->clip.skeleton().parent(tj);
  const Eigen::Quaterniond parent_rotation =
      parent >= 0 ? s->input_pose.rotations[parent] : Eigen::Quaterniond::Identity();
  solution->local_translation = s->clip.local_translation(s->frame, tj);
  if (!solution->world_offset_units.isZero(0.0)) {
    solution->local_translation += parent_rotation.conjugate() * solution->world_offset_units;
  }
}

// Stage 2: the limbs with goals, in closed form on the new torso.
void SolveLimbs(const FrameIk& s, IkSolution* solution) {
  FramePose pose;
  pose.Compute(s.clip, s.frame, solution->local_rotations, solution->translation_joint,
               solution->local_translation);
  for (int limb = 0; limb < 4; ++limb) {
    const auto& end_target = s.targets[kLimbEnd[limb]];
    if (!end_target) continue;
    LimbGoal goal;
    goal.end = *end_target;
    goal.min_reach_units = s.reach_min[limb];
    goal.max_reach_units = s.reach_max[limb];
    if (IsLeg(limb)) {
      // A pinned foot keeps its input orientation in the world.
      goal.end_world_rotation = s.input_pose.rotations[s.rig.limb(limb).end];
      if (s.targets.position[kLimbTip[limb]]) goal.tip = *s.targets.position[kLimbTip[limb]];
    }
    SolveTwoBoneIk(s.clip.skeleton(), s.rig.limb(limb), goal, pose.positions, pose.rotations,
                   Span<Eigen::Quaterniond>(solution->local_rotations));
  }
}

// Report: the achieved positions and every joint's change.
void FillSolutionReport(const FrameIk& s, IkSolution* solution) {
  FramePose pose;
  pose.Compute(s.clip, s.frame, solution->local_rotations, solution->translation_joint,
               solution->local_translation);
  for (int e = 0; e < kNumIkEffectors; ++e) {
    if (!s.targets.position[e]) continue;
    const double error =
        (pose.positions[s.rig.effector_joint(static_cast<IkEffector>(e))] - *s.targets.position[e])
            .norm();
    double& slot = IsPin(static_cast<IkEffector>(e)) ? solution->report.max_pin_error_units
                                                     : solution->report.max_target_error_units;
    slot = std::max(slot, error);
  }
  const int n = s.clip.num_joints();
  solution->rotation_deltas_rad.assign(n, Eigen::Vector3d::Zero());
  for (int j = 0; j < n; ++j) {
    if (solution->local_rotations[j].coeffs() == s.input_local[j].coeffs()) continue;
    solution->rotation_deltas_rad[j] =
        RotationVector(s.input_local[j].conjugate() * solution->local_rotations[j]);
  }
}

}  // namespace

Result<IkSolution> SolveFrameIk(const IkRig& rig, const Clip& clip, int frame,
                                const IkTargets& targets, const JointLimits& limits,
                                const IkOptions& options, const IkSolution* warm_start) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  CIRCUMPLEX_RETURN_IF_ERROR(ValidateIkInputs(rig, clip, frame, targets, limits, warm_start));
  CIRCUMPLEX_RETURN_IF_ERROR(options.stop.Check(kStopWhat));

  FrameIk s(rig, clip, frame, targets, limits, options);
  CollectTorsoGoals(&s);
  ComputeReachRanges(&s);
  InitTorsoParameters(warm_start, &s);

  IkSolution solution;
  solution.frame = frame;
  solution.translation_joint = rig.translation_joint();
  solution.report.converged = true;

  // Stage 1: the torso, when some goal can move it.
  ceres::Problem problem;
  CIRCUMPLEX_ASSIGN_OR_RETURN(const int constraint_blocks, AddGoalResiduals(&s, &problem));
  if (constraint_blocks > 0) {
    AddTorsoRegularizers(&s, &problem);
    CIRCUMPLEX_RETURN_IF_ERROR(SolveTorso(options, &problem, &solution.report));
  }
  ReadTorsoSolution(problem, &s, &solution);

  // Stage 2: the limbs.
  SolveLimbs(s, &solution);
  FillSolutionReport(s, &solution);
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
