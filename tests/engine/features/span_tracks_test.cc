// A long clip's analysis never holds its whole body track: a span's track
// (BuildBodyTrackSpan) holds the frames that span's rows read, the side
// axes come frame by frame (SideAxesBuilder), and the rows made from span
// tracks (ComputeWindowFeatureSpans with a SpanTrackSource) are the whole
// track's to the bit, including where the first frames have no heading.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/features/basic_features.h"
#include "engine/features/body_track.h"
#include "engine/features/features.h"
#include "engine/motion/forward_kinematics.h"
#include "tests/engine/features/analysed_file.h"
#include "tests/engine/features/star_clip.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::At;

// Bitwise equality of doubles (0.0 and -0.0 differ, NaN equals itself).
bool SameBits(double a, double b) {
  return std::signbit(a) == std::signbit(b) && (a == b || (a != a && b != b));
}

void ExpectFramesOfWhole(const BodyTrack& whole, const BodyTrack& span) {
  ASSERT_EQ(span.num_frames, whole.num_frames);
  ASSERT_EQ(span.frame_time_s, whole.frame_time_s);
  ASSERT_EQ(span.present, whole.present);
  ASSERT_EQ(span.positions.size(), static_cast<size_t>(span.held_frames()) * kNumBodyParts);
  for (int f = span.first_frame; f < span.first_frame + span.held_frames(); ++f) {
    for (int p = 0; p < kNumBodyParts; ++p) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(SameBits(span.at(f, static_cast<BodyPart>(p))[c],
                             whole.at(f, static_cast<BodyPart>(p))[c]))
            << "frame " << f << " part " << p;
      }
    }
    ASSERT_TRUE(span.side_axis(f) == whole.side_axis(f)) << "frame " << f;
  }
}

// Frames [first, first + count) of a whole track, as a span's track.
BodyTrack Slice(const BodyTrack& whole, int first, int count) {
  BodyTrack out;
  out.num_frames = whole.num_frames;
  out.frame_time_s = whole.frame_time_s;
  out.first_frame = first;
  out.present = whole.present;
  out.positions.assign(whole.frame_parts(first),
                       whole.frame_parts(first) + static_cast<size_t>(count) * kNumBodyParts);
  out.side_axes.assign(whole.side_axes.begin() + first, whole.side_axes.begin() + first + count);
  return out;
}

// The side axes of every frame of a clip, by forward kinematics frame by
// frame as the long-clip analysis takes them.
std::vector<Eigen::Vector2d> SideAxesFrameByFrame(const Clip& clip, const HumanoidMap& map,
                                                  const BodyMetrics& body) {
  const TrackFrameConverter convert = TrackFrameConverter::Make(clip, map, body).value();
  std::vector<Eigen::Vector3d> world(clip.num_joints());
  std::vector<Eigen::Quaterniond> rotations(clip.num_joints());
  Eigen::Vector3d parts[kNumBodyParts];
  SideAxesBuilder axes(clip.num_frames());
  for (int f = 0; f < clip.num_frames(); ++f) {
    ComputeFramePose(clip, f, Span<Eigen::Vector3d>(world), Span<Eigen::Quaterniond>(rotations));
    convert.Convert(world.data(), parts);
    axes.Add(parts);
  }
  return axes.Finish();
}

// A star figure whose first 40 frames have neither hips nor shoulders
// apart horizontally (lying on its side), then turns as it walks, with
// frames 90..99 degenerate again and 120..129 with only the shoulders
// apart; 260 frames, with stops and starts (deceleration peaks).
Clip DegenerateStartClip() {
  std::vector<testing::StarPose> poses;
  for (int f = 0; f < 260; ++f) {
    testing::StarPose p = testing::StandingPose();
    const double turn = 0.01 * f;
    const Eigen::AngleAxisd heading(turn, Eigen::Vector3d::UnitY());
    for (Eigen::Vector3d& x : p) x = heading * x;
    const bool no_hips = f < 40 || (f >= 90 && f < 100) || (f >= 120 && f < 130);
    const bool no_shoulders = f < 40 || (f >= 90 && f < 100);
    if (no_hips) {
      At(p, BodyPart::kRightHip) = At(p, BodyPart::kLeftHip) - Eigen::Vector3d(0, 0.05, 0);
    }
    if (no_shoulders) {
      At(p, BodyPart::kRightShoulder) = At(p, BodyPart::kLeftShoulder) - Eigen::Vector3d(0, 0.3, 0);
    }
    // Bursts of speed every 30 frames.
    const double x = 0.02 * f + 0.3 * std::floor(f / 30.0) + 0.1 * std::sin(0.7 * f);
    for (Eigen::Vector3d& q : p) q += Eigen::Vector3d(x, 0, 0.5 * std::sin(0.05 * f));
    poses.push_back(p);
  }
  return testing::MakeStarClip(poses);
}

