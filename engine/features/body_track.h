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
#include <functional>
#include <vector>

#include "engine/common/span.h"
#include "engine/common/status.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"

namespace circumplex {

struct BodyTrack {
  int num_frames = 0;  // the clip's frames, whether or not all are held
  double frame_time_s = 0.0;
  // The first frame held: positions and side_axes hold frames [first_frame,
  // first_frame + held_frames()) of the clip's num_frames. 0 and every frame
  // but for one span's track of a long clip (BuildBodyTrackSpan), whose
  // readers must keep to the frames it holds.
  int first_frame = 0;
  // False for a missing optional part (toes); its positions are zero.
  std::array<bool, kNumBodyParts> present{};
  // positions[(frame - first_frame) * kNumBodyParts + part], body heights.
  std::vector<Eigen::Vector3d> positions;
  // Per frame (side_axes[frame - first_frame]): unit horizontal (x, y)
  // vector from the right hip to the left hip, the pelvis heading's
  // sideways axis (see ComputeSideAxes).
  std::vector<Eigen::Vector2d> side_axes;

  int held_frames() const { return static_cast<int>(side_axes.size()); }
  // The parts of a held frame, kNumBodyParts of them.
  const Eigen::Vector3d* frame_parts(int frame) const {
    return positions.data() + static_cast<size_t>(frame - first_frame) * kNumBodyParts;
  }
  const Eigen::Vector3d& at(int frame, BodyPart part) const {
    return frame_parts(frame)[static_cast<int>(part)];
  }
  const Eigen::Vector2d& side_axis(int frame) const { return side_axes[frame - first_frame]; }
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

// Fills track->side_axes (a track holding every frame). The hip-to-hip
// vector projected on the ground defines the heading; when it is degenerate
// (hips one above the other, shorter than 1e-6 body heights horizontally)
// the shoulders' vector is used, and when that is degenerate too the
// previous frame's axis is carried forward (before the first usable frame,
// that frame's axis; the world x axis if no frame has one).
void ComputeSideAxes(BodyTrack* track);

// ComputeSideAxes' axes from a clip's frames given one at a time in order
// (each frame's parts in track coordinates, TrackFrameConverter), so a
// caller need not hold the whole track to have them: the same axes to the
// bit. What it holds is the axes themselves.
class SideAxesBuilder {
 public:
  explicit SideAxesBuilder(int num_frames);
  // The next frame's kNumBodyParts parts.
  void Add(const Eigen::Vector3d* parts);
  // Every frame's axis, once num_frames frames are in.
  std::vector<Eigen::Vector2d> Finish();

 private:
  std::vector<Eigen::Vector2d> axes_;
  int next_ = 0;
  int first_valid_ = -1;
  int last_valid_ = -1;
};

// The conversion of one frame's world positions into the track's
// coordinates, BuildBodyTrack's own, for callers that take the frames one at
// a time (a long clip's analysis, which never holds its whole track).
class TrackFrameConverter {
 public:
  // Errors as BuildBodyTrack's.
  static Result<TrackFrameConverter> Make(const Clip& clip, const HumanoidMap& map,
                                          const BodyMetrics& body);
  // One frame's world positions (the clip's num_joints) into out[part],
  // kNumBodyParts of them; a missing part's is zero.
  void Convert(const Eigen::Vector3d* world, Eigen::Vector3d* out) const;
  const std::array<bool, kNumBodyParts>& present() const { return present_; }

 private:
  TrackFrameConverter(const HumanoidMap& map, const BodyMetrics& body);

  HumanoidMap map_;
  BodyMetrics body_;
  std::array<bool, kNumBodyParts> present_{};
  int ax_ = 0, ay_ = 0;
  double inv_height_ = 0.0;
};

// Every frame of `clip` in order, by forward kinematics one frame at a
// time: frame(f, world, parts) with the frame's world positions
// (num_joints) and its parts in track coordinates (kNumBodyParts,
// TrackFrameConverter's), for callers that take what they need of a long
// clip frame by frame rather than holding its track. Stops at frame's first
// error. Errors as TrackFrameConverter::Make's.
Status ForEachTrackFrame(const Clip& clip, const HumanoidMap& map, const BodyMetrics& body,
                         const std::function<Status(int f, Span<const Eigen::Vector3d> world,
                                                    const Eigen::Vector3d* parts)>& frame);

// The track of frames [first, first + count) of the clip only (first_frame
// = first, num_frames the clip's), by forward kinematics of those frames:
// at every frame it holds, the whole clip's track (BuildBodyTrack) to the
// bit. The side axes depend on the frames before (ComputeSideAxes carries
// them), so the caller gives the whole clip's (SideAxesBuilder), of which
// the span's are copied. Errors as BuildBodyTrack's, and for a range
// outside the clip or side axes that do not fit it.
Result<BodyTrack> BuildBodyTrackSpan(const Clip& clip, const HumanoidMap& map,
                                     const BodyMetrics& body, Span<const Eigen::Vector2d> side_axes,
                                     int first, int count);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_FEATURES_BODY_TRACK_H_
