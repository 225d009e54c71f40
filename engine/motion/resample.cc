#include "engine/motion/resample.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace circumplex {

void SampleClipAt(const Clip& clip, double time_s, Eigen::Quaterniond* rotations,
                  Eigen::Vector3d* translations) {
  const int joints = clip.num_joints();
  const int translated = clip.skeleton().num_translated_joints();
  const int last = clip.num_frames() - 1;
  const double pos = std::clamp(time_s / clip.frame_time_s(), 0.0, static_cast<double>(last));
  const int f0 = std::min(static_cast<int>(pos), last);
  const int f1 = std::min(f0 + 1, last);
  const double t = pos - f0;
  for (int j = 0; j < joints; ++j) {
    // Eigen's slerp takes the shorter arc, so q and -q frames blend sanely.
    rotations[j] = clip.local_rotation(f0, j).slerp(t, clip.local_rotation(f1, j));
  }
  const Eigen::Vector3d* a = clip.translations().data() + static_cast<size_t>(f0) * translated;
  const Eigen::Vector3d* b = clip.translations().data() + static_cast<size_t>(f1) * translated;
  for (int s = 0; s < translated; ++s) translations[s] = (1.0 - t) * a[s] + t * b[s];
}

Result<Clip> PlayedAtSpeed(const Clip& clip, double speed) {
  if (!std::isfinite(speed) || speed <= 0.0) {
    return InvalidArgumentError("playback speed must be a positive number, got " +
                                std::to_string(speed));
  }
  return Clip::Create(clip.skeleton(), clip.frame_time_s() / speed, clip.num_frames(),
                      clip.local_rotations(), clip.translations());
}

Result<Clip> ResampleClip(const Clip& clip, double rate_hz, int max_frames) {
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) {
    return InvalidArgumentError("resample rate must be a positive number of Hz, got " +
                                std::to_string(rate_hz));
  }
  if (clip.num_frames() == 0) return InvalidArgumentError("cannot resample a clip with no frames");
  const double frame_time_s = 1.0 / rate_hz;
  // A small tolerance keeps the last frame when the duration is an exact
  // multiple of the new frame time up to rounding (e.g. 120 Hz -> 30 Hz).
  const double frames_d = std::floor(clip.duration_s() / frame_time_s + 1e-6) + 1.0;
  if (frames_d > max_frames) {
    return OutOfRangeError("resampling to " + std::to_string(rate_hz) + " Hz gives " +
                           std::to_string(static_cast<long long>(frames_d)) +
                           " frames, more than the limit of " + std::to_string(max_frames))
        .WithReason(ErrorReason::kClipTooLong);
  }
  const int frames = static_cast<int>(frames_d);
  const size_t joints = static_cast<size_t>(clip.num_joints());
  const size_t translated = static_cast<size_t>(clip.skeleton().num_translated_joints());
  std::vector<Eigen::Quaterniond> rotations(frames * joints);
  std::vector<Eigen::Vector3d> translations(frames * translated);
  for (int k = 0; k < frames; ++k) {
    SampleClipAt(clip, k * frame_time_s, rotations.data() + k * joints,
                 translations.data() + k * translated);
  }
  return Clip::Create(clip.skeleton(), frame_time_s, frames, std::move(rotations),
                      std::move(translations));
}

}  // namespace circumplex
