// Tests MapHumanoid and MeasureBody on every real clip: the 174 Bandai-Namco
// clips (cm, Y up, bones along +X at rest, a joint_Root above the hips) and
// the three CMU subject-131 clips (CMU units, one file rescaled to metres).
// Each clip must parse, map to the expected joints, keep its mapped bones
// rigid in world space, stand on a floor near y = 0 and be 1.4-2.1 m tall.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/humanoid.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::DataDir;
using testing::ListBvh;

// Bones are rigid in the files (translations repeat the offsets), so FK must
// reproduce every offset length up to rounding.
constexpr double kBoneRelTol = 1e-6;
constexpr double kFootNearFloorM = 0.05;
constexpr double kFloorNearZeroM = 0.10;
constexpr double kMinHeightM = 1.4;
constexpr double kMaxHeightM = 2.1;

struct Measured {
  HumanoidMap map;
  BodyMetrics metrics;
};

// Checks every bone from `ancestor` down to `joint` in every frame.
void ExpectRigidChain(const Clip& clip, const std::vector<Eigen::Vector3d>& world, int ancestor,
                      int joint, const std::string& what) {
  const Skeleton& s = clip.skeleton();
  const int n = clip.num_joints();
  ASSERT_NE(ancestor, joint) << what;
  for (int j = joint; j != ancestor; j = s.parent(j)) {
    ASSERT_GE(s.parent(j), 0) << what << ": not a chain";
    const double rest = s.bone_length(j);
    double worst = 0.0;
    for (int f = 0; f < clip.num_frames(); ++f) {
      const double d = (world[f * n + j] - world[f * n + s.parent(j)]).norm();
      worst = std::max(worst, std::abs(d - rest));
    }
    EXPECT_LE(worst, kBoneRelTol * std::max(rest, 1e-3)) << what << ", bone into " << s.name(j);
  }
}

// Loads, maps and measures one clip, checking what holds for every file.
Measured CheckClip(const std::string& path) {
  Measured out;
  SCOPED_TRACE(path);
  Result<Clip> clip = LoadBvhClip(path);
  EXPECT_TRUE(clip.ok()) << clip.status().ToString();
  if (!clip.ok()) return out;
  Result<HumanoidMap> map = MapHumanoid(clip->skeleton());
  EXPECT_TRUE(map.ok()) << map.status().ToString();
  if (!map.ok()) return out;
  out.map = *map;
  const std::vector<Eigen::Vector3d> world = WorldPositions(*clip);
  Result<BodyMetrics> metrics = MeasureBody(*clip, *map, world);
  EXPECT_TRUE(metrics.ok()) << metrics.status().ToString();
  if (!metrics.ok()) return out;
  out.metrics = *metrics;
  const BodyMetrics& m = out.metrics;

  EXPECT_EQ(m.up_axis, 1);
  EXPECT_EQ(m.up_sign, 1.0);
  EXPECT_GE(m.height_m, kMinHeightM);
  EXPECT_LE(m.height_m, kMaxHeightM);
  EXPECT_NEAR(m.floor_height_units * m.metres_per_unit, 0.0, kFloorNearZeroM);

  const HumanoidMap& hm = out.map;
  ExpectRigidChain(*clip, world, hm[BodyPart::kPelvis], hm[BodyPart::kHead], "pelvis..head");
  for (const auto& [a, b] : {std::pair{BodyPart::kLeftHip, BodyPart::kLeftKnee},
                             std::pair{BodyPart::kLeftKnee, BodyPart::kLeftFoot},
                             std::pair{BodyPart::kRightHip, BodyPart::kRightKnee},
                             std::pair{BodyPart::kRightKnee, BodyPart::kRightFoot},
                             std::pair{BodyPart::kLeftShoulder, BodyPart::kLeftElbow},
                             std::pair{BodyPart::kLeftElbow, BodyPart::kLeftHand},
                             std::pair{BodyPart::kRightShoulder, BodyPart::kRightElbow},
                             std::pair{BodyPart::kRightElbow, BodyPart::kRightHand}}) {
    ExpectRigidChain(*clip, world, hm[a], hm[b],
                     std::string(BodyPartName(a)) + ".." + BodyPartName(b));
  }

  // Some frame puts a foot down near the detected floor.
  const int n = clip->num_joints();
  double closest = INFINITY;
  for (int f = 0; f < clip->num_frames(); ++f) {
    for (BodyPart p :
         {BodyPart::kLeftFoot, BodyPart::kLeftToe, BodyPart::kRightFoot, BodyPart::kRightToe}) {
      if (hm[p] >= 0) {
        closest = std::min(closest, std::abs(m.HeightAboveFloor(world[f * n + hm[p]])));
      }
    }
  }
  EXPECT_LE(closest * m.metres_per_unit, kFootNearFloorM);
  return out;
}

void ExpectJoint(const Skeleton& s, const HumanoidMap& map, BodyPart p, const char* name) {
  ASSERT_GE(map[p], 0) << BodyPartName(p);
  EXPECT_EQ(s.name(map[p]), name) << BodyPartName(p);
}

