#include "engine/features/shape_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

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

}  // namespace
}  // namespace circumplex::features_internal
