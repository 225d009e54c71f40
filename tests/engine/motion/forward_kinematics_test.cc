#include "engine/motion/forward_kinematics.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/motion/rotation.h"
#include "tests/engine/motion/test_clips.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

Eigen::Quaterniond AboutZ(double deg) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
}

TEST(ForwardKinematics, TwoBoneChain) {
  // Frame 0: identity -> a at (1,0,0), b at (1,2,0).
  // Frame 1: root moved to (5,0,0) and rotated 90 deg about Z; a rotated a
  // further 90 deg: a = root + Rz90 (1,0,0) = (5,1,0);
  // b = a + Rz180 (0,2,0) = (5,-1,0).
  std::vector<Eigen::Quaterniond> rot = {Eigen::Quaterniond::Identity(),
                                         Eigen::Quaterniond::Identity(),
                                         Eigen::Quaterniond::Identity(),
                                         AboutZ(90),
                                         AboutZ(90),
                                         Eigen::Quaterniond::Identity()};
  std::vector<Eigen::Vector3d> tr = {Eigen::Vector3d::Zero(), Eigen::Vector3d(5, 0, 0)};
  auto clip = Clip::Create(testing::TwoBoneSkeleton(), 1.0 / 30, 2, rot, tr);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const std::vector<Eigen::Vector3d> p = WorldPositions(*clip);
  ASSERT_EQ(p.size(), 6u);
  EXPECT_TRUE(p[0].isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(p[1].isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  EXPECT_TRUE(p[2].isApprox(Eigen::Vector3d(1, 2, 0), 1e-12));
  EXPECT_TRUE(p[3].isApprox(Eigen::Vector3d(5, 0, 0), 1e-12));
  EXPECT_TRUE(p[4].isApprox(Eigen::Vector3d(5, 1, 0), 1e-12));
  EXPECT_TRUE(p[5].isApprox(Eigen::Vector3d(5, -1, 0), 1e-12));

  std::vector<Eigen::Vector3d> pos(3);
  std::vector<Eigen::Quaterniond> world(3);
  ComputeFramePose(*clip, 1, pos, world);
  EXPECT_QUAT_NEAR(world[2], AboutZ(180), 1e-12);
  EXPECT_TRUE(pos[2].isApprox(p[5], 1e-12));
  ComputeFramePose(*clip, 1, pos, {});  // rotations skipped
  EXPECT_TRUE(pos[2].isApprox(p[5], 1e-12));
}

TEST(ForwardKinematics, BoneLengthsAreKeptUnderRandomRotations) {
  const int frames = 50;
  std::vector<Eigen::Quaterniond> rot;
  std::vector<Eigen::Vector3d> tr;
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < 3; ++j) rot.push_back(Eigen::Quaterniond::UnitRandom());
    tr.push_back(Eigen::Vector3d::Random() * 10);
  }
  auto clip = Clip::Create(testing::TwoBoneSkeleton(), 0.01, frames, rot, tr);
  ASSERT_TRUE(clip.ok());
  const auto p = WorldPositions(*clip);
  for (int f = 0; f < frames; ++f) {
    EXPECT_NEAR((p[f * 3 + 1] - p[f * 3]).norm(), 1.0, 1e-12);
    EXPECT_NEAR((p[f * 3 + 2] - p[f * 3 + 1]).norm(), 2.0, 1e-12);
  }
}

}  // namespace
}  // namespace circumplex