TEST(RealClipsTest, EveryBandaiNamcoClip) {
  CIRCUMPLEX_REQUIRE_DATA();
  const auto start = std::chrono::steady_clock::now();
  const std::vector<std::string> paths = ListBvh("bandai-namco-1/bvh");
  ASSERT_EQ(paths.size(), 174u);
  double min_h = INFINITY, max_h = 0.0;
  for (const std::string& path : paths) {
    const Measured m = CheckClip(path);
    EXPECT_EQ(m.metrics.unit_name, "cm") << path;
    if (m.metrics.height_m > 0) {
      min_h = std::min(min_h, m.metrics.height_m);
      max_h = std::max(max_h, m.metrics.height_m);
    }
  }
  // Mapping: one skeleton layout throughout, so check names on the first.
  Result<RawBvh> raw = ReadBvhFile(paths.front());
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  Result<HumanoidMap> map = MapHumanoid(raw->skeleton);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  const Skeleton& s = raw->skeleton;
  ExpectJoint(s, *map, BodyPart::kPelvis, "Hips");
  ExpectJoint(s, *map, BodyPart::kChest, "Chest");
  ExpectJoint(s, *map, BodyPart::kNeck, "Neck");
  ExpectJoint(s, *map, BodyPart::kHead, "Head");
  ExpectJoint(s, *map, BodyPart::kLeftShoulder, "UpperArm_L");
  ExpectJoint(s, *map, BodyPart::kLeftElbow, "LowerArm_L");
  ExpectJoint(s, *map, BodyPart::kLeftHand, "Hand_L");
  ExpectJoint(s, *map, BodyPart::kRightShoulder, "UpperArm_R");
  ExpectJoint(s, *map, BodyPart::kRightHand, "Hand_R");
  ExpectJoint(s, *map, BodyPart::kLeftHip, "UpperLeg_L");
  ExpectJoint(s, *map, BodyPart::kLeftKnee, "LowerLeg_L");
  ExpectJoint(s, *map, BodyPart::kLeftFoot, "Foot_L");
  ExpectJoint(s, *map, BodyPart::kLeftToe, "Toes_L");
  ExpectJoint(s, *map, BodyPart::kRightToe, "Toes_R");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("bandai-namco: %zu clips, heights %.3f..%.3f m, %.1f s\n", paths.size(), min_h, max_h,
              seconds);
}

TEST(RealClipsTest, CmuClipsInTwoUnits) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string dir = DataDir() + "/cmu-131/";
  const Measured m1 = CheckClip(dir + "131_01.bvh");
  const Measured m2 = CheckClip(dir + "131_02.bvh");
  const Measured m3 = CheckClip(dir + "131_03_scaled_metres.bvh");
  EXPECT_EQ(m1.metrics.unit_name, "cmu");
  EXPECT_EQ(m2.metrics.unit_name, "cmu");
  EXPECT_EQ(m3.metrics.unit_name, "m");
  // Same subject, so the same height in metres whatever the file's unit.
  EXPECT_NEAR(m3.metrics.height_m / m1.metrics.height_m, 1.0, 0.03);
  EXPECT_NEAR(m2.metrics.height_m / m1.metrics.height_m, 1.0, 0.03);
  std::printf("cmu-131: heights %.3f, %.3f, %.3f m; floors %.3f, %.3f, %.3f m\n",
              m1.metrics.height_m, m2.metrics.height_m, m3.metrics.height_m,
              m1.metrics.floor_height_units * m1.metrics.metres_per_unit,
              m2.metrics.floor_height_units * m2.metrics.metres_per_unit,
              m3.metrics.floor_height_units * m3.metrics.metres_per_unit);

  Result<RawBvh> raw = ReadBvhFile(dir + "131_01.bvh");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  const Skeleton& s = raw->skeleton;
  Result<HumanoidMap> map = MapHumanoid(s);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  ExpectJoint(s, *map, BodyPart::kPelvis, "Hips");
  ExpectJoint(s, *map, BodyPart::kChest, "Chest2");
  ExpectJoint(s, *map, BodyPart::kNeck, "Neck");
  ExpectJoint(s, *map, BodyPart::kHead, "Head");
  ExpectJoint(s, *map, BodyPart::kLeftShoulder, "LeftShoulder");
  ExpectJoint(s, *map, BodyPart::kLeftElbow, "LeftElbow");
  ExpectJoint(s, *map, BodyPart::kLeftHand, "LeftWrist");
  ExpectJoint(s, *map, BodyPart::kRightHand, "RightWrist");
  ExpectJoint(s, *map, BodyPart::kLeftHip, "LeftHip");
  ExpectJoint(s, *map, BodyPart::kLeftKnee, "LeftKnee");
  ExpectJoint(s, *map, BodyPart::kLeftFoot, "LeftAnkle");
  ExpectJoint(s, *map, BodyPart::kLeftToe, "LeftToe");
  ExpectJoint(s, *map, BodyPart::kRightFoot, "RightAnkle");
}

}  // namespace
}  // namespace circumplex
