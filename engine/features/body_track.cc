#include "engine/features/body_track.h"

#include <cmath>
#include <string>

#include "engine/motion/forward_kinematics.h"

namespace circumplex {
namespace {

// Horizontal extent below which a hip or shoulder vector gives no heading,
// body heights.
constexpr double kMinAxisLengthBh = 1e-6;

Status CheckInputs(const Clip& clip, const HumanoidMap& map, const BodyMetrics& body) {
  for (int p = 0; p < kNumBodyParts; ++p) {
    const BodyPart part = static_cast<BodyPart>(p);
    const int joint = map.joint[p];
    if (joint == -1 && IsOptionalBodyPart(part)) continue;
    if (joint < 0 || joint >= clip.num_joints()) {
      return InvalidArgumentError(std::string("humanoid map: body part '") + BodyPartName(part) +
                                  "' names joint " + std::to_string(joint) + ", the skeleton has " +
                                  std::to_string(clip.num_joints()));
    }
  }
  if (!std::isfinite(body.height_units) || body.height_units <= 0.0) {
    return InvalidArgumentError("body height must be positive, got " +
                                std::to_string(body.height_units));
  }
  if (body.up_axis < 0 || body.up_axis > 2) {
    return InvalidArgumentError("up axis must be 0, 1 or 2, got " + std::to_string(body.up_axis));
  }
  if (body.up_sign != 1.0 && body.up_sign != -1.0) {
    return InvalidArgumentError("up sign must be +1 or -1, got " + std::to_string(body.up_sign));
  }
  if (!std::isfinite(body.floor_height_units)) {
    return InvalidArgumentError("floor height is not finite");
  }
  return Status::Ok();
}

// Horizontal (x, y) of a track point, and whether it is long enough to be an
// axis.
bool HorizontalAxis(const Eigen::Vector3d& from, const Eigen::Vector3d& to, Eigen::Vector2d* axis) {
  const Eigen::Vector2d d(to.x() - from.x(), to.y() - from.y());
  const double n = d.norm();
  if (!(n > kMinAxisLengthBh)) return false;
  *axis = d / n;
  return true;
}

// A track of the clip's frames, its parts converted from the world
// positions `frame_world(f)` returns for each frame f in turn (the clip's
// num_joints positions of that frame).
template <typename FrameWorld>
BodyTrack ConvertTrack(const Clip& clip, const HumanoidMap& map, const BodyMetrics& body,
                       FrameWorld frame_world) {
  BodyTrack track;
  track.num_frames = clip.num_frames();
  track.frame_time_s = clip.frame_time_s();
  for (int p = 0; p < kNumBodyParts; ++p) track.present[p] = map.joint[p] >= 0;

  // Horizontal axes follow the up axis cyclically, so (x, y, up) is a
  // right-handed frame for up_sign = +1; with -1 it is mirrored, which no
  // feature can see (distances, volumes and areas are unsigned).
  const int up = body.up_axis;
  const int ax = (up + 1) % 3;
  const int ay = (up + 2) % 3;
  const double inv_height = 1.0 / body.height_units;
  track.positions.assign(static_cast<size_t>(track.num_frames) * kNumBodyParts,
                         Eigen::Vector3d::Zero());
  for (int f = 0; f < track.num_frames; ++f) {
    const Eigen::Vector3d* world = frame_world(f);
    Eigen::Vector3d* out = track.positions.data() + static_cast<size_t>(f) * kNumBodyParts;
    for (int p = 0; p < kNumBodyParts; ++p) {
      if (!track.present[p]) continue;
      const Eigen::Vector3d& w = world[map.joint[p]];
      out[p] = Eigen::Vector3d(w[ax] * inv_height, w[ay] * inv_height,
                               body.HeightAboveFloor(w) * inv_height);
    }
  }
  ComputeSideAxes(&track);
  return track;
}

}  // namespace

Result<BodyTrack> BuildBodyTrack(const Clip& clip, const HumanoidMap& map,
                                 const BodyMetrics& body) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckInputs(clip, map, body));
  // Forward kinematics one frame at a time into a frame-sized scratch, not
  // the whole clip's world positions (half the decoded clip for 6-channel
  // joints): the per-frame arithmetic is ComputeWorldPositions' own.
  const size_t joints = static_cast<size_t>(clip.num_joints());
  std::vector<Eigen::Vector3d> positions(joints);
  std::vector<Eigen::Quaterniond> rotations(joints);
  return ConvertTrack(clip, map, body, [&](int f) {
    ComputeFramePose(clip, f, Span<Eigen::Vector3d>(positions),
                     Span<Eigen::Quaterniond>(rotations));
    return positions.data();
  });
}

Result<BodyTrack> BuildBodyTrack(const Clip& clip, const HumanoidMap& map, const BodyMetrics& body,
                                 Span<const Eigen::Vector3d> world_positions) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckInputs(clip, map, body));
  const size_t joints = static_cast<size_t>(clip.num_joints());
  if (world_positions.size() != joints * static_cast<size_t>(clip.num_frames())) {
    return InvalidArgumentError("body track: " + std::to_string(world_positions.size()) +
                                " world positions for " + std::to_string(clip.num_frames()) +
                                " frames of " + std::to_string(joints) + " joints");
  }
  return ConvertTrack(clip, map, body, [&](int f) {
    return world_positions.data() + static_cast<size_t>(f) * joints;
  });
}

void ComputeSideAxes(BodyTrack* track) {
  const int n = track->num_frames;
  track->side_axes.assign(n, Eigen::Vector2d::UnitX());
  std::vector<char> valid(n, 0);
  int last_valid = -1;
  for (int f = 0; f < n; ++f) {
    Eigen::Vector2d axis;
    if (HorizontalAxis(track->at(f, BodyPart::kRightHip), track->at(f, BodyPart::kLeftHip),
                       &axis) ||
        HorizontalAxis(track->at(f, BodyPart::kRightShoulder),
                       track->at(f, BodyPart::kLeftShoulder), &axis)) {
      track->side_axes[f] = axis;
      valid[f] = 1;
      last_valid = f;
    } else if (last_valid >= 0) {
      track->side_axes[f] = track->side_axes[last_valid];  // carried forward
    }
  }
  // Frames before the first valid one take its axis.
  int first_valid = -1;
  for (int f = 0; f < n && first_valid < 0; ++f) {
    if (valid[f]) first_valid = f;
  }
  for (int f = 0; f < first_valid; ++f) track->side_axes[f] = track->side_axes[first_valid];
}

}  // namespace circumplex
