#include "engine/synthesis/warped_reference.h"

#include <algorithm>

#include "engine/motion/resample.h"

namespace circumplex {

WarpedReference::WarpedReference(const Clip& clip) : clip_(clip) {}

int WarpedReference::FramesAt(int level) const {
  return level == 0 ? clip_.num_frames() : warps_[level - 1].timing.frames;
}

int WarpedReference::num_frames() const { return FramesAt(static_cast<int>(warps_.size())); }

Status WarpedReference::AddTempo(double tempo) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(TimeWarp warp, TimeWarp::Uniform(tempo));
  if (warp.IsIdentity()) return Status::Ok();
  // ApplyTimeWarp's plan for the reference so far, a clip of FramesAt
  // frames (Clip::duration_s).
  const int frames = num_frames();
  const double duration = frames > 1 ? (frames - 1) * frame_time_s() : 0.0;
  CIRCUMPLEX_ASSIGN_OR_RETURN(WarpTiming timing, PlanTimeWarp(duration, frame_time_s(), warp));
  Warp w{std::move(warp), timing, {}};
  for (Pose& pose : w.poses) {
    pose.rotations.resize(clip_.num_joints());
    pose.translations.resize(clip_.skeleton().num_translated_joints());
  }
  warps_.push_back(std::move(w));
  return Status::Ok();
}

WarpedReference::FrameView WarpedReference::Frame(int level, int k) {
  if (level == 0) {
    const size_t slots = static_cast<size_t>(clip_.skeleton().num_translated_joints());
    return FrameView{&clip_.local_rotation(k, 0), clip_.translations().data() + k * slots};
  }
  Warp& w = warps_[level - 1];
  ++reads_;
  for (Pose& pose : w.poses) {
    if (pose.frame == k) {
      pose.used = reads_;
      return FrameView{pose.rotations.data(), pose.translations.data()};
    }
  }
  // SampleClipAt on the previous level's clip: the two frames the time
  // falls between, blended. The second read cannot evict the first: both
  // are the newest of their level.
  const FrameBlend blend =
      BlendAt(w.timing.InputTime(w.warp, k), frame_time_s(), FramesAt(level - 1));
  const FrameView a = Frame(level - 1, blend.first);
  const FrameView b = Frame(level - 1, blend.second);
  Pose& pose = *std::min_element(w.poses.begin(), w.poses.end(),
                                 [](const Pose& x, const Pose& y) { return x.used < y.used; });
  BlendFrames(clip_.num_joints(), clip_.skeleton().num_translated_joints(), a.rotations,
              b.rotations, a.translations, b.translations, blend.weight, pose.rotations.data(),
              pose.translations.data());
  // What Clip::Create stores of a rotation (ApplyTimeWarp makes its clip
  // with it): the quaternion over its norm. A slerp of unit quaternions is
  // finite and of norm 1 up to rounding, so Create's refusals cannot occur.
  for (Eigen::Quaterniond& q : pose.rotations) q.coeffs() /= q.norm();
  pose.frame = k;
  pose.used = ++reads_;
  return FrameView{pose.rotations.data(), pose.translations.data()};
}

const Eigen::Quaterniond* WarpedReference::rotations(int k) {
  return Frame(static_cast<int>(warps_.size()), k).rotations;
}

const Eigen::Vector3d* WarpedReference::translations(int k) {
  return Frame(static_cast<int>(warps_.size()), k).translations;
}

}  // namespace circumplex
