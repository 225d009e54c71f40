// Tests of engine/motion/bvh_reader.cc: first every input that must be
// refused (with the code and a message naming the problem), then valid files
// by size, Euler orders, whitespace variants, End Sites, limits and files.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "engine/motion/bvh.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

// Substring check without gmock (the test binaries link gtest only).
#define EXPECT_CONTAINS(haystack, needle)                          \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "message \"" << (haystack) << "\"\n  does not contain \"" << (needle) << "\""

// Line numbers of kBase (quoted by the rejection cases):
//  1 HIERARCHY  2 ROOT Hips  6 JOINT Spine  8 Spine's OFFSET  9 its CHANNELS
// 10 End Site  12 End Site OFFSET  16 MOTION  17 Frames  18 Frame Time
// 19 frame 0  20 frame 1.
constexpr char kBase[] =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 0 0 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Spine\n"
    "  {\n"
    "    OFFSET 0 10 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 5 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.0333333\n"
    "1.5 2.5 3.5 10.5 20.5 30.5 4.5 5.5 6.5\n"
    "-1.5 -2.5 -3.5 -10.5 -20.5 -30.5 -4.5 -5.5 -6.5\n";

// kBase with the first occurrence of `from` replaced by `to`.
std::string Edit(const std::string& from, const std::string& to) {
  std::string text = kBase;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in kBase";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

struct BadCase {
  const char* label;
  std::string text;
  StatusCode code;
  std::vector<std::string> message_parts;
};

TEST(BvhReaderValidity, RefusesMalformedInput) {
  const StatusCode kInvalid = StatusCode::kInvalidArgument;
  const StatusCode kOverLimit = StatusCode::kOutOfRange;
  const std::string base = kBase;
  // clang-format off: one case per row reads as a table.
  const std::vector<BadCase> cases = {
      {"empty input", "", kInvalid, {"test.bvh:1:", "empty input"}},
      {"only whitespace", " \n\t\r\n\n", kInvalid, {"empty input"}},
      {"no HIERARCHY",
       base.substr(base.find("ROOT")),
       kInvalid,
       {"test.bvh:1:", "expected HIERARCHY, got 'ROOT'"}},
      {"keyword in the wrong case",
       Edit("HIERARCHY", "hierarchy"),
       kInvalid,
       {":1:", "expected HIERARCHY, got 'hierarchy'"}},
      {"JOINT where ROOT belongs",
       Edit("ROOT Hips", "JOINT Hips"),
       kInvalid,
       {":2:", "expected ROOT, got 'JOINT'"}},
      {"ROOT without a name",
       Edit("ROOT Hips", "ROOT"),
       kInvalid,
       {":2:", "expected a joint name after ROOT"}},
      {"missing '{'",
       Edit("Hips\n{\n", "Hips\n"),
       kInvalid,
       {":3:", "expected '{' after ROOT 'Hips', got 'OFFSET'"}},
      {"NaN offset",
       Edit("OFFSET 0 10 0", "OFFSET 0 nan 0"),
       kInvalid,
       {":8:", "expected a finite number for OFFSET y, got 'nan'"}},
      {"infinite End Site offset",
       Edit("OFFSET 0 5 0", "OFFSET 0 0 -inf"),
       kInvalid,
       {":12:", "finite number for OFFSET z, got '-inf'"}},
      {"overflowing offset",
       Edit("OFFSET 0 10 0", "OFFSET 1e999 10 0"),
       kInvalid,
       {":8:", "finite number for OFFSET x, got '1e999'"}},
      {"non-numeric offset",
       Edit("OFFSET 0 10 0", "OFFSET 0 1O 0"),
       kInvalid,
       {":8:", "expected a number for OFFSET y, got '1O'"}},
      {"missing OFFSET",
       Edit("    OFFSET 0 10 0\n", ""),
       kInvalid,
       {":9:", "expected OFFSET in joint 'Spine', got 'End'"}},
      {"second OFFSET",
       Edit("OFFSET 0 10 0", "OFFSET 0 10 0 OFFSET 1 1 1"),
       kInvalid,
       {":8:", "second OFFSET in joint 'Spine'"}},
      {"unknown channel",
       Edit("3 Zrotation Xrotation", "3 Wrotation Xrotation"),
       kInvalid,
       {":9:", "expected a channel name", "got 'Wrotation'"}},
      {"lower-case channel",
       Edit("3 Zrotation Xrotation", "3 zrotation Xrotation"),
       kInvalid,
       {":9:", "got 'zrotation'"}},
      {"count below the listed channels",
       Edit("CHANNELS 3 Zrot", "CHANNELS 2 Zrot"),
       kInvalid,
       {":9:", "lists more channel names than its count: 'Yrotation'"}},
      {"count above the listed channels",
       Edit("CHANNELS 3 Zrot", "CHANNELS 4 Zrot"),
       kInvalid,
       {":10:", "CHANNELS 4 of joint 'Spine' lists only 3 channel names, then 'End'"}},
      {"channel count out of range",
       Edit("CHANNELS 3 Zrot", "CHANNELS 7 Zrot"),
       kInvalid,
       {":9:", "expected a channel count from 0 to 6, got '7'"}},
      {"repeated channel",
       Edit("Zrotation Xrotation Yrotation\n    End", "Zrotation Xrotation Zrotation\n    End"),
       kInvalid,
       {":9:", "channel Zrotation repeated in joint 'Spine'"}},
      {"second CHANNELS",
       Edit("    End Site", "    CHANNELS 1 Xposition\n    End Site"),
       kInvalid,
       {":10:", "second CHANNELS in joint 'Spine' (first at line 9)"}},
      {"duplicate joint name",
       Edit("JOINT Spine", "JOINT Hips"),
       kInvalid,
       {":6:", "duplicate joint name 'Hips' (first at line 2)"}},
      {"second ROOT",
       Edit("}\nMOTION", "}\nROOT Other\n{\n  OFFSET 0 0 0\n}\nMOTION"),
       kInvalid,
       {":16:", "more than one ROOT (first at line 2)"}},
      {"ROOT inside a joint",
       Edit("JOINT Spine", "ROOT Spine"),
       kInvalid,
       {":6:", "more than one ROOT"}},
      {"unbalanced '}'", Edit("}\nMOTION", "}\n}\nMOTION"), kInvalid, {":16:", "unbalanced '}'"}},
      {"missing '}'",
       Edit("  }\n}\nMOTION", "  }\nMOTION"),
       kInvalid,
       {":15:", "expected '}' closing joint 'Hips' (opened at line 2), got 'MOTION'"}},
      {"End Sight",
       Edit("End Site", "End Sight"),
       kInvalid,
       {":10:", "expected 'Site' after 'End', got 'Sight'"}},
      {"missing MOTION",
       base.substr(0, base.find("MOTION")),
       kInvalid,
       {":15:", "expected MOTION, got end of input"}},
      {"Frames without colon",
       Edit("Frames: 2", "Frames 2"),
       kInvalid,
       {":17:", "expected 'Frames:', got 'Frames'"}},
      {"negative frame count",
       Edit("Frames: 2", "Frames: -2"),
       kInvalid,
       {":17:", "non-negative frame count after 'Frames:', got '-2'"}},
      {"fractional frame count", Edit("Frames: 2", "Frames: 2.0"), kInvalid, {":17:", "got '2.0'"}},
      {"absurd frame count",
       Edit("Frames: 2", "Frames: 99999999999999999999999"),
       kOverLimit,
       {":17:", "exceeds the limit of 1000000 frames"}},
      {"missing Frame Time",
       Edit("Frame Time: 0.0333333\n", ""),
       kInvalid,
       {":18:", "expected 'Frame Time:', got '1.5'"}},
      {"zero frame time",
       Edit("Time: 0.0333333", "Time: 0"),
       kInvalid,
       {":18:", "frame time must be positive, got '0'"}},
      {"negative frame time",
       Edit("Time: 0.0333333", "Time: -0.0333333"),
       kInvalid,
       {":18:", "frame time must be positive, got '-0.0333333'"}},
      {"frame time out of range",
       Edit("Time: 0.0333333", "Time: 20"),
       kInvalid,
       {":18:", "frame time 20 s is out of range [1e-05, 10] s"}},
      {"NaN frame time",
       Edit("Time: 0.0333333", "Time: nan"),
       kInvalid,
       {":18:", "finite number of seconds after 'Frame Time:', got 'nan'"}},
      {"text after the frame time",
       Edit("Time: 0.0333333", "Time: 0.0333333 s"),
       kInvalid,
       {":18:", "expected end of line after the frame time, got 's'"}},
      {"too few values on a frame line",
       Edit("-5.5 -6.5\n", "-5.5\n"),
       kInvalid,
       {":20:", "frame 1: expected 9 values, got 8"}},
      {"too many values on a frame line",
       Edit("5.5 6.5\n", "5.5 6.5 7.5 8.5\n"),
       kInvalid,
       {":19:", "frame 0: expected 9 values, got 11"}},
      {"NaN value",
       Edit("-20.5", "nan"),
       kInvalid,
       {":20:", "expected a finite number in frame 1, got 'nan'"}},
      {"infinite value",
       Edit("20.5", "-inf"),
       kInvalid,
       {":19:", "finite number in frame 0, got '-inf'"}},
      {"garbage value",
       Edit("20.5", "20.5x"),
       kInvalid,
       {":19:", "expected a number in frame 0, got '20.5x'"}},
      {"binary garbage",
       Edit("20.5", std::string("\x01\xff", 2)),
       kInvalid,
       {":19:", "got '\\x01\\xff'"}},
      {"fewer frames than declared",
       Edit("Frames: 2", "Frames: 3"),
       kInvalid,
       {":20:", "expected 3 frames ('Frames:' at line 17), got 2", "truncated"}},
      {"more frame lines than declared",
       Edit("Frames: 2", "Frames: 1"),
       kInvalid,
       {":20:", "more frame lines than the 1 declared by 'Frames:' at line 17"}},
      {"declared frames cannot fit the bytes",
       Edit("Frames: 2", "Frames: 900000"),
       kInvalid,
       {":17:", "needs at least 8100000 values but only", "truncated"}},
      {"truncated inside the hierarchy",
       base.substr(0, base.find("End Site") + 4),
       kInvalid,
       {":10:", "expected 'Site' after 'End', got end of input"}},
      {"truncated inside a frame line",
       base.substr(0, base.size() - 12),
       kInvalid,
       {":20:", "frame 1: expected 9 values, got 7"}},
  };
  // clang-format on
  ASSERT_GE(cases.size(), 22u);
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.label);
    const Result<RawBvh> r = ParseBvh(c.text, "test.bvh");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), c.code) << r.status().ToString();
    // A client can tell a malformed file from one over a limit by reason.
    if (c.code == StatusCode::kInvalidArgument) {
      EXPECT_EQ(r.status().reason(), ErrorReason::kBadBvh);
    } else {
      EXPECT_NE(r.status().reason(), ErrorReason::kUnspecified);
    }
    EXPECT_EQ(r.status().message().rfind("test.bvh:", 0), 0u) << r.status().message();
    for (const std::string& part : c.message_parts) {
      EXPECT_CONTAINS(r.status().message(), part);
    }
  }
}

