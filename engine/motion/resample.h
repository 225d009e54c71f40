// Resampling a clip to another frame rate.
//
// Output frame k sits at time k / rate_hz; frames are produced for every
// such time within [0, duration]. Rotations are slerped (shortest arc) and
// translations lerped between the two neighbouring input frames.
#ifndef CIRCUMPLEX_ENGINE_MOTION_RESAMPLE_H_
#define CIRCUMPLEX_ENGINE_MOTION_RESAMPLE_H_

#include "engine/common/status.h"
#include "engine/motion/clip.h"

namespace circumplex {

// Returns the clip sampled at `rate_hz` (same skeleton). Fails on a
// non-positive or non-finite rate, or if the output would exceed max_frames.
Result<Clip> ResampleClip(const Clip& clip, double rate_hz, int max_frames = 10'000'000);

// The same frames played `speed` times as fast (frame time / speed): the
// graded input of the analyser's tempo checks. Fails on a speed that is not
// finite and positive.
Result<Clip> PlayedAtSpeed(const Clip& clip, double speed);

// Samples the clip at an arbitrary time (seconds, clamped to the clip) into
// rotations (num_joints) and translations (num_translated_joints): frames
// BlendAt names, blended by BlendFrames.
void SampleClipAt(const Clip& clip, double time_s, Eigen::Quaterniond* rotations,
                  Eigen::Vector3d* translations);

// The two frames a time falls between in a clip of `num_frames` (>= 1)
// frames, and the weight of the second (the same frame twice at the end).
struct FrameBlend {
  int first = 0, second = 0;
  double weight = 0.0;
};
FrameBlend BlendAt(double time_s, double frame_time_s, int num_frames);

// Two poses blended: rotations slerped, translations lerped by weight t.
void BlendFrames(int joints, int translated, const Eigen::Quaterniond* rotations_a,
                 const Eigen::Quaterniond* rotations_b, const Eigen::Vector3d* translations_a,
                 const Eigen::Vector3d* translations_b, double t, Eigen::Quaterniond* rotations,
                 Eigen::Vector3d* translations);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MOTION_RESAMPLE_H_
