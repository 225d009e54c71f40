#include "engine/features/body_track.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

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

// A track of the clip's frames [first, first + count) (all of them for a
// whole track), its parts converted from the world positions
// `frame_world(f)` returns for each of those frames f in turn (the clip's
// num_joints positions of that frame).
template <typename FrameWorld>
BodyTrack ConvertTrack(const Clip& clip, const TrackFrameConverter& convert, int first, int count,
                       FrameWorld frame_world) {
  BodyTrack track;
  track.num_frames = clip.num_frames();
  track.frame_time_s = clip.frame_time_s();
  track.first_frame = first;
  track.present = convert.present();
  track.positions.resize(static_cast<size_t>(count) * kNumBodyParts);
  for (int f = first; f < first + count; ++f) {
    convert.Convert(frame_world(f),
                    track.positions.data() + static_cast<size_t>(f - first) * kNumBodyParts);
  }
  return track;
}

}  // namespace

TrackFrameConverter::TrackFrameConverter(const HumanoidMap& map, const BodyMetrics& body)
    : map_(map), body_(body) {
  for (int p = 0; p < kNumBodyParts; ++p) present_[p] = map.joint[p] >= 0;
  // Horizontal axes follow the up axis cyclically, so (x, y, up) is a
  // right-handed frame for up_sign = +1; with -1 it is mirrored, which no
  // feature can see (distances, volumes and areas are unsigned).
  ax_ = (body.up_axis + 1) % 3;
  ay_ = (body.up_axis + 2) % 3;
  inv_height_ = 1.0 / body.height_units;
}

Result<TrackFrameConverter> TrackFrameConverter::Make(const Clip& clip, const HumanoidMap& map,
                                                      const BodyMetrics& body) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckInputs(clip, map, body));
  return TrackFrameConverter(map, body);
}

void TrackFrameConverter::Convert(const Eigen::Vector3d* world, Eigen::Vector3d* out) const {
  for (int p = 0; p < kNumBodyParts; ++p) {
    if (!present_[p]) {
      out[p] = Eigen::Vector3d::Zero();
      continue;
    }
    const Eigen::Vector3d& w = world[map_.joint[p]];
    out[p] = Eigen::Vector3d(w[ax_] * inv_height_, w[ay_] * inv_height_,
                             body_.HeightAboveFloor(w) * inv_height_);
  }
}

Result<BodyTrack> BuildBodyTrack(const Clip& clip, const HumanoidMap& map,
                                 const BodyMetrics& body) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const TrackFrameConverter convert,
                              TrackFrameConverter::Make(clip, map, body));
  // Forward kinematics one frame at a time into a frame-sized scratch, not
  // the whole clip's world positions (half the decoded clip for 6-channel
  // joints): the per-frame arithmetic is ComputeWorldPositions' own.
  const size_t joints = static_cast<size_t>(clip.num_joints());
  std::vector<Eigen::Vector3d> positions(joints);
  std::vector<Eigen::Quaterniond> rotations(joints);
  BodyTrack track = ConvertTrack(clip, convert, 0, clip.num_frames(), [&](int f) {
    ComputeFramePose(clip, f, Span<Eigen::Vector3d>(positions),
                     Span<Eigen::Quaterniond>(rotations));
    return positions.data();
  });
  ComputeSideAxes(&track);
  return track;
}

Result<BodyTrack> BuildBodyTrack(const Clip& clip, const HumanoidMap& map, const BodyMetrics& body,
                                 Span<const Eigen::Vector3d> world_positions) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const TrackFrameConverter convert,
                              TrackFrameConverter::Make(clip, map, body));
  const size_t joints = static_cast<size_t>(clip.num_joints());
  if (world_positions.size() != joints * static_cast<size_t>(clip.num_frames())) {
    return InvalidArgumentError("body track: " + std::to_string(world_positions.size()) +
                                " world positions for " + std::to_string(clip.num_frames()) +
                                " frames of " + std::to_string(joints) + " joints");
  }
  BodyTrack track = ConvertTrack(clip, convert, 0, clip.num_frames(), [&](int f) {
    return world_positions.data() + static_cast<size_t>(f) * joints;
  });
  ComputeSideAxes(&track);
  return track;
}

