#include "engine/motion/clip.h"

#include <cmath>
#include <string>

namespace circumplex {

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
  for (size_t i = 0; i < local_rotations.size(); ++i) {
    Eigen::Quaterniond& q = local_rotations[i];
    const double n = q.norm();
    if (!q.coeffs().allFinite() || n < 1e-9) {
      return InvalidArgumentError("frame " + std::to_string(i / joints) + ", joint '" +
                                  skeleton.name(static_cast<int>(i % joints)) +
                                  "': rotation is not a finite non-zero quaternion");
    }
    q.coeffs() /= n;
  }
  for (size_t i = 0; i < translations.size(); ++i) {
    if (!translations[i].allFinite()) {
      return InvalidArgumentError("frame " + std::to_string(i / translated) +
                                  ": translation is not finite");
    }
  }
  Clip clip(std::move(skeleton));
  clip.frame_time_s_ = frame_time_s;
  clip.num_frames_ = num_frames;
  clip.local_rotations_ = std::move(local_rotations);
  clip.translations_ = std::move(translations);
  return clip;
}

}  // namespace circumplex
