#include "engine/features/shape_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/features/window_stats.h"
#include "tests/engine/features/analysed_file.h"
#include "tests/support/test_data.h"

namespace circumplex::features_internal {
namespace {

TEST(ConvexHullArea, KnownShapes) {
  // Unit square with an interior point, a duplicate and a point on an edge.
  EXPECT_NEAR(ConvexHullArea({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {1, 1}, {0.5, 0}}), 1.0,
              1e-15);
  EXPECT_NEAR(ConvexHullArea({{0, 0}, {4, 0}, {0, 3}}), 6.0, 1e-15);
  EXPECT_EQ(ConvexHullArea({{0, 0}, {1, 1}, {2, 2}, {3, 3}}), 0.0);  // collinear
  EXPECT_EQ(ConvexHullArea({{1, 1}, {1, 1}, {1, 1}}), 0.0);
  EXPECT_EQ(ConvexHullArea({{1, 1}, {2, 2}}), 0.0);
  EXPECT_EQ(ConvexHullArea({}), 0.0);
  // Far from the origin: area from differences, not absolute coordinates.
  EXPECT_NEAR(ConvexHullArea({{1e6, 1e6}, {1e6 + 1, 1e6}, {1e6 + 1, 1e6 + 1}, {1e6, 1e6 + 1}}), 1.0,
              1e-9);
}

TEST(SlidingHullAreas, MatchesHullOfEachSpan) {
  std::vector<Eigen::Vector2d> path;
  for (int i = 0; i < 90; ++i) {
    // A wandering path that revisits points (equal copies must be handled).
    path.emplace_back(std::round(4 * std::sin(0.3 * i)) / 4,
                      std::round(4 * std::cos(0.17 * i)) / 4);
  }
  for (int span : {1, 2, 3, 30, 90}) {
    std::vector<double> areas;
    SlidingHullAreas(path, span, &areas);
    ASSERT_EQ(areas.size(), path.size() - span + 1) << span;
    for (size_t s = 0; s < areas.size(); ++s) {
      const std::vector<Eigen::Vector2d> points(path.begin() + s, path.begin() + s + span);
      EXPECT_NEAR(areas[s], ConvexHullArea(points), 1e-12) << "span " << span << " start " << s;
    }
  }
  std::vector<double> areas;
  SlidingHullAreas(path, 91, &areas);
  EXPECT_TRUE(areas.empty());
}

// The swept volumes of a range of windows are the whole call's, whatever
// the range, the window or the stride.
TEST(WindowSweptVolumes, RangesEqualTheWholeCallExactly) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string path = testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh";
  const Result<BodyTrack> track = testing::TrackOfFile(path);
  ASSERT_TRUE(track.ok()) << track.status().ToString();
  for (int stride : {1, 3})
    for (int window : {10, 60})
      for (int span : {1, 9, 200}) {
        SCOPED_TRACE("stride " + std::to_string(stride) + " window " + std::to_string(window) +
                     " span " + std::to_string(span));
        const WindowLayout layout = MakeWindowLayout(track->num_frames, window, stride);
        std::vector<double> whole(layout.count);
        WindowSweptVolumes(*track, layout, whole.data());
        ASSERT_GT(whole[0], 0.0);
        std::vector<double> spans(layout.count, -1.0);
        for (int first = 0; first < layout.count; first += span) {
          const WindowRange range{first, std::min(span, layout.count - first)};
          WindowSweptVolumes(*track, layout, range, spans.data() + first);
        }
        for (int k = 0; k < layout.count; ++k) ASSERT_EQ(spans[k], whole[k]) << "window " << k;
      }
}

}  // namespace
}  // namespace circumplex::features_internal
