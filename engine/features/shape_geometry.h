// Internal: the geometry behind the Shape and Space features, bounding-box
// volumes in the body's own frame and the area a ground path covers.
//
// Boxes are aligned with the up axis and the pelvis heading (BodyTrack's side
// axis), so neither where the character stands nor which way it faces
// changes a volume, and a point set that merely turns keeps its box. Areas
// are convex-hull areas, which need no heading.
//
// The templates serve both the sliding double path and the window
// evaluator (T = double or ceres::Jet). Which point is a box's extreme or a
// hull's vertex is always decided on values (a Jet's derivative never picks
// a point); the volume or area is then a product or shoelace sum of the
// selected points in T, so it carries their derivatives.
#ifndef CIRCUMPLEX_ENGINE_FEATURES_SHAPE_GEOMETRY_H_
#define CIRCUMPLEX_ENGINE_FEATURES_SHAPE_GEOMETRY_H_

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "engine/features/body_track.h"
#include "engine/features/track_view_t.h"
#include "engine/features/window_stats.h"

namespace circumplex::features_internal {

// A set of body parts (missing optional parts are skipped).
struct PartSet {
  const BodyPart* parts;
  int count;
};

// Coordinate `axis` of a (relative) position d in a box frame: 0 along the
// side axis u, 1 along the horizontal axis orthogonal to it (u turned +90
// degrees about up), 2 up.
template <typename T>
T BoxCoordinate(int axis, const Eigen::Vector2d& u, const Vec3T<T>& d) {
  switch (axis) {
    case 0: return u.x() * d.x() + u.y() * d.y();
    case 1: return -u.y() * d.x() + u.x() * d.y();
    default: return d.z();
  }
}

// Volume (body heights^3) of the box around `set` at `frame`, with axes
// the frame's side axis, the horizontal axis orthogonal to it, and up;
// coordinates relative to the pelvis keep the products small far from the
// origin. The sliding path's version (any View, used with doubles).
template <typename View>
typename View::Scalar FrameBoxVolumeT(const View& track, int frame, PartSet set) {
  using T = typename View::Scalar;
  const Eigen::Vector2d& u = track.side_axes[frame];
  constexpr double kInf = std::numeric_limits<double>::infinity();
  T lo[3] = {T(kInf), T(kInf), T(kInf)};
  T hi[3] = {T(-kInf), T(-kInf), T(-kInf)};
  for (int i = 0; i < set.count; ++i) {
    if (!track.has(set.parts[i])) continue;
    const Vec3T<T> d = track.Diff(frame, set.parts[i], BodyPart::kPelvis);
    const T c[3] = {BoxCoordinate(0, u, d), BoxCoordinate(1, u, d), BoxCoordinate(2, u, d)};
    for (int a = 0; a < 3; ++a) {
      if constexpr (std::is_same_v<T, double>) {
        lo[a] = std::min(lo[a], c[a]);  // minsd/maxsd: selection by value, branch-free
        hi[a] = std::max(hi[a], c[a]);
      } else {
        lo[a] = ScalarValue(c[a]) < ScalarValue(lo[a]) ? c[a] : lo[a];
        hi[a] = ScalarValue(hi[a]) < ScalarValue(c[a]) ? c[a] : hi[a];
      }
    }
  }
  if (!(ScalarValue(hi[0]) >= ScalarValue(lo[0]))) return T(0.0);  // empty set
  return (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
}

// The parts at the low and high end of each axis of a frame's box
// (window_evaluator_impl.h chooses them on the double values); lo[0] < 0 when
// no part of the set is present.
struct BoxSelection {
  int lo[3] = {-1, -1, -1};
  int hi[3] = {-1, -1, -1};
};

// The selected box's volume in T: each extent is the coordinate of the
// difference of its two extreme parts, so only those points are evaluated,
// and an extent between two constant parts (View::varies false) in double
// (the Jet path; equal to FrameBoxVolumeT up to rounding).
template <typename View>
typename View::Scalar SelectedBoxVolume(const View& track, int frame, const BoxSelection& s) {
  using T = typename View::Scalar;
  if (s.lo[0] < 0) return T(0.0);
  const Eigen::Vector2d& u = track.side_axes[frame];
  double constant = 1.0;  // product of the constant extents
  T varying(1.0);         // product of the others
  bool any_varying = false;
  for (int a = 0; a < 3; ++a) {
    const BodyPart hi = static_cast<BodyPart>(s.hi[a]), lo = static_cast<BodyPart>(s.lo[a]);
    if (!track.varies(hi) && !track.varies(lo)) {
      constant *= BoxCoordinate(a, u, track.ValueDiff(frame, hi, lo));
    } else if (!any_varying) {
      varying = track.BoxExtent(frame, a, u, hi, lo);
      any_varying = true;
    } else {
      varying = varying * track.BoxExtent(frame, a, u, hi, lo);
    }
  }
  if (!any_varying) return T(constant);
  return varying * constant;
}

// For each window: volume (body heights^3) of the box around every present
// body part over every frame of the window, with axes from the window's
// centre frame (the space the body sweeps during the window).
void WindowSweptVolumes(const BodyTrack& track, const WindowLayout& layout, double* out);
// The same for the windows of `range` (out[k - range.first]), reading and
// holding only the frames they need: FramesRead(layout, range), which a
// span's track (BodyTrack::first_frame) may be all that holds.
void WindowSweptVolumes(const BodyTrack& track, const WindowLayout& layout, WindowRange range,
                        double* out);

// z of (a - o) x (b - o); positive when o, a, b turn counter-clockwise.
template <typename T>
T Cross2(const Vec2T<T>& o, const Vec2T<T>& a, const Vec2T<T>& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

inline bool LexLess(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
}

// Andrew's monotone chain over n points sorted lexicographically (values:
// selection only). Writes the hull's vertices, as positions in that order,
// to hull[0 .. k-1] (room for 2n), hull[k - 1] repeating hull[0], and
// returns k; 0 for fewer than 3 points. Collinear points are dropped, so a
// straight path has area 0. `stack` (room for 2n) receives the hull's
// points in the same order (stack[i] = sorted[hull[i]]), so the turn tests
// read contiguous memory and HullArea can take them directly.
// kPositions = false skips `hull` (may be null) when only the points matter.
template <bool kPositions = true>
int HullChain(const Eigen::Vector2d* sorted, int n, int* hull, Eigen::Vector2d* stack) {
  if (n < 3) return 0;
  int k = 0;
  for (int i = 0; i < n; ++i) {  // lower chain
    while (k >= 2 && Cross2<double>(stack[k - 2], stack[k - 1], sorted[i]) <= 0.0) --k;
    stack[k] = sorted[i];
    if constexpr (kPositions) hull[k] = i;
    ++k;
  }
  for (int i = n - 2, lower = k + 1; i >= 0; --i) {  // upper chain
    while (k >= lower && Cross2<double>(stack[k - 2], stack[k - 1], sorted[i]) <= 0.0) --k;
    stack[k] = sorted[i];
    if constexpr (kPositions) hull[k] = i;
    ++k;
  }
  return k;
}

// Area of a hull of k positions from HullChain (k == 0: none), vertex(i)
// giving the Vec2T<T> of the i-th hull position. Shoelace about the first
// vertex keeps the products small when the points are far from the origin.
template <typename T, typename VertexAt>
T HullArea(int k, VertexAt vertex) {
  using std::abs;
  T twice_area(0.0);
  for (int i = 1; i + 1 < k - 1; ++i) twice_area += Cross2<T>(vertex(0), vertex(i), vertex(i + 1));
  return 0.5 * abs(twice_area);
}

// Area of the convex hull of 2-D points (any order, duplicates allowed);
// 0 for fewer than three non-collinear points.
double ConvexHullArea(std::vector<Eigen::Vector2d> points);

// Calls visit(s, hull, k) for every start s in [first, last] with the hull
// of path[s .. s + span - 1] (span >= 1; path holds last + span points):
// hull[0 .. k - 1] are indices into path, laid out as HullChain's. Keeps
// the span's indices sorted as it slides, so each step costs O(span)
// instead of a sort; the index leaving is removed exactly (not an equal
// copy), so each vertex is the path point it claims to be.
template <typename Visit>
void ForEachSpanHull(const Eigen::Vector2d* path, int first, int last, int span, Visit visit) {
  if (span < 1 || last < first) return;
  auto less = [path](int a, int b) { return LexLess(path[a], path[b]); };
  std::vector<int> sorted(span);
  std::iota(sorted.begin(), sorted.end(), first);
  std::stable_sort(sorted.begin(), sorted.end(), less);
  const size_t room = 2 * static_cast<size_t>(span);
  std::vector<int> chain(room), hull(room);
  std::vector<Eigen::Vector2d> points(span), stack(room);
  for (int s = first;; ++s) {
    for (int i = 0; i < span; ++i) points[i] = path[sorted[i]];
    const int k = HullChain(points.data(), span, chain.data(), stack.data());
    for (int i = 0; i < k; ++i) hull[i] = sorted[chain[i]];
    visit(s, static_cast<const int*>(hull.data()), k);
    if (s == last) break;
    // Drop index s, add index s + span.
    auto it = std::lower_bound(sorted.begin(), sorted.end(), s, less);
    while (*it != s) ++it;
    sorted.erase(it);
    const int entering = s + span;
    sorted.insert(std::upper_bound(sorted.begin(), sorted.end(), entering, less), entering);
  }
}

// hull_areas[s] = convex-hull area of path[s .. s + span - 1] for every
// s in 0 .. path.size() - span (span >= 1); empty when span > path.size().
void SlidingHullAreas(const std::vector<Eigen::Vector2d>& path, int span,
                      std::vector<double>* hull_areas);

}  // namespace circumplex::features_internal

#endif  // CIRCUMPLEX_ENGINE_FEATURES_SHAPE_GEOMETRY_H_