TEST(BvhReaderValidity, BuildClipRefusesInconsistentRaw) {
  Result<RawBvh> raw = ParseBvh(kBase, "test.bvh");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  raw->values.pop_back();
  const Result<Clip> clip = BuildClip(*raw);
  ASSERT_FALSE(clip.ok());
  EXPECT_EQ(clip.status().code(), StatusCode::kInvalidArgument);
  EXPECT_CONTAINS(clip.status().message(), "expected 2 frames x 9 channels");
}

// ---------------------------------------------------------------- by size

TEST(BvhReader, OneJointZeroFrames) {
  const Result<RawBvh> raw = ParseBvh(
      "HIERARCHY\nROOT Only\n{\n OFFSET 1 2 3\n CHANNELS 3 Zrotation Xrotation Yrotation\n}\n"
      "MOTION\nFrames: 0\nFrame Time: 0.04\n",
      "t");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  EXPECT_EQ(raw->skeleton.num_joints(), 1);
  EXPECT_EQ(raw->skeleton.name(0), "Only");
  EXPECT_EQ(raw->skeleton.offset(0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(raw->num_frames, 0);
  EXPECT_TRUE(raw->values.empty());
  EXPECT_DOUBLE_EQ(raw->frame_time_s, 0.04);
  const Result<Clip> clip = BuildClip(*raw);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_EQ(clip->num_frames(), 0);
  EXPECT_EQ(clip->num_joints(), 1);
}

TEST(BvhReader, OneFrame) {
  const Result<RawBvh> raw =
      ParseBvh(Edit("Frames: 2", "Frames: 1").substr(0, std::string(kBase).find("-1.5")), "t");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  EXPECT_EQ(raw->num_frames, 1);
  const std::vector<double> expected = {1.5, 2.5, 3.5, 10.5, 20.5, 30.5, 4.5, 5.5, 6.5};
  EXPECT_EQ(raw->values, expected);
}

TEST(BvhReader, TwoFrames) {
  const Result<RawBvh> raw = ParseBvh(kBase, "t");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  EXPECT_EQ(raw->num_frames, 2);
  ASSERT_EQ(raw->values.size(), 18u);
  EXPECT_EQ(raw->values[0], 1.5);
  EXPECT_EQ(raw->values[9], -1.5);
  EXPECT_EQ(raw->values[17], -6.5);
  const Skeleton& s = raw->skeleton;
  ASSERT_EQ(s.num_joints(), 2);
  EXPECT_EQ(s.name(1), "Spine");
  EXPECT_EQ(s.parent(1), 0);
  EXPECT_EQ(s.num_channels(), 9);
  EXPECT_EQ(s.joint(0).channels.size(), 6u);
  EXPECT_EQ(s.joint(1).channels[0], ChannelType::kZrotation);
}

TEST(BvhReader, ManyFramesKeepEveryValueExactly) {
  constexpr int kFrames = 500;
  std::string text = Edit("Frames: 2", "Frames: " + std::to_string(kFrames));
  text = text.substr(0, text.find("1.5 2.5"));
  std::vector<double> expected;
  for (int f = 0; f < kFrames; ++f) {
    for (int c = 0; c < 9; ++c) {
      const double v = (f * 9 + c) * 0.125 - 100.0;  // exact in binary and decimal
      expected.push_back(v);
      text += std::to_string(v) + (c == 8 ? "\n" : " ");
    }
  }
  const Result<RawBvh> raw = ParseBvh(text, "t");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  EXPECT_EQ(raw->num_frames, kFrames);
  EXPECT_EQ(raw->values, expected);
  const Result<Clip> clip = BuildClip(*raw);
  ASSERT_TRUE(clip.ok());
  EXPECT_EQ(clip->num_frames(), kFrames);
}

// ---------------------------------------------------------- channel meaning

// R = Ra(a0) * Rb(a1) * Rc(a2), built by hand from axis-angle factors.
Eigen::Quaterniond Compose(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c, const double deg[3]) {
  const double k = M_PI / 180.0;
  return Eigen::AngleAxisd(deg[0] * k, a) * Eigen::AngleAxisd(deg[1] * k, b) *
         Eigen::AngleAxisd(deg[2] * k, c);
}

TEST(BvhReader, EulerOrdersComposeInChannelOrder) {
  const Result<RawBvh> raw = ParseBvh(
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
      " JOINT B\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n }\n"
      " JOINT C\n {\n  OFFSET 0 1 0\n  CHANNELS 2 Yrotation Xrotation\n }\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.01\n"
      "10 20 30 10 20 30 40 50\n"
      "90 0 0 0 0 90 0 0\n",
      "t");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  const Result<Clip> clip = BuildClip(*raw);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  const double v[3] = {10, 20, 30};
  const Eigen::Quaterniond zxy = Compose(z, x, y, v);
  const Eigen::Quaterniond xyz = Compose(x, y, z, v);
  EXPECT_QUAT_NEAR(clip->local_rotation(0, 0), zxy, 1e-12);
  EXPECT_QUAT_NEAR(clip->local_rotation(0, 1), xyz, 1e-12);
  // The same three numbers in two orders are different rotations.
  EXPECT_LT(std::abs(zxy.dot(xyz)), 0.999);
  const double yx[3] = {40, 50, 0};
  EXPECT_QUAT_NEAR(clip->local_rotation(0, 2), Compose(y, x, z, yx), 1e-12);
  // 90 degrees about Z written as the first channel: (x, y, z, w) =
  // (0, 0, sin 45, cos 45) by hand.
  const double h = std::sqrt(0.5);
  EXPECT_QUAT_NEAR(clip->local_rotation(1, 0), Eigen::Quaterniond(h, 0, 0, h), 1e-12);
  EXPECT_QUAT_NEAR(clip->local_rotation(1, 1), Eigen::Quaterniond(h, 0, 0, h), 1e-12);
  // A rotation maps the joint's +Y into the parent's -X.
  EXPECT_TRUE((clip->local_rotation(1, 0) * y).isApprox(-x, 1e-12));
}

TEST(BvhReader, PositionChannelsReplaceTheirOffsetComponent) {
  const Result<RawBvh> raw = ParseBvh(
      "HIERARCHY\nROOT A\n{\n OFFSET 1 2 3\n"
      " CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " JOINT B\n {\n  OFFSET 4 5 6\n  CHANNELS 2 Yposition Xrotation\n }\n"
      " JOINT C\n {\n  OFFSET 7 8 9\n  CHANNELS 1 Zrotation\n }\n"
      " JOINT D\n {\n  OFFSET 1 1 1\n  CHANNELS 0\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.01\n"
      "10 20 30 0 0 0 50 0 0\n",
      "t");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  const Result<Clip> clip = BuildClip(*raw);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_EQ(clip->skeleton().num_translated_joints(), 2);
  EXPECT_EQ(clip->local_translation(0, 0), Eigen::Vector3d(10, 20, 30));
  EXPECT_EQ(clip->local_translation(0, 1), Eigen::Vector3d(4, 50, 6));
  EXPECT_EQ(clip->local_translation(0, 2), Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(clip->local_translation(0, 3), Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(clip->translations().size(), 2u);
  EXPECT_QUAT_NEAR(clip->local_rotation(0, 3), Eigen::Quaterniond::Identity(), 1e-15);
}

TEST(BvhReader, SkeletonWithoutChannelsHasFramesWithoutValues) {
  const Result<RawBvh> raw = ParseBvh(
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 0\n}\nMOTION\nFrames: 3\n"
      "Frame Time: 0.5\n\n\n",
      "t");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  EXPECT_EQ(raw->num_frames, 3);
  EXPECT_TRUE(raw->values.empty());
  const Result<Clip> clip = BuildClip(*raw);
  ASSERT_TRUE(clip.ok());
  EXPECT_EQ(clip->num_frames(), 3);

  const Result<RawBvh> extra = ParseBvh(
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n}\nMOTION\nFrames: 1\nFrame Time: 0.5\n1\n", "t");
  ASSERT_FALSE(extra.ok());
  EXPECT_CONTAINS(extra.status().message(), "t:9: the skeleton has no channels");
}

// -------------------------------------------------------- whitespace, forms

TEST(BvhReader, CrlfTabsAndBlankLinesReadTheSame) {
  std::string crlf;
  for (char c : std::string(kBase)) {
    if (c == '\n') {
      crlf += " \r\n\r\n";
    } else if (c == ' ') {
      crlf += "\t ";
    } else {
      crlf += c;
    }
  }
  const Result<RawBvh> a = ParseBvh(kBase, "a");
  const Result<RawBvh> b = ParseBvh(crlf, "b");
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(a->values, b->values);
  EXPECT_EQ(b->skeleton.name(0), "Hips");
  EXPECT_EQ(b->skeleton.name(1), "Spine");
  EXPECT_EQ(a->frame_time_s, b->frame_time_s);
  // Line numbers still count LFs: the NaN is on line 2 * 20 - 1.
  std::string bad = crlf;
  bad.replace(bad.find("-20.5"), 5, "nan");
  const Result<RawBvh> c = ParseBvh(bad, "b");
  ASSERT_FALSE(c.ok());
  EXPECT_CONTAINS(c.status().message(), "b:39: expected a finite number in frame 1");
}

TEST(BvhReader, AcceptsTheFormsRealExportersWrite) {
  // CMU: mixed LF/CRLF, trailing blanks, ".0083333"; Bandai: tab after the
  // colons; others: a UTF-8 BOM, names with spaces, the brace on the ROOT
  // line, "End site", "+1", exponents and underflow.
  const std::string text =
      "\xEF\xBB\xBFHIERARCHY\r\nROOT Hips {\r\n\tOFFSET 0.00000 0.00000 0.00000\r\n"
      "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation \r\n"
      "\tJOINT Left Up Leg\n\t{\n\t\tOFFSET +1 -1.5e+01 .25\n"
      "\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n"
      "\t\tEnd site\n\t\t{\n\t\t\tOFFSET 0 -0.00000 1.13491\n\t\t}\n\t}\n}\n"
      "MOTION\r\nFrames:\t2\r\nFrame Time:\t.0083333\r\n"
      "1 2 3 4 5 6 7 8 9 \r\n"
      "\r\n"
      "+1 5.1072e-06 1e-400 -0 -0.0 0 1E2 -5. 0.5\r\n";
  const Result<RawBvh> raw = ParseBvh(text, "t");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  EXPECT_EQ(raw->skeleton.name(0), "Hips");
  EXPECT_EQ(raw->skeleton.name(1), "Left Up Leg");
  EXPECT_EQ(raw->skeleton.offset(1), Eigen::Vector3d(1, -15, 0.25));
  ASSERT_TRUE(raw->skeleton.joint(1).end_site.has_value());
  EXPECT_EQ(*raw->skeleton.joint(1).end_site, Eigen::Vector3d(0, 0, 1.13491));
  EXPECT_DOUBLE_EQ(raw->frame_time_s, 0.0083333);
  EXPECT_EQ(raw->num_frames, 2);
  const std::vector<double> expected = {1, 2,          3, 4, 5, 6, 7,   8,  9,
                                        1, 5.1072e-06, 0, 0, 0, 0, 100, -5, 0.5};
  EXPECT_EQ(raw->values, expected);
}

TEST(BvhReader, EndSitesAreKeptPerJoint) {
  const Result<RawBvh> raw = ParseBvh(kBase, "t");
  ASSERT_TRUE(raw.ok());
  EXPECT_FALSE(raw->skeleton.joint(0).end_site.has_value());
  ASSERT_TRUE(raw->skeleton.joint(1).end_site.has_value());
  EXPECT_EQ(*raw->skeleton.joint(1).end_site, Eigen::Vector3d(0, 5, 0));
  // An End Site is not a joint and has no channels.
  EXPECT_EQ(raw->skeleton.num_joints(), 2);

  const Result<RawBvh> twice =
      ParseBvh(Edit("    End Site", "    End Site\n{\nOFFSET 0 0 0\n}\n    End Site"), "t");
  ASSERT_FALSE(twice.ok());
  EXPECT_CONTAINS(twice.status().message(), "t:14: second End Site in joint 'Spine'");
}

// ------------------------------------------------------------------ limits

// Each limit, set just below what kBase needs, refuses it; set exactly at it,
// accepts it.
TEST(BvhReaderLimits, EachLimitTriggers) {
  const std::string text = kBase;
  struct LimitCase {
    const char* label;
    void (*tighten)(BvhLimits*, bool just_enough);
    StatusCode code;
    const char* message;
    ErrorReason reason;
  };
  const std::vector<LimitCase> cases = {
      {"bytes", [](BvhLimits* l, bool ok) { l->max_bytes = sizeof(kBase) - 1 - (ok ? 0 : 1); },
       StatusCode::kOutOfRange, "t:1: input of 367 bytes exceeds the limit of 366",
       ErrorReason::kBvhTextTooLarge},
      {"joints", [](BvhLimits* l, bool ok) { l->max_joints = ok ? 2 : 1; }, StatusCode::kOutOfRange,
       "t:6: more than 1 joints", ErrorReason::kSkeletonTooLarge},
      {"frames", [](BvhLimits* l, bool ok) { l->max_frames = ok ? 2 : 1; }, StatusCode::kOutOfRange,
       "t:17: Frames: '2' exceeds the limit of 1 frames", ErrorReason::kClipTooLong},
      {"values", [](BvhLimits* l, bool ok) { l->max_values = ok ? 18 : 17; },
       StatusCode::kOutOfRange, "t:17: 2 frames of 9 channels exceed the limit of 17 values",
       ErrorReason::kClipTooLong},
      {"name length", [](BvhLimits* l, bool ok) { l->max_name_length = ok ? 5 : 4; },
       StatusCode::kOutOfRange, "t:6: joint name of 5 bytes exceeds the limit of 4",
       ErrorReason::kSkeletonTooLarge},
      {"depth", [](BvhLimits* l, bool ok) { l->max_depth = ok ? 2 : 1; }, StatusCode::kOutOfRange,
       "t:6: joints nested deeper than the limit of 1", ErrorReason::kSkeletonTooLarge},
      {"min frame time", [](BvhLimits* l, bool ok) { l->min_frame_time_s = ok ? 0.0333333 : 0.04; },
       StatusCode::kInvalidArgument, "t:18: frame time 0.0333333 s is out of range [0.04, 10] s",
       ErrorReason::kBadBvh},
      {"max frame time", [](BvhLimits* l, bool ok) { l->max_frame_time_s = ok ? 0.0333333 : 0.03; },
       StatusCode::kInvalidArgument, "t:18: frame time 0.0333333 s is out of range",
       ErrorReason::kBadBvh},
  };
  ASSERT_EQ(text.size(), 367u);
  for (const LimitCase& c : cases) {
    SCOPED_TRACE(c.label);
    BvhLimits limits;
    c.tighten(&limits, false);
    const Result<RawBvh> refused = ParseBvh(text, "t", limits);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.status().code(), c.code);
    EXPECT_EQ(refused.status().reason(), c.reason);
    EXPECT_CONTAINS(refused.status().message(), c.message);
    BvhLimits enough;
    c.tighten(&enough, true);
    const Result<RawBvh> accepted = ParseBvh(text, "t", enough);
    EXPECT_TRUE(accepted.ok()) << accepted.status().ToString();
  }
}

TEST(BvhReaderLimits, HugeDeclaredCountsAllocateNothing) {
  // Within the frame and value limits, but the 40 remaining bytes could not
  // hold them: refused at the header, before any buffer is sized.
  BvhLimits limits;
  limits.max_frames = 1'000'000'000;
  limits.max_values = int64_t{1} << 40;
  const Result<RawBvh> raw = ParseBvh(Edit("Frames: 2", "Frames: 999999999"), "t", limits);
  ASSERT_FALSE(raw.ok());
  EXPECT_EQ(raw.status().code(), StatusCode::kInvalidArgument);
  EXPECT_CONTAINS(raw.status().message(), "needs at least 8999999991 values");
}

TEST(BvhReaderLimits, DeepNestingIsRefusedWithoutRecursion) {
  std::string text = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\n";
  for (int i = 1; i < 2000; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\n";
  const Result<RawBvh> raw = ParseBvh(text, "t");
  ASSERT_FALSE(raw.ok());
  EXPECT_EQ(raw.status().code(), StatusCode::kOutOfRange);
  EXPECT_CONTAINS(raw.status().message(), "joints nested deeper than the limit of 256");
}

// ------------------------------------------------------------------- files

class BvhFileTest : public ::testing::Test {
 protected:
  std::string WriteTemp(const std::string& name, const std::string& text) {
    const std::string path = ::testing::TempDir() + "/" + name;
    std::ofstream(path, std::ios::binary) << text;
    paths_.push_back(path);
    return path;
  }
  void TearDown() override {
    for (const std::string& p : paths_) std::remove(p.c_str());
  }
  std::vector<std::string> paths_;
};

TEST_F(BvhFileTest, ReadsAFileAndNamesItInErrors) {
  const std::string good = WriteTemp("bvh_reader_good.bvh", kBase);
  const Result<RawBvh> raw = ReadBvhFile(good);
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  EXPECT_EQ(raw->num_frames, 2);
  const Result<Clip> clip = LoadBvhClip(good);
  ASSERT_TRUE(clip.ok());
  EXPECT_EQ(clip->num_joints(), 2);

  const std::string bad = WriteTemp("bvh_reader_bad.bvh", Edit("-20.5", "nan"));
  const Result<RawBvh> refused = ReadBvhFile(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_CONTAINS(refused.status().message(), bad + ":20: expected a finite number");
}

TEST_F(BvhFileTest, RefusesMissingAndOversizedFilesBeforeReading) {
  const Result<RawBvh> missing = ReadBvhFile(::testing::TempDir() + "/no_such_file.bvh");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_CONTAINS(missing.status().message(), "no_such_file.bvh");

  const std::string path = WriteTemp("bvh_reader_big.bvh", kBase);
  BvhLimits limits;
  limits.max_bytes = 100;
  const Result<RawBvh> big = ReadBvhFile(path, limits);
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.status().code(), StatusCode::kOutOfRange);
  EXPECT_CONTAINS(big.status().message(), "file of 367 bytes exceeds the limit of 100");

  const Result<RawBvh> dir = ReadBvhFile(::testing::TempDir());
  ASSERT_FALSE(dir.ok());
  EXPECT_CONTAINS(dir.status().message(), "not a regular file");
}

}  // namespace
}  // namespace circumplex
