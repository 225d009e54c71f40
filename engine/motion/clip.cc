#include "engine/motion/clip.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "engine/common/span.h"

namespace circumplex {
namespace {

// Frames from `first_frame` on: each rotation checked finite and non-zero,
// then divided by its norm.
Status NormalizeRotations(const Skeleton& skeleton, int first_frame,
                          Span<Eigen::Quaterniond> rotations) {
  const size_t joints = static_cast<size_t>(skeleton.num_joints());
  for (size_t i = 0; i < rotations.size(); ++i) {
    Eigen::Quaterniond& q = rotations[i];
    const double n = q.norm();
    if (!q.coeffs().allFinite() || n < 1e-9) {
      return InvalidArgumentError("frame " + std::to_string(first_frame + i / joints) +
                                  ", joint '" + skeleton.name(static_cast<int>(i % joints)) +
                                  "': rotation is not a finite non-zero quaternion");
    }
    q.coeffs() /= n;
  }
  return Status::Ok();
}

Status CheckTranslations(const Skeleton& skeleton, int first_frame,
                         Span<const Eigen::Vector3d> translations) {
  const size_t translated = static_cast<size_t>(skeleton.num_translated_joints());
  for (size_t i = 0; i < translations.size(); ++i) {
    if (!translations[i].allFinite()) {
      return InvalidArgumentError("frame " + std::to_string(first_frame + i / translated) +
                                  ": translation is not finite");
    }
  }
  return Status::Ok();
}

}  // namespace

Result<Clip> Clip::Create(Skeleton skeleton, double frame_time_s, int num_frames,
                          std::vector<Eigen::Quaterniond> local_rotations,
                          std::vector<Eigen::Vector3d> translations) {
  if (!std::isfinite(frame_time_s) || frame_time_s <= 0.0) {
    return InvalidArgumentError("frame time must be a positive number of seconds, got " +
                                std::to_string(frame_time_s));
  }
  if (num_frames < 0) return InvalidArgumentError("negative frame count");
  const size_t joints = static_cast<size_t>(skeleton.num_joints());
  const size_t frames = static_cast<size_t>(num_frames);
  if (local_rotations.size() != frames * joints) {
    return InvalidArgumentError("expected " + std::to_string(frames * joints) +
                                " rotations (frames x joints), got " +
                                std::to_string(local_rotations.size()));
  }
  const size_t translated = static_cast<size_t>(skeleton.num_translated_joints());
  if (translations.size() != frames * translated) {
    return InvalidArgumentError("expected " + std::to_string(frames * translated) +
                                " translations (frames x translated joints), got " +
                                std::to_string(translations.size()));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(
      NormalizeRotations(skeleton, 0, Span<Eigen::Quaterniond>(local_rotations)));
  CIRCUMPLEX_RETURN_IF_ERROR(
      CheckTranslations(skeleton, 0, Span<const Eigen::Vector3d>(translations)));
  Clip clip(std::move(skeleton));
  clip.frame_time_s_ = frame_time_s;
  clip.num_frames_ = num_frames;
  clip.local_rotations_ = std::move(local_rotations);
  clip.translations_ = std::move(translations);
  return clip;
}

int Clip::frame_capacity() const {
  const size_t joints = static_cast<size_t>(num_joints());
  const size_t slots = static_cast<size_t>(skeleton_.num_translated_joints());
  size_t frames = local_rotations_.capacity() / joints;
  if (slots > 0) frames = std::min(frames, translations_.capacity() / slots);
  return static_cast<int>(std::min<size_t>(frames, std::numeric_limits<int>::max()));
}

Clip Clip::CopyWithRoom(int frames) const {
  Clip out(skeleton_);
  out.frame_time_s_ = frame_time_s_;
  out.num_frames_ = num_frames_;
  const size_t room = static_cast<size_t>(std::max(frames, num_frames_));
  out.local_rotations_.reserve(room * num_joints());
  out.local_rotations_.assign(local_rotations_.begin(), local_rotations_.end());
  out.translations_.reserve(room * skeleton_.num_translated_joints());
  out.translations_.assign(translations_.begin(), translations_.end());
  return out;
}

Status Clip::ResizeWithinCapacity(int num_frames) {
  if (num_frames < 0 || num_frames > frame_capacity()) {
    return InternalError("clip: " + std::to_string(num_frames) +
                         " frames asked in place, room for " + std::to_string(frame_capacity()));
  }
  const size_t frames = static_cast<size_t>(num_frames);
  local_rotations_.resize(frames * num_joints(), Eigen::Quaterniond::Identity());
  translations_.resize(frames * skeleton_.num_translated_joints(), Eigen::Vector3d::Zero());
  num_frames_ = num_frames;
  return Status::Ok();
}

Status Clip::NormalizeFrame(int frame) {
  if (frame < 0 || frame >= num_frames_) {
    return InternalError("clip: no frame " + std::to_string(frame) + " of " +
                         std::to_string(num_frames_));
  }
  const size_t joints = static_cast<size_t>(num_joints());
  const size_t slots = static_cast<size_t>(skeleton_.num_translated_joints());
  CIRCUMPLEX_RETURN_IF_ERROR(NormalizeRotations(
      skeleton_, frame, Span<Eigen::Quaterniond>(mutable_frame_rotations(frame), joints)));
  return CheckTranslations(skeleton_, frame,
                           Span<const Eigen::Vector3d>(mutable_frame_translations(frame), slots));
}

}  // namespace circumplex
