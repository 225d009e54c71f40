// Tests of engine/motion/bvh_writer.cc: the text it writes, read -> write ->
// read round trips on constructed files (every Euler order, partial orders,
// position-only joints, angles past +-180), the Euler-branch hint rules, and
// the atomic file write. Real clips are in bvh_real_clips_test.cc.
#include <dirent.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "engine/motion/bvh.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::kAngleTolDeg;

#define EXPECT_CONTAINS(haystack, needle)                          \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "text \"" << (haystack) << "\"\n  does not contain \"" << (needle) << "\""

RawBvh ParseOrDie(const std::string& text) {
  Result<RawBvh> raw = ParseBvh(text, "test");
  EXPECT_TRUE(raw.ok()) << raw.status().ToString() << "\n" << text;
  if (!raw.ok()) {
    return ParseBvh("HIERARCHY\nROOT x\n{ OFFSET 0 0 0 }\nMOTION Frames: 0 Frame Time: 1",
                    "fallback")
        .value();
  }
  return std::move(raw).value();
}

// Hierarchy, names, offsets, End Sites and channel layouts are identical.
void ExpectSameSkeleton(const Skeleton& a, const Skeleton& b) {
  ASSERT_EQ(a.num_joints(), b.num_joints());
  for (int j = 0; j < a.num_joints(); ++j) {
    SCOPED_TRACE(a.name(j));
    EXPECT_EQ(a.name(j), b.name(j));
    EXPECT_EQ(a.parent(j), b.parent(j));
    EXPECT_EQ(a.offset(j), b.offset(j));  // written in shortest round-trip form
    EXPECT_EQ(a.joint(j).channels, b.joint(j).channels);
    ASSERT_EQ(a.joint(j).end_site.has_value(), b.joint(j).end_site.has_value());
    if (a.joint(j).end_site) {
      EXPECT_EQ(*a.joint(j).end_site, *b.joint(j).end_site);
    }
  }
}

// Largest |a - b| over the channel values of two same-shaped RawBvh.
double MaxValueDifference(const RawBvh& a, const RawBvh& b) {
  EXPECT_EQ(a.values.size(), b.values.size());
  double worst = 0.0;
  for (size_t i = 0; i < a.values.size() && i < b.values.size(); ++i) {
    worst = std::max(worst, std::abs(a.values[i] - b.values[i]));
  }
  return worst;
}

// read -> BuildClip -> ClipToRawBvh(hint = what was read) -> text -> read.
RawBvh RoundTrip(const RawBvh& raw, bool with_hint = true) {
  Result<Clip> clip = BuildClip(raw);
  EXPECT_TRUE(clip.ok()) << clip.status().ToString();
  if (!clip.ok()) return raw;
  return ParseOrDie(FormatBvh(ClipToRawBvh(*clip, with_hint ? &raw : nullptr)));
}

// One joint per channel layout under test, values chosen to stress the
// Euler decomposition: angles past +-180, a middle angle near 90, negative
// zero and plain values.
std::string LayoutsFile() {
  const char* kLayouts[] = {
      "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
      "3 Xrotation Yrotation Zrotation",
      "3 Xrotation Zrotation Yrotation",
      "3 Yrotation Xrotation Zrotation",
      "3 Yrotation Zrotation Xrotation",
      "3 Zrotation Yrotation Xrotation",
      "3 Zrotation Xrotation Yrotation",
      "2 Yrotation Xrotation",
      "1 Zrotation",
      "3 Yposition Zposition Xposition",
      "0",
      "6 Zrotation Xposition Yrotation Yposition Xrotation Zposition",
  };
  std::string text =
      "HIERARCHY\nROOT J0\n{\n\tOFFSET 0.1 0.2 0.3\n\tCHANNELS " + std::string(kLayouts[0]) + "\n";
  int channels = 6;
  const int n = sizeof(kLayouts) / sizeof(kLayouts[0]);
  for (int j = 1; j < n; ++j) {
    text += "JOINT J" + std::to_string(j) + "\n{\nOFFSET " + std::to_string(j) + " -1.25 1e-3\n" +
            "CHANNELS " + kLayouts[j] + "\n";
    channels += kLayouts[j][0] - '0';
    if (j % 4 == 0) text += "End Site\n{\nOFFSET 0 2.5 0\n}\n}\n";  // leaf: close
  }
  for (int j = 1; j < n; ++j) {
    if (j % 4 != 0) text += "}\n";
  }
  text += "}\nMOTION\nFrames: 4\nFrame Time: 0.0083333\n";
  const double kRows[4][4] = {
      {10, 20, 30, 40}, {-170, 89.5, 200, -0.0}, {359, -45, 725.5, 12.25}, {0, 0, 0, 0}};
  for (const auto& row : kRows) {
    for (int c = 0; c < channels; ++c) {
      // Channel c takes column c % 4, so each layout sees middle angles
      // past 90 (200, 725.5) as well as near it (89.5).
      std::ostringstream v;
      v << row[c % 4];
      text += v.str() + (c + 1 == channels ? "\n" : " ");
    }
  }
  return text;
}