Result<BodyTrack> BuildBodyTrackSpan(const Clip& clip, const HumanoidMap& map,
                                     const BodyMetrics& body, Span<const Eigen::Vector2d> side_axes,
                                     int first, int count) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const TrackFrameConverter convert,
                              TrackFrameConverter::Make(clip, map, body));
  const int n = clip.num_frames();
  if (first < 0 || count < 0 || first > n - count) {
    return InvalidArgumentError("body track: frames " + std::to_string(first) + " to " +
                                std::to_string(first + count - 1) + " of a clip of " +
                                std::to_string(n));
  }
  if (side_axes.size() != static_cast<size_t>(n)) {
    return InvalidArgumentError("body track: " + std::to_string(side_axes.size()) +
                                " side axes for " + std::to_string(n) + " frames");
  }
  const size_t joints = static_cast<size_t>(clip.num_joints());
  std::vector<Eigen::Vector3d> positions(joints);
  std::vector<Eigen::Quaterniond> rotations(joints);
  BodyTrack track = ConvertTrack(clip, convert, first, count, [&](int f) {
    ComputeFramePose(clip, f, Span<Eigen::Vector3d>(positions),
                     Span<Eigen::Quaterniond>(rotations));
    return positions.data();
  });
  track.side_axes.assign(side_axes.begin() + first, side_axes.begin() + first + count);
  return track;
}

SideAxesBuilder::SideAxesBuilder(int num_frames)
    : axes_(static_cast<size_t>(std::max(0, num_frames)), Eigen::Vector2d::UnitX()) {}

void SideAxesBuilder::Add(const Eigen::Vector3d* parts) {
  const int f = next_++;
  const auto part = [parts](BodyPart p) -> const Eigen::Vector3d& {
    return parts[static_cast<int>(p)];
  };
  Eigen::Vector2d axis;
  if (HorizontalAxis(part(BodyPart::kRightHip), part(BodyPart::kLeftHip), &axis) ||
      HorizontalAxis(part(BodyPart::kRightShoulder), part(BodyPart::kLeftShoulder), &axis)) {
    axes_[f] = axis;
    if (first_valid_ < 0) first_valid_ = f;
    last_valid_ = f;
  } else if (last_valid_ >= 0) {
    axes_[f] = axes_[last_valid_];  // carried forward
  }
}

std::vector<Eigen::Vector2d> SideAxesBuilder::Finish() {
  // Frames before the first valid one take its axis.
  for (int f = 0; f < first_valid_; ++f) axes_[f] = axes_[first_valid_];
  return std::move(axes_);
}

void ComputeSideAxes(BodyTrack* track) {
  SideAxesBuilder axes(track->num_frames);
  for (int f = 0; f < track->num_frames; ++f) axes.Add(track->frame_parts(f));
  track->side_axes = axes.Finish();
}

Status ForEachTrackFrame(const Clip& clip, const HumanoidMap& map, const BodyMetrics& body,
                         const std::function<Status(int f, Span<const Eigen::Vector3d> world,
                                                    const Eigen::Vector3d* parts)>& frame) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const TrackFrameConverter convert,
                              TrackFrameConverter::Make(clip, map, body));
  const size_t joints = static_cast<size_t>(clip.num_joints());
  std::vector<Eigen::Vector3d> world(joints);
  std::vector<Eigen::Quaterniond> rotations(joints);
  Eigen::Vector3d parts[kNumBodyParts];
  for (int f = 0; f < clip.num_frames(); ++f) {
    ComputeFramePose(clip, f, Span<Eigen::Vector3d>(world), Span<Eigen::Quaterniond>(rotations));
    convert.Convert(world.data(), parts);
    CIRCUMPLEX_RETURN_IF_ERROR(frame(f, Span<const Eigen::Vector3d>(world), parts));
  }
  return Status::Ok();
}

}  // namespace circumplex
