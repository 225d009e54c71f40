// The BVH reader and writer on every real clip in the shared data: the
// Bandai-Namco set (6-channel joints, cm, 30 Hz) and CMU subject 131
// (3-channel joints under a 6-channel root, 120 Hz, CRLF and mixed line
// ends). Each clip must parse, build, and survive read -> write -> read with
// its hierarchy and layout unchanged and every channel value within 1e-4.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/motion/bvh.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::DataDir;
using testing::kAngleTolDeg;
using testing::ListBvh;

struct RoundTripReport {
  double max_value_error = 0.0;     // degrees or file units
  double max_rotation_error = 0.0;  // 1 - |dot| between quaternions
  bool layout_identical = true;
};

// read -> BuildClip -> ClipToRawBvh(hint) -> FormatBvh -> ParseBvh.
RoundTripReport RoundTrip(const std::string& path, bool with_hint) {
  RoundTripReport report;
  Result<RawBvh> raw = ReadBvhFile(path);
  EXPECT_TRUE(raw.ok()) << raw.status().ToString();
  if (!raw.ok()) return report;
  Result<Clip> clip = BuildClip(*raw);
  EXPECT_TRUE(clip.ok()) << clip.status().ToString();
  if (!clip.ok()) return report;
  const std::string text = FormatBvh(ClipToRawBvh(*clip, with_hint ? &*raw : nullptr));
  Result<RawBvh> back = ParseBvh(text, path + " (rewritten)");
  EXPECT_TRUE(back.ok()) << back.status().ToString();
  if (!back.ok()) return report;

  const Skeleton& a = raw->skeleton;
  const Skeleton& b = back->skeleton;
  report.layout_identical = a.num_joints() == b.num_joints() &&
                            raw->num_frames == back->num_frames &&
                            raw->frame_time_s == back->frame_time_s;
  for (int j = 0; report.layout_identical && j < a.num_joints(); ++j) {
    report.layout_identical =
        a.name(j) == b.name(j) && a.parent(j) == b.parent(j) && a.offset(j) == b.offset(j) &&
        a.joint(j).channels == b.joint(j).channels && a.joint(j).end_site == b.joint(j).end_site;
  }
  if (!report.layout_identical) return report;
  for (size_t i = 0; i < raw->values.size(); ++i) {
    report.max_value_error =
        std::max(report.max_value_error, std::abs(raw->values[i] - back->values[i]));
  }
  Result<Clip> clip_back = BuildClip(*back);
  EXPECT_TRUE(clip_back.ok());
  if (!clip_back.ok()) return report;
  for (size_t i = 0; i < clip->local_rotations().size(); ++i) {
    const double dot = std::abs(clip->local_rotations()[i].dot(clip_back->local_rotations()[i]));
    report.max_rotation_error = std::max(report.max_rotation_error, 1.0 - dot);
  }
  return report;
}

TEST(BvhRealClips, KnownCountsAndShapes) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::vector<std::string> bandai = ListBvh("bandai-namco-1/bvh");
  const std::vector<std::string> cmu = ListBvh("cmu-131");
  EXPECT_EQ(bandai.size(), 174u);
  EXPECT_EQ(cmu.size(), 3u);

  Result<Clip> walk = LoadBvhClip(DataDir() + "/cmu-131/131_01.bvh");
  ASSERT_TRUE(walk.ok()) << walk.status().ToString();
  EXPECT_EQ(walk->num_joints(), 31);
  EXPECT_EQ(walk->num_frames(), 994);
  EXPECT_NEAR(walk->frame_rate_hz(), 120.0, 0.01);
  EXPECT_EQ(walk->skeleton().name(0), "Hips");
  EXPECT_EQ(walk->skeleton().num_channels(), 6 + 30 * 3);
  EXPECT_EQ(walk->skeleton().num_translated_joints(), 1);
  // "Zrotation Yrotation Xrotation" on every CMU joint.
  const EulerOrder& order = walk->skeleton().euler_order(5);
  EXPECT_EQ(order.count, 3);
  EXPECT_EQ(order.axes[0], Axis::kZ);
  EXPECT_EQ(order.axes[1], Axis::kY);
  EXPECT_EQ(order.axes[2], Axis::kX);
  // The first value of the first frame is the root's Xposition.
  EXPECT_DOUBLE_EQ(walk->local_translation(0, 0).x(), 5.23);

  ASSERT_FALSE(bandai.empty());
  Result<RawBvh> bow = ReadBvhFile(bandai.front());
  ASSERT_TRUE(bow.ok()) << bow.status().ToString();
  EXPECT_NEAR(1.0 / bow->frame_time_s, 30.0, 0.01);
  for (int j = 0; j < bow->skeleton.num_joints(); ++j) {
    EXPECT_EQ(bow->skeleton.joint(j).channels.size(), 6u) << bow->skeleton.name(j);
  }
  // Bandai repeats each joint's offset in its position channels, so the
  // built translation of a joint at rest equals its offset.
  Result<Clip> bow_clip = BuildClip(*bow);
  ASSERT_TRUE(bow_clip.ok());
  const int spine = bow_clip->skeleton().FindJoint("Spine");
  ASSERT_GE(spine, 0);
  EXPECT_NEAR((bow_clip->local_translation(0, spine) - bow_clip->skeleton().offset(spine)).norm(),
              0.0, 1e-3);
}

TEST(BvhRealClips, EveryClipRoundTripsWithTheInputAsHint) {
  CIRCUMPLEX_REQUIRE_DATA();
  std::vector<std::string> paths = ListBvh("bandai-namco-1/bvh");
  for (const std::string& p : ListBvh("cmu-131")) paths.push_back(p);
  ASSERT_EQ(paths.size(), 177u);
  double worst = 0.0;
  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    const RoundTripReport r = RoundTrip(path, /*with_hint=*/true);
    EXPECT_TRUE(r.layout_identical);
    EXPECT_LE(r.max_value_error, kAngleTolDeg);
    EXPECT_LE(r.max_rotation_error, 1e-12);
    worst = std::max(worst, r.max_value_error);
  }
  std::ostringstream worst_text;
  worst_text << worst;
  RecordProperty("max_value_error", worst_text.str());
}

TEST(BvhRealClips, CmuClipsKeepTheirRotationsWithoutAHint) {
  CIRCUMPLEX_REQUIRE_DATA();
  for (const std::string& path : ListBvh("cmu-131")) {
    SCOPED_TRACE(path);
    const RoundTripReport r = RoundTrip(path, /*with_hint=*/false);
    EXPECT_TRUE(r.layout_identical);
    EXPECT_LE(r.max_rotation_error, 1e-12);
  }
}

}  // namespace
}  // namespace circumplex