TEST(SideAxes, FrameByFrameAndThroughDegenerateFrames) {
  const Clip clip = DegenerateStartClip();
  const BodyTrack whole = BuildBodyTrack(clip, testing::StarMap(), testing::StarBody()).value();
  ASSERT_EQ(whole.held_frames(), 260);
  // The first usable frame (40) gives the frames before it its axis; the
  // degenerate frames 90..99 carry frame 89's; 120..129 take the shoulders'.
  for (int f = 0; f < 40; ++f) ASSERT_TRUE(whole.side_axis(f) == whole.side_axis(40)) << f;
  EXPECT_FALSE(whole.side_axis(40) == whole.side_axis(41)) << "the figure turns";
  for (int f = 90; f < 100; ++f) ASSERT_TRUE(whole.side_axis(f) == whole.side_axis(89)) << f;
  for (int f = 120; f < 130; ++f) {
    const Eigen::Vector3d d =
        whole.at(f, BodyPart::kLeftShoulder) - whole.at(f, BodyPart::kRightShoulder);
    const Eigen::Vector2d expected = Eigen::Vector2d(d.x(), d.y()).normalized();
    ASSERT_LT((whole.side_axis(f) - expected).norm(), 1e-12) << f;
  }
  EXPECT_TRUE(SideAxesFrameByFrame(clip, testing::StarMap(), testing::StarBody()) ==
              whole.side_axes);
  // No frame with a heading: the world x axis throughout.
  std::vector<testing::StarPose> flat(5, testing::StandingPose());
  for (testing::StarPose& p : flat) {
    At(p, BodyPart::kRightHip) = At(p, BodyPart::kLeftHip);
    At(p, BodyPart::kRightShoulder) = At(p, BodyPart::kLeftShoulder);
  }
  const BodyTrack none =
      BuildBodyTrack(testing::MakeStarClip(flat), testing::StarMap(), testing::StarBody()).value();
  for (const Eigen::Vector2d& u : none.side_axes) EXPECT_TRUE(u == Eigen::Vector2d::UnitX());
}

TEST(BodyTrackSpan, HoldsTheWholeTracksFrames) {
  const Clip clip = DegenerateStartClip();
  const HumanoidMap map = testing::StarMap();
  const BodyMetrics body = testing::StarBody();
  const BodyTrack whole = BuildBodyTrack(clip, map, body).value();
  const std::vector<Eigen::Vector2d> axes = SideAxesFrameByFrame(clip, map, body);
  for (const auto& [first, count] :
       {std::pair{0, 260}, {0, 1}, {0, 45}, {37, 60}, {259, 1}, {100, 0}}) {
    SCOPED_TRACE(std::to_string(first) + " + " + std::to_string(count));
    Result<BodyTrack> span = BuildBodyTrackSpan(clip, map, body, axes, first, count);
    ASSERT_TRUE(span.ok()) << span.status().ToString();
    EXPECT_EQ(span->first_frame, first);
    EXPECT_EQ(span->held_frames(), count);
    ExpectFramesOfWhole(whole, *span);
  }
  EXPECT_FALSE(BuildBodyTrackSpan(clip, map, body, axes, 250, 11).ok());
  EXPECT_FALSE(BuildBodyTrackSpan(clip, map, body, axes, -1, 3).ok());
  EXPECT_FALSE(
      BuildBodyTrackSpan(clip, map, body, Span<const Eigen::Vector2d>(axes.data(), 259), 0, 3)
          .ok());
  BodyMetrics bad = body;
  bad.height_units = 0.0;
  EXPECT_FALSE(BuildBodyTrackSpan(clip, map, bad, axes, 0, 3).ok());
}

