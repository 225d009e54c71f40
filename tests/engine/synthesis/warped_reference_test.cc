// A clip through one tempo after another, frame by frame: the frames of
// ApplyTimeWarp applied warp after warp, to the bit, without the clips.
#include "engine/synthesis/warped_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/synthesis/time_warp.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

Clip Sample() {
  Result<Clip> clip = LoadBvhClip(testing::SourceDir() + "/samples/131_01.bvh");
  EXPECT_TRUE(clip.ok()) << clip.status().ToString();
  return std::move(*clip);
}

// Every frame of `reference`, read in the order `frames` gives, equals the
// clip's, rotations and translations, bit for bit.
void ExpectFramesOf(const Clip& expected, WarpedReference* reference,
                    const std::vector<int>& frames) {
  ASSERT_EQ(reference->num_frames(), expected.num_frames());
  const int joints = expected.num_joints();
  const int slots = expected.skeleton().num_translated_joints();
  for (const int f : frames) {
    const Eigen::Quaterniond* r = reference->rotations(f);
    const Eigen::Vector3d* t = reference->translations(f);
    for (int j = 0; j < joints; ++j) {
      ASSERT_TRUE(r[j].coeffs() == expected.local_rotation(f, j).coeffs())
          << "frame " << f << " joint " << j;
    }
    for (int s = 0; s < slots; ++s) {
      ASSERT_TRUE(t[s] == expected.translations()[static_cast<size_t>(f) * slots + s])
          << "frame " << f << " slot " << s;
    }
  }
}

std::vector<int> InOrder(int n) {
  std::vector<int> frames(n);
  for (int f = 0; f < n; ++f) frames[f] = f;
  return frames;
}

TEST(WarpedReference, WarpAfterWarpIsApplyTimeWarpAfterApplyTimeWarp) {
  const Clip clip = Sample();
  WarpedReference reference(clip);
  EXPECT_TRUE(reference.IsIdentity());
  ExpectFramesOf(clip, &reference, {0, 5, 3, clip.num_frames() - 1});
  ASSERT_TRUE(reference.AddTempo(1.0).ok());
  EXPECT_TRUE(reference.IsIdentity()) << "tempo 1 adds no warp";

  Clip expected = clip.Copy();
  for (const double tempo : {0.8, 1.3, 0.93}) {
    SCOPED_TRACE("then tempo " + std::to_string(tempo));
    ASSERT_TRUE(reference.AddTempo(tempo).ok());
    Result<Clip> warped = ApplyTimeWarp(expected, *TimeWarp::Uniform(tempo));
    ASSERT_TRUE(warped.ok());
    expected = std::move(*warped);
    EXPECT_FALSE(reference.IsIdentity());
    EXPECT_EQ(reference.frame_time_s(), clip.frame_time_s());
    ExpectFramesOf(expected, &reference, InOrder(expected.num_frames()));
    // Backwards and jumping about: the same frames, made again.
    std::vector<int> scattered;
    for (int f = expected.num_frames() - 1; f >= 0; f -= 7) scattered.push_back(f);
    for (int f = 1; f < expected.num_frames(); f += 97) scattered.push_back(f);
    ExpectFramesOf(expected, &reference, scattered);
  }

  // A warped frame's forward kinematics is the warped clip's.
  const int f = expected.num_frames() / 2;
  std::vector<Eigen::Vector3d> positions(clip.num_joints());
  std::vector<Eigen::Quaterniond> rotations(clip.num_joints());
  const Eigen::Quaterniond* local = reference.rotations(f);
  const Eigen::Vector3d* translations = reference.translations(f);
  ComputePose(clip.skeleton(), local, translations, Span<Eigen::Vector3d>(positions),
              Span<Eigen::Quaterniond>(rotations));
  const std::vector<Eigen::Vector3d> world = WorldPositions(expected);
  for (int j = 0; j < clip.num_joints(); ++j) {
    ASSERT_TRUE(positions[j] == world[static_cast<size_t>(f) * clip.num_joints() + j])
        << "joint " << j;
  }
}

TEST(WarpedReference, RefusesATempoTimeWarpRefuses) {
  const Clip clip = Sample();
  WarpedReference reference(clip);
  EXPECT_FALSE(reference.AddTempo(0.0).ok());
  EXPECT_FALSE(reference.AddTempo(-1.0).ok());
  EXPECT_FALSE(reference.AddTempo(std::nan("")).ok());
  EXPECT_TRUE(reference.IsIdentity());
  // More frames than ApplyTimeWarp would make.
  const Status slow = reference.AddTempo(1e-9);
  EXPECT_FALSE(slow.ok());
  EXPECT_TRUE(reference.IsIdentity());
  EXPECT_EQ(reference.num_frames(), clip.num_frames());
}

}  // namespace
}  // namespace circumplex
