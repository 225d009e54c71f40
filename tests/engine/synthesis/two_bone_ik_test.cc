#include "engine/synthesis/two_bone_ik.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/motion/forward_kinematics.h"
#include "tests/engine/synthesis/test_humanoid.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

namespace tj = testing;

struct Pose {
  std::vector<Eigen::Quaterniond> local;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Quaterniond> rotations;
};

// FK of `local` on the constructed humanoid (pelvis at 97 cm).
Pose MakePose(const Skeleton& skeleton, std::vector<Eigen::Quaterniond> local) {
  Pose pose;
  pose.local = std::move(local);
  auto clip = Clip::Create(skeleton, 1.0 / 30, 1, pose.local, {Eigen::Vector3d(0, 97, 0)});
  EXPECT_TRUE(clip.ok());
  pose.positions.resize(skeleton.num_joints());
  pose.rotations.resize(skeleton.num_joints());
  ComputeFramePose(*clip, 0, pose.positions, pose.rotations);
  return pose;
}

const LimbJoints kLeftLeg{tj::kLHip, tj::kLKnee, tj::kLFoot, tj::kLToe};
const LimbJoints kLeftArm{tj::kLShoulder, tj::kLElbow, tj::kLHand, -1};

LimbGoal GoalFor(const Pose& pose, const LimbJoints& limb, const Eigen::Vector3d& end) {
  LimbGoal goal;
  goal.end = end;
  const double a = UpperSegmentLength(pose.positions, limb);
  const double b = LowerSegmentLength(pose.positions, limb);
  goal.min_reach_units = std::abs(a - b) + 1e-3;
  goal.max_reach_units = 0.999 * (a + b);
  return goal;
}

Pose Solve(const Skeleton& skeleton, const Pose& pose, const LimbJoints& limb,
           const LimbGoal& goal) {
  std::vector<Eigen::Quaterniond> local = pose.local;
  SolveTwoBoneIk(skeleton, limb, goal, pose.positions, pose.rotations,
                 Span<Eigen::Quaterniond>(local));
  return MakePose(skeleton, local);
}

TEST(TwoBoneIk, ReachesAReachableGoalAndKeepsTheBendPlane) {
  const Skeleton skeleton = tj::TestHumanoidSkeleton();
  const Pose pose = MakePose(skeleton, tj::StandingPose());
  const Eigen::Vector3d goal_end = pose.positions[tj::kLHand] + Eigen::Vector3d(-5, 12, 8);
  const Pose out = Solve(skeleton, pose, kLeftArm, GoalFor(pose, kLeftArm, goal_end));
  EXPECT_LT((out.positions[tj::kLHand] - goal_end).norm(), 1e-9);
  // Segment lengths and the shoulder stay.
  EXPECT_NEAR(UpperSegmentLength(out.positions, kLeftArm), 28.0, 1e-9);
  EXPECT_NEAR(LowerSegmentLength(out.positions, kLeftArm), 25.0, 1e-9);
  EXPECT_LT((out.positions[tj::kLShoulder] - pose.positions[tj::kLShoulder]).norm(), 1e-12);
  // The hand keeps its local rotation (it follows the forearm).
  EXPECT_EQ(out.local[tj::kLHand].coeffs(), pose.local[tj::kLHand].coeffs());
  // The elbow bends in a plane through the shoulder and the old and new
  // wrist... and stays on the same side: the plane normal keeps its sign
  // relative to the swing.
  auto normal = [](const Pose& p) {
    return (p.positions[tj::kLShoulder] - p.positions[tj::kLElbow])
        .cross(p.positions[tj::kLHand] - p.positions[tj::kLElbow])
        .normalized();
  };
  const Eigen::Quaterniond swing = Eigen::Quaterniond::FromTwoVectors(
      pose.positions[tj::kLHand] - pose.positions[tj::kLShoulder],
      out.positions[tj::kLHand] - out.positions[tj::kLShoulder]);
  EXPECT_GT((swing * normal(pose)).dot(normal(out)), 0.99);
}

TEST(TwoBoneIk, AnUnchangedGoalKeepsEveryRotationExactly) {
  const Skeleton skeleton = tj::TestHumanoidSkeleton();
  const Pose pose = MakePose(skeleton, tj::StandingPose());
  LimbGoal goal = GoalFor(pose, kLeftLeg, pose.positions[tj::kLFoot]);
  goal.end_world_rotation = pose.rotations[tj::kLFoot];
  goal.tip = pose.positions[tj::kLToe];
  std::vector<Eigen::Quaterniond> local = pose.local;
  SolveTwoBoneIk(skeleton, kLeftLeg, goal, pose.positions, pose.rotations,
                 Span<Eigen::Quaterniond>(local));
  for (size_t j = 0; j < local.size(); ++j) {
    EXPECT_EQ(local[j].coeffs(), pose.local[j].coeffs()) << skeleton.name(static_cast<int>(j));
  }
}