// The rows of every layout and span from span tracks equal the whole
// track's to the bit: tracks sliced from the whole one holding exactly the
// frames asked for, and tracks made by forward kinematics.
void ExpectSpanTracksGiveTheWholeRows(const Clip& clip, const HumanoidMap& map,
                                      const BodyMetrics& body) {
  const BodyTrack whole = BuildBodyTrack(clip, map, body).value();
  const std::vector<Eigen::Vector2d> axes = SideAxesFrameByFrame(clip, map, body);
  const int n = whole.num_frames;
  for (int stride : {1, 3, 40}) {
    for (int window : {35, 5}) {
      FeatureOptions options;
      options.window_frames = window;
      options.window_stride = stride;
      const WindowFeatures expected = ComputeWindowFeatures(whole, options).value();
      for (int span : {1, 3, 64}) {
        for (const bool by_fk : {false, true}) {
          SCOPED_TRACE("stride " + std::to_string(stride) + " window " + std::to_string(window) +
                       " span " + std::to_string(span) + (by_fk ? " by fk" : " sliced"));
          BodyTrack held;
          int asked = 0;
          Eigen::MatrixXd got(expected.values.rows(), expected.values.cols());
          const Status status = ComputeWindowFeatureSpans(
              n, whole.frame_time_s, options, span,
              [&](int first, int count) -> Result<const BodyTrack*> {
                ++asked;
                EXPECT_GE(first, 0);
                EXPECT_LE(first + count, n);
                held = BodyTrack();
                if (by_fk) {
                  CIRCUMPLEX_ASSIGN_OR_RETURN(
                      held, BuildBodyTrackSpan(clip, map, body, axes, first, count));
                } else {
                  held = Slice(whole, first, count);
                }
                return &held;
              },
              [&](int first, const Eigen::MatrixXd& rows) {
                got.middleRows(first, rows.rows()) = rows;
                return Status::Ok();
              });
          ASSERT_TRUE(status.ok()) << status.ToString();
          EXPECT_EQ(asked, (expected.num_windows() + span - 1) / span);
          for (Eigen::Index r = 0; r < got.rows(); ++r) {
            for (Eigen::Index c = 0; c < got.cols(); ++c) {
              ASSERT_TRUE(SameBits(got(r, c), expected.values(r, c)))
                  << "window " << r << " column " << c;
            }
          }
        }
      }
    }
  }
}

TEST(SpanTracks, RowsEqualTheWholeTracksWithDegenerateFirstFrames) {
  ExpectSpanTracksGiveTheWholeRows(DegenerateStartClip(), testing::StarMap(), testing::StarBody());
}

TEST(SpanTracks, RowsEqualTheWholeTracksOfARealClip) {
  CIRCUMPLEX_REQUIRE_DATA();
  // A dash: deceleration peaks near where spans are cut.
  const std::string path = testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_dash_active_001.bvh";
  const Result<testing::AnalysedFile> file = testing::AnalyseFile(path);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  ExpectSpanTracksGiveTheWholeRows(file->clip_30hz, file->map, file->body);
}

// A track short of the frames asked for is refused, not read past.
TEST(SpanTracks, ATrackMissingFramesIsRefused) {
  const Clip clip = DegenerateStartClip();
  const BodyTrack whole = BuildBodyTrack(clip, testing::StarMap(), testing::StarBody()).value();
  BodyTrack held;
  const Status status = ComputeWindowFeatureSpans(
      whole.num_frames, whole.frame_time_s, FeatureOptions{}, 16,
      [&](int first, int count) -> Result<const BodyTrack*> {
        held = Slice(whole, first + 1, count - 1);
        return &held;
      },
      [](int, const Eigen::MatrixXd&) { return Status::Ok(); });
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("span track"), std::string::npos) << status.message();
}

}  // namespace
}  // namespace circumplex