TEST(BvhWriter, WritesTabIndentedHierarchyAndMotion) {
  const RawBvh raw = ParseOrDie(
      "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\n"
      "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "JOINT Spine\n{\nOFFSET 0 10.5 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
      "End Site\n{\nOFFSET 0 5 0\n}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n"
      "1 2 3 10 20 30 3.14159265358979 5 6\n");
  const std::string text = FormatBvh(raw, 4);
  const std::string expected =
      "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n"
      "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "\tJOINT Spine\n\t{\n\t\tOFFSET 0 10.5 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
      "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 5 0\n\t\t}\n\t}\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.0333333\n"
      "1 2 3 10 20 30 3.142 5 6\n";
  EXPECT_EQ(text, expected);
}

TEST(BvhWriter, FrameTimeAndOffsetsRoundTripExactly) {
  RawBvh raw = ParseOrDie(
      "HIERARCHY\nROOT A\n{\nOFFSET 0.1 -2.4999999999999996 1e-300\nCHANNELS 0\n}\n"
      "MOTION\nFrames: 0\nFrame Time: 1\n");
  raw.frame_time_s = 1.0 / 120.0;
  const RawBvh back = ParseOrDie(FormatBvh(raw));
  EXPECT_EQ(back.frame_time_s, 1.0 / 120.0);
  ExpectSameSkeleton(raw.skeleton, back.skeleton);
}

TEST(BvhWriter, ZeroOneTwoAndManyFramesRoundTrip) {
  const std::string head =
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 4 Yposition Zrotation Xrotation Yrotation\n"
      "}\nMOTION\n";
  for (int frames : {0, 1, 2, 300}) {
    SCOPED_TRACE(frames);
    std::string text = head + "Frames: " + std::to_string(frames) + "\nFrame Time: 0.04\n";
    for (int f = 0; f < frames; ++f) {
      text += std::to_string(f * 0.5) + " " + std::to_string(std::sin(f * 0.1) * 170) + " " +
              std::to_string(std::cos(f * 0.07) * 80) + " " + std::to_string(f * 3.0 - 400) + "\n";
    }
    const RawBvh raw = ParseOrDie(text);
    const RawBvh back = RoundTrip(raw);
    EXPECT_EQ(back.num_frames, frames);
    EXPECT_LE(MaxValueDifference(raw, back), kAngleTolDeg);
  }
}

TEST(BvhWriter, EveryChannelLayoutRoundTripsWithinTolerance) {
  const RawBvh raw = ParseOrDie(LayoutsFile());
  ASSERT_EQ(raw.skeleton.num_joints(), 12);
  const RawBvh back = RoundTrip(raw);
  ExpectSameSkeleton(raw.skeleton, back.skeleton);
  EXPECT_EQ(back.num_frames, raw.num_frames);
  EXPECT_EQ(back.frame_time_s, raw.frame_time_s);
  EXPECT_LE(MaxValueDifference(raw, back), kAngleTolDeg);
}

TEST(BvhWriter, PartialEulerOrdersPastNinetyDegreesRoundTrip) {
  // Ry(30) Rx(150) is not Ry(210) Rx(30): a 1- or 2-axis joint has no second
  // Euler solution, so the writer must keep the one whose dropped angle is
  // zero. (Depends on QuaternionToEuler's handling of partial orders.)
  const RawBvh raw = ParseOrDie(
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 2 Yrotation Xrotation\n"
      "JOINT B\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n}\n}\n"
      "MOTION\nFrames: 3\nFrame Time: 0.1\n30 150 181\n30 -120 -270\n200 100 540\n");
  for (bool with_hint : {true, false}) {
    SCOPED_TRACE(with_hint ? "hint" : "no hint");
    const RawBvh back = RoundTrip(raw, with_hint);
    Result<Clip> a = BuildClip(raw);
    Result<Clip> b = BuildClip(back);
    ASSERT_TRUE(a.ok() && b.ok());
    for (int f = 0; f < 3; ++f) {
      for (int j = 0; j < 2; ++j) {
        EXPECT_QUAT_NEAR(a->local_rotation(f, j), b->local_rotation(f, j), 1e-12)
            << "frame " << f << " joint " << j;
      }
    }
    if (with_hint) {
      EXPECT_LE(MaxValueDifference(raw, back), kAngleTolDeg);
    }
  }
}

TEST(BvhWriter, WithoutHintRotationsSurviveAndCurvesStayContinuous) {
  // Z sweeps through 180 degrees; the nearest-to-previous rule must keep
  // going (185, 190) rather than jump to -175.
  const RawBvh raw = ParseOrDie(
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\n"
      "MOTION\nFrames: 5\nFrame Time: 0.1\n"
      "170 10 5\n175 10 5\n180 10 5\n185 10 5\n190 10 5\n");
  const RawBvh back = RoundTrip(raw, /*with_hint=*/false);
  EXPECT_LE(MaxValueDifference(raw, back), kAngleTolDeg);

  // A first frame far from zero comes back as an equivalent rotation on the
  // branch nearest zero.
  const RawBvh wrapped = ParseOrDie(
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.1\n370 -10 725\n");
  const RawBvh near_zero = RoundTrip(wrapped, false);
  ASSERT_EQ(near_zero.values.size(), 3u);
  EXPECT_NEAR(near_zero.values[0], 10, kAngleTolDeg);
  EXPECT_NEAR(near_zero.values[1], -10, kAngleTolDeg);
  EXPECT_NEAR(near_zero.values[2], 5, kAngleTolDeg);
  // With the hint the file's own wraps come back.
  const RawBvh as_read = RoundTrip(wrapped, true);
  EXPECT_LE(MaxValueDifference(wrapped, as_read), kAngleTolDeg);
}

TEST(BvhWriter, HintPastItsEndAndMismatchedHints) {
  const std::string head =
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\n"
      "MOTION\n";
  const RawBvh three = ParseOrDie(head +
                                  "Frames: 3\nFrame Time: 0.1\n"
                                  "400 10 0\n401 10 0\n402 10 0\n");
  const RawBvh one = ParseOrDie(head + "Frames: 1\nFrame Time: 0.1\n400 10 0\n");
  Result<Clip> clip = BuildClip(three);
  ASSERT_TRUE(clip.ok());
  // A one-frame hint serves every later frame: all stay near 400.
  const RawBvh short_hint = ClipToRawBvh(*clip, &one);
  ASSERT_EQ(short_hint.values.size(), 9u);
  EXPECT_NEAR(short_hint.values[3], 401, kAngleTolDeg);
  EXPECT_NEAR(short_hint.values[6], 402, kAngleTolDeg);

  // A hint with another layout is ignored: same as no hint.
  const RawBvh other = ParseOrDie(
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.1\n400 10 0\n");
  const RawBvh ignored = ClipToRawBvh(*clip, &other);
  const RawBvh none = ClipToRawBvh(*clip, nullptr);
  EXPECT_EQ(ignored.values, none.values);
  EXPECT_NEAR(none.values[0], 40, kAngleTolDeg);
  // An empty hint is ignored too.
  RawBvh empty = one;
  empty.num_frames = 0;
  empty.values.clear();
  EXPECT_EQ(ClipToRawBvh(*clip, &empty).values, none.values);
}

TEST(BvhWriter, EditedRotationsAreWrittenFaithfully) {
  const RawBvh raw = ParseOrDie(LayoutsFile());
  Result<Clip> clip = BuildClip(raw);
  ASSERT_TRUE(clip.ok());
  // Turn the 3-axis joints by 30 degrees about an oblique axis and check the
  // written angles rebuild the edited rotations.
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()));
  for (int f = 0; f < clip->num_frames(); ++f) {
    for (int j = 0; j < clip->num_joints(); ++j) {
      if (clip->skeleton().euler_order(j).count == 3) {
        clip->mutable_local_rotation(f, j) = turn * clip->local_rotation(f, j);
      }
    }
  }
  const RawBvh written = ParseOrDie(FormatBvh(ClipToRawBvh(*clip, &raw)));
  Result<Clip> reread = BuildClip(written);
  ASSERT_TRUE(reread.ok());
  for (int f = 0; f < clip->num_frames(); ++f) {
    for (int j = 0; j < clip->num_joints(); ++j) {
      if (clip->skeleton().euler_order(j).count != 3) continue;
      EXPECT_QUAT_NEAR(reread->local_rotation(f, j), clip->local_rotation(f, j), 1e-12);
    }
  }
}

TEST(BvhWriter, SkeletonNotInDepthFirstOrderIsWrittenConsistently) {
  // Indices 0 root, 1 A, 2 B, 3 A's child: depth-first file order is
  // root, A, A1, B, so B's values must move after A1's.
  std::vector<JointDesc> joints(4);
  const char* names[] = {"root", "A", "B", "A1"};
  const int parents[] = {-1, 0, 0, 1};
  for (int j = 0; j < 4; ++j) {
    joints[j].name = names[j];
    joints[j].parent = parents[j];
    joints[j].offset = Eigen::Vector3d(j, 0, 0);
    joints[j].channels = {ChannelType::kXposition};
  }
  Result<Skeleton> skeleton = Skeleton::Create(joints);
  ASSERT_TRUE(skeleton.ok()) << skeleton.status().ToString();
  RawBvh raw{*skeleton, 0.5, 1, {10, 11, 12, 13}};
  const RawBvh back = ParseOrDie(FormatBvh(raw));
  ASSERT_EQ(back.skeleton.num_joints(), 4);
  for (int j = 0; j < 4; ++j) {
    const int k = back.skeleton.FindJoint(names[j]);
    ASSERT_GE(k, 0);
    EXPECT_EQ(back.values[k], raw.values[j]) << names[j];
    EXPECT_EQ(back.skeleton.offset(k), raw.skeleton.offset(j));
  }
  EXPECT_EQ(back.skeleton.name(2), "A1");
  EXPECT_EQ(back.skeleton.parent(2), 1);
}

// ----------------------------------------------------------------- files

std::vector<std::string> ListDir(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n != "." && n != "..") names.push_back(n);
    }
    closedir(d);
  }
  return names;
}

class BvhWriteFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/bvh_writer_test_XXXXXX";
    ASSERT_NE(mkdtemp(dir_.data()), nullptr);
  }
  void TearDown() override {
    for (const std::string& n : ListDir(dir_)) std::remove((dir_ + "/" + n).c_str());
    rmdir(dir_.c_str());
  }
  std::string dir_;
};

TEST_F(BvhWriteFileTest, WritesAtomicallyAndReadsBack) {
  const RawBvh raw = ParseOrDie(LayoutsFile());
  const std::string path = dir_ + "/out.bvh";
  ASSERT_TRUE(WriteBvhFile(path, raw).ok());
  EXPECT_EQ(ListDir(dir_), std::vector<std::string>{"out.bvh"});  // no temporary left
  Result<RawBvh> back = ReadBvhFile(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameSkeleton(raw.skeleton, back->skeleton);
  EXPECT_LE(MaxValueDifference(raw, *back), 1e-6);
  struct stat st;
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);

  // Overwriting replaces the whole file.
  RawBvh shorter = raw;
  shorter.num_frames = 1;
  shorter.values.resize(raw.skeleton.num_channels());
  ASSERT_TRUE(WriteBvhFile(path, shorter).ok());
  back = ReadBvhFile(path);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->num_frames, 1);
  EXPECT_EQ(ListDir(dir_).size(), 1u);
}

TEST_F(BvhWriteFileTest, ReportsFailureAndLeavesNothingBehind) {
  const RawBvh raw = ParseOrDie(LayoutsFile());
  const Status missing_dir = WriteBvhFile(dir_ + "/no/such/dir/out.bvh", raw);
  ASSERT_FALSE(missing_dir.ok());
  EXPECT_EQ(missing_dir.code(), StatusCode::kNotFound);
  EXPECT_CONTAINS(missing_dir.message(), "no/such/dir/out.bvh");
  // A directory in the way of the rename: the temporary is removed.
  ASSERT_EQ(mkdir((dir_ + "/taken.bvh").c_str(), 0755), 0);
  const Status taken = WriteBvhFile(dir_ + "/taken.bvh", raw);
  ASSERT_FALSE(taken.ok());
  EXPECT_CONTAINS(taken.message(), "cannot rename");
  EXPECT_EQ(ListDir(dir_), std::vector<std::string>{"taken.bvh"});
  rmdir((dir_ + "/taken.bvh").c_str());
}

}  // namespace
}  // namespace circumplex
