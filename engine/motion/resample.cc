#include "engine/motion/resample.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace circumplex {

FrameBlend BlendAt(double time_s, double frame_time_s, int num_frames) {
  const int last = num_frames - 1;
  const double pos = std::clamp(time_s / frame_time_s, 0.0, static_cast<double>(last));
  FrameBlend b;
  b.first = std::min(static_cast<int>(pos), last);
  b.second = std::min(b.first + 1, last);
  b.weight = pos - b.first;
  return b;
}

void BlendFrames(int joints, int translated, const Eigen::Quaterniond* rotations_a,
                 const Eigen::Quaterniond* rotations_b, const Eigen::Vector3d* translations_a,
                 const Eigen::Vector3d* translations_b, double t, Eigen::Quaterniond* rotations,
                 Eigen::Vector3d* translations) {
  for (int j = 0; j < joints; ++j) {
    // Eigen's slerp takes the shorter arc, so q and -q frames blend sanely.
    rotations[j] = rotations_a[j].slerp(t, rotations_b[j]);
  }
  for (int s = 0; s < translated; ++s) {
    translations[s] = (1.0 - t) * translations_a[s] + t * translations_b[s];
  }
}

void SampleClipAt(const Clip& clip, double time_s, Eigen::Quaterniond* rotations,
                  Eigen::Vector3d* translations) {
  const int joints = clip.num_joints();
  const int translated = clip.skeleton().num_translated_joints();
  const FrameBlend b = BlendAt(time_s, clip.frame_time_s(), clip.num_frames());
  const Eigen::Vector3d* a = clip.translations().data() + static_cast<size_t>(b.first) * translated;
  const Eigen::Vector3d* c =
      clip.translations().data() + static_cast<size_t>(b.second) * translated;
  BlendFrames(joints, translated, &clip.local_rotation(b.first, 0),
              &clip.local_rotation(b.second, 0), a, c, b.weight, rotations, translations);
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
