// The per-frame series over a range of a track's frames: the whole track's
// values at those frames, to the bit, wherever the range starts and ends.
#include "engine/features/basic_features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "tests/engine/features/analysed_file.h"
#include "tests/support/test_data.h"

namespace circumplex::features_internal {
namespace {

void ExpectRangeOfWhole(const FrameSeries& whole, const FrameSeries& part) {
  ASSERT_EQ(whole.first_frame, 0);
  for (int s = 0; s < kNumSeries; ++s) {
    const Series series = static_cast<Series>(s);
    for (int i = 0; i < part.num_frames; ++i) {
      const int f = part.first_frame + i;
      const double expected = whole[series][f];
      const double got = part[series][i];
      ASSERT_EQ(std::signbit(got), std::signbit(expected)) << "series " << s << " frame " << f;
      ASSERT_EQ(got, expected) << "series " << s << " frame " << f;
    }
  }
}

TEST(FrameSeries, RangesEqualTheWholeTrackExactly) {
  CIRCUMPLEX_REQUIRE_DATA();
  // A dash: fast starts and stops, so the clip has deceleration peaks near
  // where ranges are cut.
  const std::string path = testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_dash_active_001.bvh";
  const Result<BodyTrack> track = testing::TrackOfFile(path);
  ASSERT_TRUE(track.ok()) << track.status().ToString();
  const int n = track->num_frames;
  ASSERT_GT(n, 80);
  const FrameSeries whole = ComputeFrameSeries(*track);
  ASSERT_EQ(whole.num_frames, n);
  int peaks = 0;
  for (int f = 0; f < n; ++f) peaks += whole[kDecelerationPeak][f] > 0.0 ? 1 : 0;
  ASSERT_GT(peaks, 0) << "no deceleration peak: the ranges test too little";

  const std::pair<int, int> ranges[] = {
      {0, 1},  {0, 2},   {0, 3},     {1, 1},     {1, 4},     {2, 1},       {17, 1},
      {17, 2}, {40, 33}, {n - 3, 3}, {n - 2, 1}, {n - 1, 1}, {n - 31, 31}, {5, n - 10}};
  for (const auto& [first, count] : ranges) {
    SCOPED_TRACE("frames " + std::to_string(first) + " + " + std::to_string(count));
    const FrameSeries part = ComputeFrameSeries(*track, first, count);
    ASSERT_EQ(part.first_frame, first);
    ASSERT_EQ(part.num_frames, count);
    ExpectRangeOfWhole(whole, part);
  }
  // Every cut of the clip into consecutive ranges gives every peak.
  for (int step : {1, 2, 7}) {
    int found = 0;
    for (int first = 0; first < n; first += step) {
      const FrameSeries part = ComputeFrameSeries(*track, first, step);
      for (int i = 0; i < part.num_frames; ++i) found += part[kDecelerationPeak][i] > 0.0 ? 1 : 0;
    }
    EXPECT_EQ(found, peaks) << "ranges of " << step;
  }
  // Past the track: clamped, and empty beyond its end.
  EXPECT_EQ(ComputeFrameSeries(*track, n - 2, 10).num_frames, 2);
  EXPECT_EQ(ComputeFrameSeries(*track, n + 5, 3).num_frames, 0);
}

// A span's track holding only the frames FrameSeriesReads names (sliced
// from the whole track, BodyTrack::first_frame) gives the whole track's
// series: ranges cut across the area spans (30 frames) and next to the
// deceleration peaks, and at both ends of the clip.
TEST(FrameSeries, ASpanTrackOfTheFramesReadGivesTheWholeSeries) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string path = testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_dash_active_001.bvh";
  const Result<BodyTrack> track = testing::TrackOfFile(path);
  ASSERT_TRUE(track.ok()) << track.status().ToString();
  const int n = track->num_frames;
  const FrameSeries whole = ComputeFrameSeries(*track);
  std::vector<std::pair<int, int>> ranges = {{0, 1},      {0, 4},     {1, 2},     {3, 1},
                                             {14, 3},     {15, 1},    {16, 30},   {40, 33},
                                             {n - 16, 2}, {n - 4, 4}, {n - 1, 1}, {0, n}};
  // Each deceleration peak, as the first, last and only frame of a range.
  for (int f = 0; f < n; ++f) {
    if (whole[kDecelerationPeak][f] > 0.0) {
      ranges.push_back({f, 1});
      if (f + 5 <= n) ranges.push_back({f, 5});
      if (f >= 4) ranges.push_back({f - 4, 5});
    }
  }
  ASSERT_GT(ranges.size(), 12u) << "no deceleration peak: the ranges test too little";
  for (const auto& [first, count] : ranges) {
    SCOPED_TRACE("frames " + std::to_string(first) + " + " + std::to_string(count));
    const WindowRange reads = FrameSeriesReads(n, track->frame_time_s, first, count);
    ASSERT_GE(reads.first, 0);
    ASSERT_LE(reads.first, first);
    ASSERT_GE(reads.first + reads.count, first + count);
    ASSERT_LE(reads.first + reads.count, n);
    BodyTrack span;
    span.num_frames = n;
    span.frame_time_s = track->frame_time_s;
    span.first_frame = reads.first;
    span.present = track->present;
    span.positions.assign(
        track->frame_parts(reads.first),
        track->frame_parts(reads.first) + static_cast<size_t>(reads.count) * kNumBodyParts);
    span.side_axes.assign(track->side_axes.begin() + reads.first,
                          track->side_axes.begin() + reads.first + reads.count);
    ExpectRangeOfWhole(whole, ComputeFrameSeries(span, first, count));
  }
  // The reads of a range in the middle: three frames either side, the
  // area spans' half width (15 frames) beyond that.
  const WindowRange middle = FrameSeriesReads(n, track->frame_time_s, 40, 10);
  EXPECT_EQ(middle.first, 40 - 15);
  EXPECT_EQ(middle.first + middle.count, 50 + 14);
  EXPECT_EQ(FrameSeriesReads(n, track->frame_time_s, n + 3, 2).count, 0);
}

}  // namespace
}  // namespace circumplex::features_internal
