// The mapped body parts of a clip in a unit-free, up-aligned frame.
//
// Every feature works on this track, never on raw world positions, so the
// file's up axis, length unit and floor level are handled in one place.
// It is public because the stylizer builds a clip's track once and then
// displaces its control joints (pelvis, head, hands) to evaluate the
// features of edited windows (see window_evaluator.h).
// Coordinates are (x, y, h) in body heights: x and y along the two world
// axes orthogonal to the up axis, h the height above the floor. The track
// keeps the character's world position (velocities need it); features that
// must not see it take differences or work relative to the pelvis.
#ifndef CIRCUMPLEX_ENGINE_FEATURES_BODY_TRACK_H_
#define CIRCUMPLEX_ENGINE_FEATURES_BODY_TRACK_H_

#include <Eigen/Core>
#include <array>
#include <vector>

#include "engine/common/span.h"
#include "engine/common/status.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"

namespace circumplex {

struct BodyTrack {
  int num_frames = 0;
  double frame_time_s = 0.0;
  // False for a missing optional part (toes); its positions are zero.
  std::array<bool, kNumBodyParts> present{};
  // positions[frame * kNumBodyParts + part], body heights.
  std::vector<Eigen::Vector3d> positions;
  // Per frame: unit horizontal (x, y) vector from the right hip to the left
  // hip, the pelvis heading's sideways axis (see ComputeSideAxes).
  std::vector<Eigen::Vector2d> side_axes;

  const Eigen::Vector3d& at(int frame, BodyPart part) const {
    return positions[static_cast<size_t>(frame) * kNumBodyParts + static_cast<int>(part)];
  }
};

// Checks the map and body against the clip, runs forward kinematics and
// converts the mapped parts. Errors: a required part unmapped or a joint
// index outside the skeleton; a non-positive or non-finite height; an up
// axis outside 0..2 or an up sign other than +-1.
Result<BodyTrack> BuildBodyTrack(const Clip& clip, const HumanoidMap& map, const BodyMetrics& body);

// The same track from the clip's world positions already computed
// (ComputeWorldPositions' layout, num_frames * num_joints): a caller that
// needs them anyway saves a second forward-kinematics pass. Errors as above,
// and when `world_positions` does not fit the clip.
Result<BodyTrack> BuildBodyTrack(const Clip& clip, const HumanoidMap& map, const BodyMetrics& body,
                                 Span<const Eigen::Vector3d> world_positions);

// Fills track->side_axes. The hip-to-hip vector projected on the ground
// defines the heading; when it is degenerate (hips one above the other,
// shorter than 1e-6 body heights horizontally) the shoulders' vector is used,
// and when that is degenerate too the previous frame's axis is carried
// forward (before the first usable frame, that frame's axis; the world x axis
// if no frame has one).
void ComputeSideAxes(BodyTrack* track);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_FEATURES_BODY_TRACK_H_
