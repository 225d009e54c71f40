#include "engine/synthesis/ik.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>

#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "tests/engine/motion/test_clips.h"
#include "tests/engine/synthesis/test_humanoid.h"
#include "tests/support/test_data.h"
#include "tests/support/time_scale.h"

namespace circumplex {
namespace {

using testing::StandingClip;
using testing::TestHumanoidMap;
namespace tj = testing;  // joint indices of the constructed humanoid

// The constructed body is in cm: 1 mm is 0.1 file units.
constexpr double kMillimetreCm = 0.1;

std::vector<Eigen::Vector3d> FramePositions(const Clip& clip, int frame) {
  std::vector<Eigen::Vector3d> p(clip.num_joints());
  ComputeFramePose(clip, frame, p, {});
  return p;
}

// Bone vectors' lengths are unchanged, relative 1e-9, except the translation
// joint's, whose "bone" to its parent is the body's trajectory.
void ExpectBoneLengthsKept(const Clip& before, const Clip& after, int frame,
                           int translation_joint) {
  const std::vector<Eigen::Vector3d> a = FramePositions(before, frame);
  const std::vector<Eigen::Vector3d> b = FramePositions(after, frame);
  for (int j = 1; j < before.num_joints(); ++j) {
    if (j == translation_joint) continue;
    const int p = before.skeleton().parent(j);
    const double la = (a[j] - a[p]).norm();
    const double lb = (b[j] - b[p]).norm();
    EXPECT_NEAR(lb, la, 1e-9 * std::max(1.0, la)) << before.skeleton().name(j);
  }
}

// Goals and pins at the frame's current positions.
IkTargets CurrentTargets(const IkRig& rig, const std::vector<Eigen::Vector3d>& p) {
  IkTargets t;
  for (int e = 0; e < kNumIkEffectors; ++e) {
    const int j = rig.effector_joint(static_cast<IkEffector>(e));
    if (j >= 0) t.position[e] = p[j];
  }
  return t;
}

IkRig TestRig() {
  return std::move(IkRig::Create(tj::TestHumanoidSkeleton(), TestHumanoidMap())).value();
}

// Applies a solution to a copy of `clip`.
Clip Applied(const Clip& clip, const IkSolution& s) {
  Clip out = clip.Copy();
  EXPECT_TRUE(ApplyIkSolution(s, &out).ok());
  return out;
}

// ---------------------------------------------------------------------------

TEST(IkValidity, RefusesBadInputs) {
  const Clip clip = StandingClip(2);
  const IkRig rig = TestRig();
  const IkTargets none;
  const JointLimits no_limits;
  {
    IkOptions o;
    o.target_weight = -1;
    EXPECT_EQ(o.Validate().code(), StatusCode::kInvalidArgument);
    o = IkOptions();
    o.pin_weight = std::nan("");
    EXPECT_EQ(o.Validate().code(), StatusCode::kInvalidArgument);
    o = IkOptions();
    o.max_iterations = 0;
    EXPECT_EQ(o.Validate().code(), StatusCode::kInvalidArgument);
    o = IkOptions();
    o.stiffness.spine = 0;
    EXPECT_EQ(o.Validate().code(), StatusCode::kInvalidArgument);
    o = IkOptions();
    o.function_tolerance = 0;
    EXPECT_EQ(SolveFrameIk(rig, clip, 0, none, no_limits, o).status().code(),
              StatusCode::kInvalidArgument);
    EXPECT_TRUE(IkOptions().Validate().ok());
  }
  // Frame out of range.
  EXPECT_EQ(SolveFrameIk(rig, clip, 2, none, no_limits, {}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(SolveFrameIk(rig, clip, -1, none, no_limits, {}).status().code(),
            StatusCode::kInvalidArgument);
  // Non-finite target.
  {
    IkTargets t;
    t[IkEffector::kLeftHand] = Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0);
    EXPECT_EQ(SolveFrameIk(rig, clip, 0, t, no_limits, {}).status().code(),
              StatusCode::kInvalidArgument);
  }
  // A toe target on a map without toes.
  {
    HumanoidMap map = TestHumanoidMap();
    map.joint[static_cast<int>(BodyPart::kLeftToe)] = -1;
    auto no_toe_rig = IkRig::Create(clip.skeleton(), map);
    ASSERT_TRUE(no_toe_rig.ok());
    IkTargets t;
    t[IkEffector::kLeftToe] = Eigen::Vector3d::Zero();
    EXPECT_EQ(SolveFrameIk(*no_toe_rig, clip, 0, t, no_limits, {}).status().code(),
              StatusCode::kInvalidArgument);
  }
  // A toe pinned while its foot is free.
  {
    IkTargets t;
    t[IkEffector::kRightToe] = Eigen::Vector3d::Zero();
    EXPECT_EQ(SolveFrameIk(rig, clip, 0, t, no_limits, {}).status().code(),
              StatusCode::kInvalidArgument);
  }
  // A warm start for another skeleton.
  {
    IkSolution other;
    other.rotation_deltas_rad.resize(3);
    EXPECT_EQ(SolveFrameIk(rig, clip, 0, none, no_limits, {}, &other).status().code(),
              StatusCode::kInvalidArgument);
  }
  // Limits sized for another skeleton, or an inverted box.
  {
    JointLimits limits;
    limits.joints.resize(3);
    EXPECT_EQ(SolveFrameIk(rig, clip, 0, none, limits, {}).status().code(),
              StatusCode::kInvalidArgument);
    limits.joints.assign(clip.num_joints(), JointLimit{});
    limits.joints[tj::kLElbow].enabled = true;
    limits.joints[tj::kLElbow].lower_rad = Eigen::Vector3d::Constant(1.0);
    limits.joints[tj::kLElbow].upper_rad = Eigen::Vector3d::Constant(-1.0);
    EXPECT_EQ(SolveFrameIk(rig, clip, 0, none, limits, {}).status().code(),
              StatusCode::kInvalidArgument);
  }
  // A rig for another skeleton.
  {
    auto other = Clip::Create(testing::TwoBoneSkeleton(), 1.0 / 30, 1,
                              std::vector<Eigen::Quaterniond>(3, Eigen::Quaterniond::Identity()),
                              {Eigen::Vector3d::Zero()});
    ASSERT_TRUE(other.ok());
    EXPECT_EQ(SolveFrameIk(rig, *other, 0, none, no_limits, {}).status().code(),
              StatusCode::kInvalidArgument);
  }
  // Maps that do not fit the skeleton.
  {
    HumanoidMap map = TestHumanoidMap();
    map.joint[static_cast<int>(BodyPart::kHead)] = 99;
    EXPECT_EQ(IkRig::Create(clip.skeleton(), map).status().code(), StatusCode::kInvalidArgument);
    map = TestHumanoidMap();
    map.joint[static_cast<int>(BodyPart::kLeftHand)] = -1;
    EXPECT_EQ(IkRig::Create(clip.skeleton(), map).status().code(), StatusCode::kInvalidArgument);
  }
  // ApplyIkSolution refuses a solution of the wrong size.
  {
    Clip copy = clip.Copy();
    IkSolution s;
    s.local_rotations.resize(3);
    EXPECT_EQ(ApplyIkSolution(s, &copy).code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(ApplyIkSolution(s, nullptr).code(), StatusCode::kInvalidArgument);
  }
}

TEST(IkRig, TorsoJointsAreFreeLimbsAreAnalytic) {
  const IkRig rig = TestRig();
  EXPECT_EQ(rig.translation_joint(), tj::kHips);
  for (int j : {tj::kHips, tj::kSpine, tj::kChest, tj::kNeck, tj::kLCollar, tj::kRCollar}) {
    EXPECT_TRUE(rig.is_free(j)) << j;
  }
  // Limbs are solved in closed form; effectors and their children are fixed.
  for (int j : {tj::kHead, tj::kLShoulder, tj::kLElbow, tj::kLHand, tj::kLFinger, tj::kLHip,
                tj::kLKnee, tj::kLFoot, tj::kLToe}) {
    EXPECT_FALSE(rig.is_free(j)) << j;
  }
  EXPECT_EQ(rig.limb(0).root, tj::kLShoulder);
  EXPECT_EQ(rig.limb(0).middle, tj::kLElbow);
  EXPECT_EQ(rig.limb(0).end, tj::kLHand);
  EXPECT_EQ(rig.limb(3).tip, tj::kRToe);
  // Bones from the left ankle to the head: 42 + 42 + |(9,-5)| + 10 + 15 + 20 + 10.
  EXPECT_NEAR(rig.body_scale_units(), 84 + std::hypot(9.0, 5.0) + 55, 1e-12);
  EXPECT_EQ(rig.role(tj::kLCollar), JointRole::kClavicle);
  EXPECT_TRUE(rig.Fits(tj::TestHumanoidSkeleton()));
  EXPECT_FALSE(rig.Fits(testing::TwoBoneSkeleton()));
}

TEST(Ik, NoTargetsReturnsTheInputPose) {
  const Clip clip = StandingClip();
  auto s = SolveFrameIk(TestRig(), clip, 0, IkTargets{}, {}, {});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  for (int j = 0; j < clip.num_joints(); ++j) {
    EXPECT_EQ(s->local_rotations[j].coeffs(), clip.local_rotation(0, j).coeffs());
  }
  EXPECT_EQ(s->local_translation, clip.local_translation(0, tj::kHips));
  EXPECT_TRUE(s->report.converged);
}

TEST(Ik, IdentityEditLeavesThePoseUnchanged) {
  const Clip clip = StandingClip();
  const IkRig rig = TestRig();
  const IkTargets targets = CurrentTargets(rig, FramePositions(clip, 0));
  const JointLimits limits = DefaultJointLimits(clip.skeleton(), TestHumanoidMap());
  auto s = SolveFrameIk(rig, clip, 0, targets, limits, {});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  for (int j = 0; j < clip.num_joints(); ++j) {
    EXPECT_LT((s->local_rotations[j].coeffs() - clip.local_rotation(0, j).coeffs()).norm(), 1e-9)
        << clip.skeleton().name(j);
  }
  EXPECT_LT((s->local_translation - clip.local_translation(0, tj::kHips)).norm(), 1e-9);
  EXPECT_LT(s->report.max_target_error_units, 1e-9);
  EXPECT_LE(s->report.iterations, 1);
}

TEST(Ik, ReachesAHandTargetWithTheArm) {
  const Clip clip = StandingClip();
  const IkRig rig = TestRig();
  const std::vector<Eigen::Vector3d> p = FramePositions(clip, 0);
  IkTargets targets = CurrentTargets(rig, p);
  // 10 cm forward and 5 cm up: well within the arm's reach.
  const Eigen::Vector3d goal = p[tj::kLHand] + Eigen::Vector3d(0, 5, 10);
  targets[IkEffector::kLeftHand] = goal;
  auto s = SolveFrameIk(rig, clip, 0, targets, {}, {});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const Clip out = Applied(clip, *s);
  const std::vector<Eigen::Vector3d> q = FramePositions(out, 0);
  EXPECT_LT((q[tj::kLHand] - goal).norm(), kMillimetreCm);
  EXPECT_NEAR(s->report.max_target_error_units, (q[tj::kLHand] - goal).norm(), 1e-9);
  for (int j : {tj::kHips, tj::kHead, tj::kRHand, tj::kLFoot, tj::kLToe, tj::kRFoot, tj::kRToe}) {
    EXPECT_LT((q[j] - p[j]).norm(), kMillimetreCm) << clip.skeleton().name(j);
  }
  ExpectBoneLengthsKept(clip, out, 0, rig.translation_joint());
  // The arm did the work: its joints turned more than the clavicle.
  const double shoulder = s->rotation_deltas_rad[tj::kLShoulder].norm();
  const double elbow = s->rotation_deltas_rad[tj::kLElbow].norm();
  EXPECT_GT(shoulder + elbow, 0.1);
  EXPECT_LT(s->rotation_deltas_rad[tj::kLCollar].norm(), 0.5 * (shoulder + elbow));
  // Joints off every chain keep their rotation exactly.
  EXPECT_EQ(s->local_rotations[tj::kLFinger].coeffs(),
            clip.local_rotation(0, tj::kLFinger).coeffs());
  EXPECT_EQ(s->local_rotations[tj::kLHand].coeffs(), clip.local_rotation(0, tj::kLHand).coeffs());
  EXPECT_TRUE(s->report.converged);
}

TEST(Ik, PinnedFeetHoldWhileThePelvisLowers) {
  const Clip clip = StandingClip();
  const IkRig rig = TestRig();
  const std::vector<Eigen::Vector3d> p = FramePositions(clip, 0);
  IkTargets targets;
  PinFeet(rig, p, /*left=*/true, /*right=*/true, &targets);
  ASSERT_TRUE(targets[IkEffector::kLeftToe].has_value());
  const Eigen::Vector3d goal = p[tj::kHips] - Eigen::Vector3d(0, 5, 0);
  targets[IkEffector::kPelvis] = goal;
  auto s = SolveFrameIk(rig, clip, 0, targets, {}, {});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const Clip out = Applied(clip, *s);
  const std::vector<Eigen::Vector3d> q = FramePositions(out, 0);
  EXPECT_LT((q[tj::kHips] - goal).norm(), kMillimetreCm);
  for (int j : {tj::kLFoot, tj::kLToe, tj::kRFoot, tj::kRToe}) {
    EXPECT_LT((q[j] - p[j]).norm(), kMillimetreCm) << clip.skeleton().name(j);
  }
  EXPECT_LT(s->report.max_pin_error_units, kMillimetreCm);
  // The knees bend: the hip-ankle distance shrinks by about the drop.
  for (auto [hip, foot] : {std::pair{tj::kLHip, tj::kLFoot}, std::pair{tj::kRHip, tj::kRFoot}}) {
    const double before = (p[hip] - p[foot]).norm();
    const double after = (q[hip] - q[foot]).norm();
    EXPECT_LT(after, before - 4.0);
  }
  ExpectBoneLengthsKept(clip, out, 0, rig.translation_joint());
}

// A standing frame with both feet pinned and the pelvis held where it is:
// where the tests that bend the trunk or reach start.
struct PinnedStandingFrame {
  Clip clip;
  IkRig rig;
  std::vector<Eigen::Vector3d> p;  // the frame's joint positions
  IkTargets targets;
};
PinnedStandingFrame PinnedStanding() {
  Clip clip = StandingClip();
  IkRig rig = TestRig();
  std::vector<Eigen::Vector3d> p = FramePositions(clip, 0);
  IkTargets targets;
  PinFeet(rig, p, true, true, &targets);
  targets[IkEffector::kPelvis] = p[tj::kHips];
  return {std::move(clip), std::move(rig), std::move(p), std::move(targets)};
}

// The head swung forward by 0.2 rad about the pelvis, as a bow would.
Eigen::Vector3d BowedHead(const std::vector<Eigen::Vector3d>& p, double angle_rad) {
  return p[tj::kHips] +
         Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitX()) * (p[tj::kHead] - p[tj::kHips]);
}

TEST(Ik, AHeadTargetBendsTheSpineOverSeveralJoints) {
  auto [clip, rig, p, targets] = PinnedStanding();
  const Eigen::Vector3d goal = BowedHead(p, 0.2);  // ~11 cm forward
  targets[IkEffector::kHead] = goal;
  auto s = SolveFrameIk(rig, clip, 0, targets, {}, {});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const Clip out = Applied(clip, *s);
  const std::vector<Eigen::Vector3d> q = FramePositions(out, 0);
  EXPECT_LT((q[tj::kHead] - goal).norm(), kMillimetreCm);
  // Every joint from the pelvis to the neck bends forward (about +X), none
  // takes the whole bow.
  double total = 0.0;
  for (int j : {tj::kHips, tj::kSpine, tj::kChest, tj::kNeck}) {
    const double bend = s->rotation_deltas_rad[j].x();
    EXPECT_GT(bend, 0.01) << clip.skeleton().name(j);
    total += bend;
  }
  for (int j : {tj::kHips, tj::kSpine, tj::kChest, tj::kNeck}) {
    EXPECT_LT(s->rotation_deltas_rad[j].x(), 0.6 * total) << clip.skeleton().name(j);
  }
  // The feet stay and the legs counter the pelvis tilt.
  EXPECT_LT(s->report.max_pin_error_units, kMillimetreCm);
  EXPECT_GT(s->rotation_deltas_rad[tj::kLHip].norm(), 0.01);
  ExpectBoneLengthsKept(clip, out, 0, rig.translation_joint());
}

TEST(Ik, UnreachableTargetDegradesGracefully) {
  auto [clip, rig, p, targets] = PinnedStanding();
  targets[IkEffector::kHead] = p[tj::kHead];
  const Eigen::Vector3d goal = p[tj::kLShoulder] + Eigen::Vector3d(300, 0, 0);  // 3 m out
  targets[IkEffector::kLeftHand] = goal;
  auto s = SolveFrameIk(rig, clip, 0, targets, {}, {});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  for (const auto& r : s->local_rotations) EXPECT_TRUE(r.coeffs().allFinite());
  const std::vector<Eigen::Vector3d> q = FramePositions(Applied(clip, *s), 0);
  // Closest approach: the arm is straight, pointing at the goal.
  const double arm = 28.0 + 25.0;
  EXPECT_GT((q[tj::kLHand] - q[tj::kLShoulder]).norm(), 0.995 * arm);
  const Eigen::Vector3d to_goal = (goal - q[tj::kLShoulder]).normalized();
  EXPECT_GT((q[tj::kLHand] - q[tj::kLShoulder]).normalized().dot(to_goal), 0.99);
  EXPECT_LT((q[tj::kLHand] - goal).norm(), (p[tj::kLHand] - goal).norm() - 20.0);
  // The feet, 100 times stiffer than goals, hold to a centimetre.
  EXPECT_LT(s->report.max_pin_error_units, 10 * kMillimetreCm);
  EXPECT_GT(s->report.max_target_error_units, 100.0);
}

TEST(Ik, JointLimitsHoldSoftly) {
  auto [clip, rig, p, targets] = PinnedStanding();
  targets[IkEffector::kHead] = BowedHead(p, 0.3);
  auto free = SolveFrameIk(rig, clip, 0, targets, {}, {});
  ASSERT_TRUE(free.ok());
  // Lock the spine within 0.02 rad of its input.
  JointLimits limits;
  limits.joints.assign(clip.num_joints(), JointLimit{});
  JointLimit& spine = limits.joints[tj::kSpine];
  spine.enabled = true;
  const Eigen::Vector3d r_in = RotationVector(clip.local_rotation(0, tj::kSpine));
  spine.lower_rad = r_in.array() - 0.02;
  spine.upper_rad = r_in.array() + 0.02;
  IkOptions options;
  options.joint_limit_weight = 1e3;
  auto limited = SolveFrameIk(rig, clip, 0, targets, limits, options);
  ASSERT_TRUE(limited.ok());
  const double free_excess = LimitExcessRad(spine, free->local_rotations[tj::kSpine]);
  const double limited_excess = LimitExcessRad(spine, limited->local_rotations[tj::kSpine]);
  EXPECT_GT(free_excess, 0.05);
  EXPECT_LT(limited_excess, 0.2 * free_excess);
  // The other joints take over: the head still gets there.
  EXPECT_LT(limited->report.max_target_error_units, kMillimetreCm);
}

TEST(Ik, WarmStartFromTheAnswerConvergesAtOnce) {
  const Clip clip = StandingClip();
  const IkRig rig = TestRig();
  const std::vector<Eigen::Vector3d> p = FramePositions(clip, 0);
  IkTargets targets = CurrentTargets(rig, p);
  targets[IkEffector::kHead] = BowedHead(p, 0.15);  // an iterative torso solve
  auto first = SolveFrameIk(rig, clip, 0, targets, {}, {});
  ASSERT_TRUE(first.ok());
  auto again = SolveFrameIk(rig, clip, 0, targets, {}, {}, &*first);
  ASSERT_TRUE(again.ok());
  EXPECT_GT(first->report.iterations, 2);
  EXPECT_LE(again->report.iterations, 2);
  for (int j = 0; j < clip.num_joints(); ++j) {
    EXPECT_QUAT_NEAR(again->local_rotations[j], first->local_rotations[j], 1e-9);
  }
}

TEST(Ik, CancelledOrLateSolveStopsAtOnce) {
  const Clip clip = StandingClip();
  const IkRig rig = TestRig();
  IkTargets targets = CurrentTargets(rig, FramePositions(clip, 0));
  targets[IkEffector::kLeftHand] = Eigen::Vector3d(40, 140, 30);
  std::atomic<bool> cancel{true};
  IkOptions options;
  options.stop.cancel = &cancel;
  const auto start = std::chrono::steady_clock::now();
  auto s = SolveFrameIk(rig, clip, 0, targets, {}, options);
  const double elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(s.status().code(), StatusCode::kCancelled);
  EXPECT_LT(elapsed_ms, 5.0 * testing::kTimeScale);

  options.stop.cancel = nullptr;
  options.stop.deadline = std::chrono::steady_clock::now() - std::chrono::milliseconds(1);
  EXPECT_EQ(SolveFrameIk(rig, clip, 0, targets, {}, options).status().code(),
            StatusCode::kDeadlineExceeded);
}

TEST(Ik, ADeadlineStopsALongSolveEarly) {
  // An unreachable bow with tolerances no solve can meet: without the
  // deadline this runs all 1000 iterations (~15 ms).
  auto [clip, rig, p, targets] = PinnedStanding();
  targets[IkEffector::kHead] = p[tj::kHead] + Eigen::Vector3d(0, -80, 80);
  targets[IkEffector::kLeftHand] = p[tj::kLHand] + Eigen::Vector3d(0, 0, 150);
  IkOptions options;
  options.max_iterations = 1000;
  options.function_tolerance = 1e-300;
  options.parameter_tolerance = 1e-300;
  options.stop.deadline = std::chrono::steady_clock::now() + std::chrono::microseconds(200);
  const auto start = std::chrono::steady_clock::now();
  auto s = SolveFrameIk(rig, clip, 0, targets, {}, options);
  const double elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(s.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_LT(elapsed_ms, 5.0 * testing::kTimeScale);
}

TEST(Ik, SolutionAppliesToItsFrameOnly) {
  Clip clip = StandingClip(3);
  const IkRig rig = TestRig();
  const std::vector<Eigen::Vector3d> p = FramePositions(clip, 1);
  IkTargets targets;
  PinFeet(rig, p, true, true, &targets);
  targets[IkEffector::kPelvis] = p[tj::kHips] + Eigen::Vector3d(2, -4, 1);
  auto s = SolveFrameIk(rig, clip, 1, targets, {}, {});
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->frame, 1);
  const Clip before = clip.Copy();
  ASSERT_TRUE(ApplyIkSolution(*s, &clip).ok());
  EXPECT_LT((FramePositions(clip, 1)[tj::kHips] - *targets[IkEffector::kPelvis]).norm(),
            kMillimetreCm);
  for (int f : {0, 2}) {
    for (int j = 0; j < clip.num_joints(); ++j) {
      EXPECT_EQ(clip.local_rotation(f, j).coeffs(), before.local_rotation(f, j).coeffs());
    }
    EXPECT_EQ(clip.local_translation(f, tj::kHips), before.local_translation(f, tj::kHips));
  }
  // The pelvis is the translation joint: its goal is the offset (to within
  // the goal's stiffness, 0.1 mm).
  EXPECT_LT((s->world_offset_units - Eigen::Vector3d(2, -4, 1)).norm(), 0.01);
}

// ---------------------------------------------------------------------------
// A real Bandai-Namco frame: hands 10 cm out, pelvis 5 cm down, feet pinned.

TEST(IkBandai, ReachesEditedTargetsOnARealFrame) {
  CIRCUMPLEX_REQUIRE_DATA();
  auto clip = LoadBvhClip(testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const HumanoidMap map = testing::BandaiMap(clip->skeleton());
  auto rig = IkRig::Create(clip->skeleton(), map);
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  EXPECT_EQ(clip->skeleton().name(rig->translation_joint()), "Hips");
  EXPECT_FALSE(rig->is_free(0));  // joint_Root carries the trajectory
  const int frame = clip->num_frames() / 2;
  const std::vector<Eigen::Vector3d> p = FramePositions(*clip, frame);
  IkTargets targets;
  PinFeet(*rig, p, true, true, &targets);
  const Eigen::Vector3d up(0, 1, 0);  // Bandai-Namco files are Y up, in cm
  targets[IkEffector::kPelvis] = p[map[BodyPart::kPelvis]] - 5.0 * up;
  targets[IkEffector::kHead] = p[map[BodyPart::kHead]] - 5.0 * up;
  // Hands 10 cm away from the body's midline (outwards and forwards).
  for (auto [effector, part] : {std::pair{IkEffector::kLeftHand, BodyPart::kLeftHand},
                                std::pair{IkEffector::kRightHand, BodyPart::kRightHand}}) {
    Eigen::Vector3d out = p[map[part]] - p[map[BodyPart::kChest]];
    out[1] = 0.0;
    targets[effector] = p[map[part]] + 10.0 * out.normalized();
  }
  const JointLimits limits = DefaultJointLimits(clip->skeleton(), map);
  auto s = SolveFrameIk(*rig, *clip, frame, targets, limits, {});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const Clip out = Applied(*clip, *s);
  const std::vector<Eigen::Vector3d> q = FramePositions(out, frame);
  for (int e = 0; e < kNumIkEffectors; ++e) {
    const IkEffector effector = static_cast<IkEffector>(e);
    if (!targets[effector]) continue;
    EXPECT_LT((q[rig->effector_joint(effector)] - *targets[effector]).norm(), 0.1)  // 1 mm
        << IkEffectorName(effector);
  }
  ExpectBoneLengthsKept(*clip, out, frame, rig->translation_joint());
  EXPECT_LE(s->report.iterations, 20);
}

}  // namespace
}  // namespace circumplex
