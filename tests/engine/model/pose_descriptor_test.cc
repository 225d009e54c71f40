// Tests engine/model/pose_descriptor.cc on constructed bodies (T-pose
// identities, invariance to facing, position, unit and up axis, crouch vs
// stand) and on real Bandai-Namco and CMU clips (skeletons with different
// rest poses give comparable descriptors).
#include "engine/model/pose_descriptor.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/model/pose_clusters.h"
#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/rotation.h"
#include "tests/engine/model/test_poses.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::BodyPositions;
using testing::Placement;
using testing::Posture;
using testing::TestMap;
using testing::TestMetrics;
using testing::ToWorld;

double AngleDeg(const Eigen::Quaterniond& q) { return QuaternionAngleRad(q) * 180.0 / M_PI; }

PoseDescriptor Describe(Posture posture, const Placement& at) {
  const std::vector<Eigen::Vector3d> world = ToWorld(BodyPositions(posture), at);
  auto d = ComputePoseDescriptor(world, TestMap(), TestMetrics(at));
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  return d.ok() ? *d : PoseDescriptor();
}

void ExpectSamePose(const PoseDescriptor& a, const PoseDescriptor& b, double tol) {
  EXPECT_NEAR(a.height, b.height, tol);
  for (int i = 0; i < kNumPoseBones; ++i) {
    EXPECT_QUAT_NEAR(a.bones[i], b.bones[i], tol) << GetPoseBoneInfo(static_cast<PoseBone>(i)).name;
  }
}

TEST(PoseDescriptorValidity, RefusesBadInput) {
  const Placement at;
  std::vector<Eigen::Vector3d> world = ToWorld(BodyPositions(Posture::kTPose), at);
  EXPECT_FALSE(ComputePoseDescriptor(Span<const Eigen::Vector3d>(world.data(), 12), TestMap(),
                                     TestMetrics(at))
                   .ok())
      << "right foot joint outside the span";
  BodyMetrics body = TestMetrics(at);
  body.height_units = 0.0;
  EXPECT_FALSE(ComputePoseDescriptor(world, TestMap(), body).ok());
  body = TestMetrics(at);
  body.up_axis = 3;
  EXPECT_FALSE(ComputePoseDescriptor(world, TestMap(), body).ok());
  HumanoidMap map = TestMap();
  map.joint[static_cast<int>(BodyPart::kHead)] = -1;
  EXPECT_FALSE(ComputePoseDescriptor(world, map, TestMetrics(at)).ok()) << "head is required";
  world[5].x() = std::nan("");
  auto nan = ComputePoseDescriptor(world, TestMap(), TestMetrics(at));
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.status().message().find("left_elbow"), std::string::npos) << nan.status().message();

  PoseDescriptor bad;
  EXPECT_TRUE(ValidatePoseDescriptor(bad).ok());
  bad.bones[3] = Eigen::Quaterniond(2, 0, 0, 0);
  EXPECT_FALSE(ValidatePoseDescriptor(bad).ok());
  bad = PoseDescriptor();
  bad.height = std::nan("");
  EXPECT_FALSE(ValidatePoseDescriptor(bad).ok());
}

TEST(PoseDescriptor, TPoseIsIdentityEverywhere) {
  const PoseDescriptor d = Describe(Posture::kTPose, Placement{});
  EXPECT_NEAR(d.height, 0.95 / testing::kTestHeightM, 1e-12);
  for (int b = 0; b < kNumPoseBones; ++b) {
    EXPECT_LT(AngleDeg(d.bones[b]), 1e-6) << GetPoseBoneInfo(static_cast<PoseBone>(b)).name;
  }
}

TEST(PoseDescriptor, BonesPointWhereTheBodyDoes) {
  const PoseDescriptor d = Describe(Posture::kArmsUp, Placement{});
  const PoseBoneInfo& arm = GetPoseBoneInfo(PoseBone::kLeftUpperArm);
  const Eigen::Vector3d dir = d.bones[static_cast<int>(PoseBone::kLeftUpperArm)] * arm.tpose_dir;
  // Heading frame (forward, left, up): the arm points up, slightly out.
  EXPECT_GT(dir.z(), 0.99);
  EXPECT_GT(dir.y(), 0.0);
  const Eigen::Vector3d right_arm = d.bones[static_cast<int>(PoseBone::kRightUpperArm)] *
                                    GetPoseBoneInfo(PoseBone::kRightUpperArm).tpose_dir;
  EXPECT_GT(right_arm.z(), 0.99);
  EXPECT_LT(right_arm.y(), 0.0);
  // Crouched thighs point forward.
  const PoseDescriptor c = Describe(Posture::kCrouch, Placement{});
  const Eigen::Vector3d thigh = c.bones[static_cast<int>(PoseBone::kLeftThigh)] *
                                GetPoseBoneInfo(PoseBone::kLeftThigh).tpose_dir;
  EXPECT_GT(thigh.x(), 0.95);
}

