#include "engine/features/window_stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace circumplex::features_internal {
namespace {

TEST(WindowLayout, CountsAndCentres) {
  WindowLayout a = MakeWindowLayout(100, 35, 1);
  EXPECT_EQ(a.length, 35);
  EXPECT_EQ(a.count, 66);
  EXPECT_EQ(a.center(0), 17);
  EXPECT_EQ(a.center(65), 65 + 17);
  WindowLayout b = MakeWindowLayout(100, 35, 10);
  EXPECT_EQ(b.count, 7);  // starts 0, 10, ..., 60; 70 would end past 100
  EXPECT_EQ(b.start(6) + b.length, 95);
  WindowLayout c = MakeWindowLayout(20, 35, 1);
  EXPECT_EQ(c.count, 1);
  EXPECT_EQ(c.length, 20);
  EXPECT_EQ(c.center(0), 10);
  WindowLayout d = MakeWindowLayout(35, 35, 4);
  EXPECT_EQ(d.count, 1);
}

// Against a plain per-window computation.
TEST(WindowStats, MatchesDirectComputation) {
  std::vector<double> x(80);
  for (int i = 0; i < 80; ++i) x[i] = std::sin(0.37 * i) + 0.01 * i * i;
  for (int stride : {1, 3})
    for (int window : {1, 2, 11, 35, 79, 80, 100}) {
      SCOPED_TRACE("stride " + std::to_string(stride) + " window " + std::to_string(window));
      const WindowLayout layout = MakeWindowLayout(80, window, stride);
      std::vector<double> mx(layout.count), mn(layout.count), sd(layout.count), mean(layout.count);
      WindowStats(x.data(), layout, mx.data(), mn.data(), sd.data(), mean.data());
      for (int k = 0; k < layout.count; ++k) {
        const auto begin = x.begin() + layout.start(k);
        const auto end = begin + layout.length;
        double m = 0.0;
        for (auto it = begin; it != end; ++it) m += *it;
        m /= layout.length;
        double v = 0.0;
        for (auto it = begin; it != end; ++it) v += (*it - m) * (*it - m);
        EXPECT_EQ(mx[k], *std::max_element(begin, end));
        EXPECT_EQ(mn[k], *std::min_element(begin, end));
        EXPECT_NEAR(mean[k], m, 1e-12);
        EXPECT_NEAR(sd[k], std::sqrt(v / layout.length), 1e-12);  // population std
      }
    }
}

TEST(WindowStats, ConstantSeriesHasZeroStdAndOutputsAreOptional) {
  std::vector<double> x(50, 1234.5678);
  const WindowLayout layout = MakeWindowLayout(50, 35, 1);
  std::vector<double> sd(layout.count, -1.0);
  WindowStats(x.data(), layout, nullptr, nullptr, sd.data(), nullptr);
  for (double s : sd) EXPECT_LT(s, 1e-12);
}

TEST(WindowStats, SumsWithOffset) {
  std::vector<double> x = {1, 2, 3, 4, 5, 6};
  const WindowLayout layout = MakeWindowLayout(6, 3, 1);  // 4 windows
  std::vector<double> sums(layout.count);
  WindowSums(x.data(), layout, 1, 2, sums.data());  // frames start+1, start+2
  EXPECT_EQ(sums, (std::vector<double>{5, 7, 9, 11}));
}

// Calls check(layout, span) for every layout of x's frames by the given
// strides and windows, and every span length, each traced.
template <typename Check>
void ForEachLayoutAndSpan(int frames, std::initializer_list<int> strides,
                          std::initializer_list<int> windows, std::initializer_list<int> spans,
                          Check check) {
  for (int stride : strides)
    for (int window : windows)
      for (int span : spans) {
        SCOPED_TRACE("stride " + std::to_string(stride) + " window " + std::to_string(window) +
                     " span " + std::to_string(span));
        check(MakeWindowLayout(frames, window, stride), span);
      }
}

// Spans of windows taken in order give the whole call's values to the bit,
// whatever the span length, stride or window (the means' sums carry from
// span to span); a span taken out of order restarts the carry and still
// gives them.
TEST(WindowStats, SpansInOrderEqualTheWholeCallExactly) {
  std::vector<double> x(203);
  for (size_t i = 0; i < x.size(); ++i) x[i] = 1e3 + std::sin(0.37 * i) + 1e-4 * i * i;
  x[50] = -0.0;
  x[51] = 0.0;  // equal extremes of either sign are selected as the whole call does
  ForEachLayoutAndSpan(
      static_cast<int>(x.size()), {1, 3}, {2, 11, 35}, {1, 3, 4, 7, 64},
      [&](const WindowLayout& layout, int span) {
        const int n = layout.count;
        std::vector<double> mx(n), mn(n), sd(n), mean(n), sums(n);
        WindowStats(x.data(), layout, mx.data(), mn.data(), sd.data(), mean.data());
        WindowSums(x.data(), layout, 1, layout.length - 1, sums.data());
        std::vector<double> smx(n), smn(n), ssd(n), smean(n), ssums(n);
        MeanCarry carry;
        for (int first = 0; first < n; first += span) {
          const WindowRange range{first, std::min(span, n - first)};
          WindowStats(x.data(), layout, range, &carry, smx.data() + first, smn.data() + first,
                      ssd.data() + first, smean.data() + first);
          WindowSums(x.data(), layout, range, 1, layout.length - 1, ssums.data() + first);
        }
        for (int k = 0; k < n; ++k) {
          ASSERT_EQ(std::signbit(smx[k]), std::signbit(mx[k])) << "window " << k;
          ASSERT_EQ(smx[k], mx[k]) << "window " << k;
          ASSERT_EQ(smn[k], mn[k]) << "window " << k;
          ASSERT_EQ(smean[k], mean[k]) << "window " << k;
          ASSERT_EQ(ssd[k], sd[k]) << "window " << k;
          ASSERT_EQ(ssums[k], sums[k]) << "window " << k;
        }
        // Back to an earlier span: the carry restarts from frame 0.
        const int back = n / 3;
        const WindowRange range{back, std::min(span, n - back)};
        std::vector<double> again(range.count);
        WindowStats(x.data(), layout, range, &carry, nullptr, nullptr, nullptr, again.data());
        for (int k = 0; k < range.count; ++k) ASSERT_EQ(again[k], mean[back + k]);
      });
}

// A span holding only the frames FramesRead names (every other value NaN,
// so a read outside would show) gives the whole series' statistics.
TEST(WindowStats, ASpanOfTheFramesReadIsEnough) {
  std::vector<double> x(157);
  for (size_t i = 0; i < x.size(); ++i) x[i] = 2.0 + std::cos(0.21 * i) + 1e-3 * i;
  const double nan = std::nan("");
  ForEachLayoutAndSpan(static_cast<int>(x.size()), {1, 4}, {3, 30}, {1, 5, 40},
                       [&](const WindowLayout& layout, int span) {
                         const int n = layout.count;
                         std::vector<double> mx(n), mn(n), sd(n), mean(n), sums(n);
                         WindowStats(x.data(), layout, mx.data(), mn.data(), sd.data(),
                                     mean.data());
                         WindowSums(x.data(), layout, 0, layout.length, sums.data());
                         MeanCarry carry;
                         for (int first = 0; first < n; first += span) {
                           const WindowRange range{first, std::min(span, n - first)};
                           const WindowRange frames = FramesRead(layout, range);
                           ASSERT_GE(frames.first, 0);
                           ASSERT_LE(frames.first + frames.count, static_cast<int>(x.size()));
                           // The span's frames copied out, between NaNs.
                           std::vector<double> held(x.size() + 2, nan);
                           std::copy(x.begin() + frames.first,
                                     x.begin() + frames.first + frames.count, held.begin() + 1);
                           const SeriesSpan part{held.data() + 1, frames.first, frames.count, x[0]};
                           std::vector<double> smx(range.count), smn(range.count), ssd(range.count),
                               smean(range.count), ssums(range.count);
                           WindowStats(part, layout, range, &carry, smx.data(), smn.data(),
                                       ssd.data(), smean.data());
                           WindowSums(part, layout, range, 0, layout.length, ssums.data());
                           for (int k = 0; k < range.count; ++k) {
                             ASSERT_EQ(smx[k], mx[first + k]) << "window " << first + k;
                             ASSERT_EQ(smn[k], mn[first + k]) << "window " << first + k;
                             ASSERT_EQ(smean[k], mean[first + k]) << "window " << first + k;
                             ASSERT_EQ(ssd[k], sd[first + k]) << "window " << first + k;
                             ASSERT_EQ(ssums[k], sums[first + k]) << "window " << first + k;
                           }
                         }
                       });
}

}  // namespace
}  // namespace circumplex::features_internal