TEST(TwoBoneIk, AFootKeepsItsWorldOrientationAndTheToeItsPin) {
  const Skeleton skeleton = tj::TestHumanoidSkeleton();
  const Pose pose = MakePose(skeleton, tj::StandingPose());
  // The pelvis dropped 6 cm: as if the hip had moved, seen from the foot.
  std::vector<Eigen::Quaterniond> lowered_local = pose.local;
  auto lowered_clip =
      Clip::Create(skeleton, 1.0 / 30, 1, lowered_local, {Eigen::Vector3d(0, 91, 0)});
  ASSERT_TRUE(lowered_clip.ok());
  Pose lowered;
  lowered.local = lowered_local;
  lowered.positions.resize(skeleton.num_joints());
  lowered.rotations.resize(skeleton.num_joints());
  ComputeFramePose(*lowered_clip, 0, lowered.positions, lowered.rotations);

  LimbGoal goal = GoalFor(lowered, kLeftLeg, pose.positions[tj::kLFoot]);
  goal.end_world_rotation = pose.rotations[tj::kLFoot];
  goal.tip = pose.positions[tj::kLToe];
  std::vector<Eigen::Quaterniond> local = lowered.local;
  SolveTwoBoneIk(skeleton, kLeftLeg, goal, lowered.positions, lowered.rotations,
                 Span<Eigen::Quaterniond>(local));
  auto out_clip = Clip::Create(skeleton, 1.0 / 30, 1, local, {Eigen::Vector3d(0, 91, 0)});
  ASSERT_TRUE(out_clip.ok());
  std::vector<Eigen::Vector3d> p(skeleton.num_joints());
  std::vector<Eigen::Quaterniond> r(skeleton.num_joints());
  ComputeFramePose(*out_clip, 0, p, r);
  EXPECT_LT((p[tj::kLFoot] - pose.positions[tj::kLFoot]).norm(), 1e-9);
  EXPECT_LT((p[tj::kLToe] - pose.positions[tj::kLToe]).norm(), 1e-9);
  EXPECT_QUAT_NEAR(r[tj::kLFoot], pose.rotations[tj::kLFoot], 1e-12);
  // The knee bent further (interior angle smaller).
  auto knee_angle = [](const std::vector<Eigen::Vector3d>& q) {
    const Eigen::Vector3d u = q[tj::kLHip] - q[tj::kLKnee];
    const Eigen::Vector3d v = q[tj::kLFoot] - q[tj::kLKnee];
    return std::acos(u.normalized().dot(v.normalized()));
  };
  EXPECT_LT(knee_angle(p), knee_angle(pose.positions) - 0.1);
}

TEST(TwoBoneIk, AnUnreachableGoalGetsTheClosestApproach) {
  const Skeleton skeleton = tj::TestHumanoidSkeleton();
  const Pose pose = MakePose(skeleton, tj::StandingPose());
  const Eigen::Vector3d& shoulder = pose.positions[tj::kLShoulder];
  const Eigen::Vector3d goal_end = shoulder + Eigen::Vector3d(0, -100, 100);
  const LimbGoal goal = GoalFor(pose, kLeftArm, goal_end);
  const Pose out = Solve(skeleton, pose, kLeftArm, goal);
  const Eigen::Vector3d reach = out.positions[tj::kLHand] - shoulder;
  EXPECT_NEAR(reach.norm(), goal.max_reach_units, 1e-9);
  EXPECT_GT(reach.normalized().dot((goal_end - shoulder).normalized()), 1.0 - 1e-12);
  for (const auto& q : out.local) EXPECT_TRUE(q.coeffs().allFinite());
  // Too near: pushed out to the minimum reach.
  const LimbGoal near = GoalFor(pose, kLeftArm, shoulder + Eigen::Vector3d(0, -1, 0));
  const Pose folded = Solve(skeleton, pose, kLeftArm, near);
  EXPECT_NEAR((folded.positions[tj::kLHand] - shoulder).norm(), near.min_reach_units, 1e-9);
}

TEST(TwoBoneIk, AStraightLimbBendsTowardsItsToe) {
  const Skeleton skeleton = tj::TestHumanoidSkeleton();
  std::vector<Eigen::Quaterniond> local(tj::kNumTestJoints, Eigen::Quaterniond::Identity());
  const Pose pose = MakePose(skeleton, local);  // T-pose: legs straight down
  const Eigen::Vector3d goal_end = pose.positions[tj::kLFoot] + Eigen::Vector3d(0, 10, 0);
  const Pose out = Solve(skeleton, pose, kLeftLeg, GoalFor(pose, kLeftLeg, goal_end));
  EXPECT_LT((out.positions[tj::kLFoot] - goal_end).norm(), 1e-9);
  // The toe points +Z, so the knee comes forward (+Z).
  EXPECT_GT(out.positions[tj::kLKnee].z(), 5.0);
}

}  // namespace
}  // namespace circumplex