TEST(PoseDescriptor, InvariantToFacingPositionUnitAndUpAxis) {
  for (Posture posture : {Posture::kStandArmsDown, Posture::kCrouch, Posture::kArmsUp}) {
    const PoseDescriptor base = Describe(posture, Placement{});
    for (double yaw : {37.0, -120.0, 180.0}) {
      Placement at;
      at.yaw_deg = yaw;
      at.offset_m = Eigen::Vector3d(3.0, -2.0, 0.0);
      ExpectSamePose(base, Describe(posture, at), 1e-12);
    }
    Placement cm_z_up;
    cm_z_up.units_per_m = 100.0;
    cm_z_up.z_up = true;
    cm_z_up.yaw_deg = 71.0;
    cm_z_up.offset_m = Eigen::Vector3d(0.5, 0.5, 0.3);  // floor raised too
    ExpectSamePose(base, Describe(posture, cm_z_up), 1e-12);
  }
}

TEST(PoseDescriptor, CrouchDiffersFromStand) {
  const PoseDescriptor stand = Describe(Posture::kStandArmsDown, Placement{});
  const PoseDescriptor crouch = Describe(Posture::kCrouch, Placement{});
  EXPECT_GT(stand.height - crouch.height, 0.2);
  EXPECT_GT(AngleDeg(stand.bones[static_cast<int>(PoseBone::kLeftThigh)].inverse() *
                     crouch.bones[static_cast<int>(PoseBone::kLeftThigh)]),
            60.0);
  Placement turned;
  turned.yaw_deg = 90.0;
  const double same = PoseDistance(stand, Describe(Posture::kStandArmsDown, turned));
  const double different = PoseDistance(stand, crouch);
  EXPECT_LT(same, 1e-12);
  EXPECT_GT(different, 0.5);
  // Leaning the whole body (a rotation about a horizontal axis) is a pose
  // change, unlike turning.
  std::vector<Eigen::Vector3d> leaned = BodyPositions(Posture::kStandArmsDown);
  const Eigen::AngleAxisd lean(0.5, Eigen::Vector3d::UnitY());
  for (Eigen::Vector3d& p : leaned) p = lean * p;
  auto d = ComputePoseDescriptor(ToWorld(leaned, Placement{}), TestMap(), TestMetrics(Placement{}));
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(AngleDeg(d->bones[static_cast<int>(PoseBone::kSpine)]), 0.5 * 180 / M_PI, 1e-9);
}

TEST(PoseDescriptor, DegenerateGeometryStaysValid) {
  std::vector<Eigen::Vector3d> body = BodyPositions(Posture::kStandArmsDown);
  body[6] = body[5];  // left hand on the elbow: zero-length forearm
  // Hips stacked vertically: the heading falls back to the shoulders.
  body[13] = body[10] + Eigen::Vector3d(0, 0, -0.01);
  auto ra = ComputePoseDescriptor(ToWorld(body, Placement{}), TestMap(), TestMetrics(Placement{}));
  ASSERT_TRUE(ra.ok()) << ra.status().ToString();
  const PoseDescriptor& a = *ra;
  EXPECT_TRUE(ValidatePoseDescriptor(a).ok());
  EXPECT_LT(AngleDeg(a.bones[static_cast<int>(PoseBone::kLeftForearm)]), 1e-12);
  Placement turned;
  turned.yaw_deg = 55.0;
  auto rb = ComputePoseDescriptor(ToWorld(body, turned), TestMap(), TestMetrics(turned));
  ASSERT_TRUE(rb.ok()) << rb.status().ToString();
  const PoseDescriptor& b = *rb;
  ExpectSamePose(a, b, 1e-9);
}

TEST(PoseDescriptor, BatchMatchesSingleFrames) {
  std::vector<Eigen::Vector3d> frames;
  std::vector<PoseDescriptor> singles;
  const Placement at;
  for (int f = 0; f < 5; ++f) {
    const Posture posture = f % 2 ? Posture::kCrouch : Posture::kArmsUp;
    Placement here = at;
    here.yaw_deg = 20.0 * f;
    const std::vector<Eigen::Vector3d> w = ToWorld(BodyPositions(posture), here);
    frames.insert(frames.end(), w.begin(), w.end());
    singles.push_back(Describe(posture, here));
  }
  auto batch = ComputePoseDescriptors(frames, testing::kTestJoints, TestMap(), TestMetrics(at), 2);
  ASSERT_TRUE(batch.ok()) << batch.status().ToString();
  ASSERT_EQ(batch->size(), 3u);
  ExpectSamePose((*batch)[1], singles[2], 1e-12);
  ExpectSamePose((*batch)[2], singles[4], 1e-12);
  frames.pop_back();
  const int joints = testing::kTestJoints;
  EXPECT_FALSE(ComputePoseDescriptors(frames, joints, TestMap(), TestMetrics(at)).ok());
  EXPECT_FALSE(ComputePoseDescriptors(frames, joints, TestMap(), TestMetrics(at), 0).ok());
}

// ---------------------------------------------------------------------------
// Real clips.

