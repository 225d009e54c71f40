#include "engine/features/shape_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace circumplex::features_internal {
namespace {

// Area of the box around points (x[i], y[i]) with axes u and its normal,
// in one pass with the extremes of four lanes in fixed-size Eigen arrays
// (vector registers), so no projected temporaries are stored.
double HorizontalBoxArea(const double* x, const double* y, int count, const Eigen::Vector2d& u) {
  using Lanes = Eigen::Array<double, 4, 1>;
  using LanesMap = Eigen::Map<const Lanes>;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Lanes lo_a = Lanes::Constant(kInf), hi_a = Lanes::Constant(-kInf);
  Lanes lo_c = lo_a, hi_c = hi_a;
  const double ux = u.x(), uy = u.y();
  int i = 0;
  for (; i + 4 <= count; i += 4) {
    const Lanes px = LanesMap(x + i), py = LanesMap(y + i);
    const Lanes along = ux * px + uy * py;
    const Lanes across = ux * py - uy * px;
    lo_a = lo_a.min(along);
    hi_a = hi_a.max(along);
    lo_c = lo_c.min(across);
    hi_c = hi_c.max(across);
  }
  double lo_along = lo_a.minCoeff(), hi_along = hi_a.maxCoeff();
  double lo_across = lo_c.minCoeff(), hi_across = hi_c.maxCoeff();
  for (; i < count; ++i) {
    const double along = ux * x[i] + uy * y[i];
    const double across = ux * y[i] - uy * x[i];
    lo_along = std::min(lo_along, along);
    hi_along = std::max(hi_along, along);
    lo_across = std::min(lo_across, across);
    hi_across = std::max(hi_across, across);
  }
  return (hi_along - lo_along) * (hi_across - lo_across);
}

}  // namespace

void WindowSweptVolumes(const BodyTrack& track, const WindowLayout& layout, double* out) {
  WindowSweptVolumes(track, layout, WindowRange{0, layout.count}, out);
}

void WindowSweptVolumes(const BodyTrack& track, const WindowLayout& layout, WindowRange range,
                        double* out) {
  if (range.count <= 0) return;
  // Horizontal coordinates of the present parts as flat arrays, frame-major,
  // so a window's points are one contiguous run. Extents are differences of
  // projections, so they need no origin; heights need no heading and come
  // from per-frame extremes. Both cover the range's frames only: the
  // windows' frames for the boxes, what the sliding extremes read
  // (FramesRead) for the heights.
  int parts[kNumBodyParts];
  int num_parts = 0;
  for (int p = 0; p < kNumBodyParts; ++p) {
    if (track.present[p]) parts[num_parts++] = p;
  }
  const int f0 = layout.start(range.first);
  const int f1 = layout.start(range.first + range.count - 1) + layout.length;
  const WindowRange heights = FramesRead(layout, range);
  std::vector<double> xs(static_cast<size_t>(f1 - f0) * num_parts), ys(xs.size());
  std::vector<double> frame_low(heights.count), frame_high(heights.count);
  for (int f = heights.first; f < heights.first + heights.count; ++f) {
    const bool boxed = f >= f0 && f < f1;
    size_t i = boxed ? static_cast<size_t>(f - f0) * num_parts : 0;
    double low = std::numeric_limits<double>::infinity();
    double high = -low;
    const Eigen::Vector3d* frame = track.frame_parts(f);
    for (int j = 0; j < num_parts; ++j) {
      const Eigen::Vector3d& p = frame[parts[j]];
      if (boxed) {
        xs[i] = p.x();
        ys[i] = p.y();
        ++i;
      }
      low = std::min(low, p.z());
      high = std::max(high, p.z());
    }
    frame_low[f - heights.first] = low;
    frame_high[f - heights.first] = high;
  }
  std::vector<double> low(range.count), high(range.count);
  MeanCarry unused;  // extremes only: no means
  WindowStats(SeriesSpan{frame_low.data(), heights.first, heights.count, 0.0}, layout, range,
              &unused, nullptr, low.data(), nullptr, nullptr);
  WindowStats(SeriesSpan{frame_high.data(), heights.first, heights.count, 0.0}, layout, range,
              &unused, high.data(), nullptr, nullptr, nullptr);

  const int run = layout.length * num_parts;
  for (int k = 0; k < range.count; ++k) {
    const int window = range.first + k;
    const Eigen::Vector2d& u = track.side_axis(layout.center(window));
    const size_t begin = static_cast<size_t>(layout.start(window) - f0) * num_parts;
    out[k] = HorizontalBoxArea(xs.data() + begin, ys.data() + begin, run, u) * (high[k] - low[k]);
  }
}

double ConvexHullArea(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), LexLess);
  std::vector<Eigen::Vector2d> stack(2 * points.size());
  const int k =
      HullChain<false>(points.data(), static_cast<int>(points.size()), nullptr, stack.data());
  return HullArea<double>(k, [&](int i) -> const Eigen::Vector2d& { return stack[i]; });
}

void SlidingHullAreas(const std::vector<Eigen::Vector2d>& path, int span,
                      std::vector<double>* hull_areas) {
  const int n = static_cast<int>(path.size());
  hull_areas->clear();
  if (span < 1 || span > n) return;
  // The span's points kept sorted by value (ForEachSpanHull keeps indices,
  // which the evaluator needs for derivatives; the whole-clip path needs
  // only areas, and moving points directly is cheaper).
  std::vector<Eigen::Vector2d> sorted(path.begin(), path.begin() + span);
  std::sort(sorted.begin(), sorted.end(), LexLess);
  std::vector<Eigen::Vector2d> stack(2 * static_cast<size_t>(span));
  auto area = [&] {
    const int k = HullChain<false>(sorted.data(), span, nullptr, stack.data());
    return HullArea<double>(k, [&](int i) -> const Eigen::Vector2d& { return stack[i]; });
  };
  hull_areas->reserve(n - span + 1);
  hull_areas->push_back(area());
  for (int s = 1; s + span <= n; ++s) {
    // Drop path[s - 1] (any equal copy will do), add path[s + span - 1].
    sorted.erase(std::lower_bound(sorted.begin(), sorted.end(), path[s - 1], LexLess));
    const Eigen::Vector2d& entering = path[s + span - 1];
    sorted.insert(std::upper_bound(sorted.begin(), sorted.end(), entering, LexLess), entering);
    hull_areas->push_back(area());
  }
}

}  // namespace circumplex::features_internal
