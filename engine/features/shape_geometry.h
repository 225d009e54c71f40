// Internal: the geometry behind the Shape and Space features, bounding-box
// volumes in the body's own frame and the area a ground path covers.
//
// Boxes are aligned with the up axis and the pelvis heading (BodyTrack's side
// axis), so neither where the character stands nor which way it faces
// changes a volume, and a point set that merely turns keeps its box. Areas
// are convex-hull areas, which need no heading.
#ifndef CIRCUMPLEX_ENGINE_FEATURES_SHAPE_GEOMETRY_H_
#define CIRCUMPLEX_ENGINE_FEATURES_SHAPE_GEOMETRY_H_

#include <Eigen/Core>
#include <vector>

#include "engine/features/body_track.h"
#include "engine/features/window_stats.h"

namespace circumplex::features_internal {

// A set of body parts (missing optional parts are skipped).
struct PartSet {
  const BodyPart* parts;
  int count;
};

// Volume (body heights^3) of the box around `set` at `frame`, with axes
// the frame's side axis, the horizontal axis orthogonal to it, and up.
double FrameBoxVolume(const BodyTrack& track, int frame, PartSet set);

// For each window: volume (body heights^3) of the box around every present
// body part over every frame of the window, with axes from the window's
// centre frame (the space the body sweeps during the window).
void WindowSweptVolumes(const BodyTrack& track, const WindowLayout& layout, double* out);

// Area of the convex hull of 2-D points (any order, duplicates allowed);
// 0 for fewer than three non-collinear points.
double ConvexHullArea(std::vector<Eigen::Vector2d> points);

// hull_areas[s] = convex-hull area of path[s .. s + span - 1] for every
// s in 0 .. path.size() - span (span >= 1). Keeps the span's points sorted
// as it slides, so each step costs O(span) instead of a sort.
void SlidingHullAreas(const std::vector<Eigen::Vector2d>& path, int span,
                      std::vector<double>* hull_areas);

}  // namespace circumplex::features_internal

#endif  // CIRCUMPLEX_ENGINE_FEATURES_SHAPE_GEOMETRY_H_