struct RealPoses {
  std::vector<PoseDescriptor> poses;
  double max_spine_deg = 0.0;
  double median_height = 0.0;
};

RealPoses DescribeClip(const std::string& path) {
  RealPoses out;
  auto clip = LoadBvhClip(path);
  EXPECT_TRUE(clip.ok()) << path << ": " << clip.status().ToString();
  if (!clip.ok()) return out;
  auto map = MapHumanoid(clip->skeleton());
  EXPECT_TRUE(map.ok()) << map.status().ToString();
  if (!map.ok()) return out;
  const std::vector<Eigen::Vector3d> world = WorldPositions(*clip);
  auto body = MeasureBody(*clip, *map, world);
  EXPECT_TRUE(body.ok()) << body.status().ToString();
  if (!body.ok()) return out;
  auto poses = ComputePoseDescriptors(world, clip->num_joints(), *map, *body);
  EXPECT_TRUE(poses.ok()) << poses.status().ToString();
  if (!poses.ok()) return out;
  out.poses = std::move(poses).value();
  std::vector<double> heights;
  for (const PoseDescriptor& p : out.poses) {
    EXPECT_TRUE(ValidatePoseDescriptor(p).ok());
    heights.push_back(p.height);
    out.max_spine_deg = std::max(out.max_spine_deg, AngleDeg(p.bones[0]));
  }
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  out.median_height = heights[heights.size() / 2];
  return out;
}

TEST(PoseDescriptorRealData, BowBendsTheSpineWalkDoesNot) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string dir = testing::DataDir() + "/bandai-namco-1/bvh/";
  const RealPoses bow = DescribeClip(dir + "dataset-1_bow_normal_001.bvh");
  const RealPoses walk = DescribeClip(dir + "dataset-1_walk_normal_001.bvh");
  ASSERT_FALSE(bow.poses.empty());
  ASSERT_FALSE(walk.poses.empty());
  // Bandai bones point along +X at rest, yet a standing frame reads as
  // upright legs and a pelvis about half a body height up.
  EXPECT_GT(walk.median_height, 0.4);
  EXPECT_LT(walk.median_height, 0.65);
  EXPECT_GT(bow.max_spine_deg, 25.0);
  EXPECT_LT(walk.max_spine_deg, 15.0);
  std::cout << "bow max spine " << bow.max_spine_deg << " deg, walk max spine "
            << walk.max_spine_deg << " deg, walk median pelvis height " << walk.median_height
            << " body heights\n";
}

// Mean heading-frame direction of a bone over a clip's frames.
Eigen::Vector3d MeanDirection(const RealPoses& clip, PoseBone bone) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const PoseDescriptor& p : clip.poses) {
    sum += p.bones[static_cast<int>(bone)] * GetPoseBoneInfo(bone).tpose_dir;
  }
  return sum.normalized();
}

TEST(PoseDescriptorRealData, CmuAndBandaiWalksAgreeDespiteDifferentSkeletons) {
  CIRCUMPLEX_REQUIRE_DATA();
  // Different skeletons, rest poses (Bandai bones along +X), units and
  // rates; both clips are walks, so the trunk and legs must point the same
  // way on average in the heading frame. Local joint quaternions could not
  // show this.
  const RealPoses cmu = DescribeClip(testing::DataDir() + "/cmu-131/131_01.bvh");
  const RealPoses bandai =
      DescribeClip(testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh");
  ASSERT_FALSE(cmu.poses.empty());
  ASSERT_FALSE(bandai.poses.empty());
  EXPECT_GT(cmu.median_height, 0.4);
  EXPECT_LT(cmu.median_height, 0.65);
  for (PoseBone bone :
       {PoseBone::kSpine, PoseBone::kNeck, PoseBone::kShoulderLine, PoseBone::kLeftThigh,
        PoseBone::kLeftShin, PoseBone::kRightThigh, PoseBone::kRightShin}) {
    const Eigen::Vector3d a = MeanDirection(cmu, bone);
    const Eigen::Vector3d b = MeanDirection(bandai, bone);
    const double deg = std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / M_PI;
    EXPECT_LT(deg, 25.0) << GetPoseBoneInfo(bone).name << ": cmu " << a.transpose() << " bandai "
                         << b.transpose();
    // And both near the T-pose direction (upright trunk, legs under the body).
    EXPECT_GT(a.dot(GetPoseBoneInfo(bone).tpose_dir), 0.8) << GetPoseBoneInfo(bone).name;
    EXPECT_GT(b.dot(GetPoseBoneInfo(bone).tpose_dir), 0.8) << GetPoseBoneInfo(bone).name;
  }
  // Arms hang in both walks: far from the T-pose, pointing down.
  EXPECT_LT(MeanDirection(cmu, PoseBone::kLeftUpperArm).z(), -0.7);
  EXPECT_LT(MeanDirection(bandai, PoseBone::kLeftUpperArm).z(), -0.7);
}

}  // namespace
}  // namespace circumplex
