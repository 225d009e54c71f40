// Tempo as a time warp (ALGORITHM.md section 7, g4): the output plays the
// input at a rate r(t) (1 unchanged, 1.25 a quarter faster) and keeps the
// input's frame rate, so the frame count, not the frame time, changes.
//
// r is piecewise linear in input time between knots (constant before the
// first and after the last), so it is continuous and the warp
// u(t) = integral_0^t ds / r(s) (output time of input time t) is smooth and
// strictly increasing; both u and its inverse have closed forms per piece
// (a logarithm where r changes, a division where it does not). The
// stylizer uses one rate for the whole clip (rules.h explains why); the
// curve form lets a caller vary it through the clip.
//
// Output frame k sits at output time k * frame_time and shows the input at
// input time t(k * frame_time), sampled by SampleClipAt (slerp of rotations,
// lerp of translations between the neighbouring input frames); frames run
// while that time stays within the input's duration.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_TIME_WARP_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_TIME_WARP_H_

#include <vector>

#include "engine/common/status.h"
#include "engine/motion/clip.h"

namespace circumplex {

class TimeWarp final {
 public:
  // The identity (rate 1 everywhere).
  TimeWarp() : TimeWarp(std::vector<double>{0.0}, std::vector<double>{1.0}) {}
  // A constant rate; errors unless finite and > 0.
  static Result<TimeWarp> Uniform(double rate);
  // Rates at increasing input times (seconds); at least one knot, all
  // rates finite and > 0, times finite and strictly increasing.
  static Result<TimeWarp> FromKnots(std::vector<double> knot_times_s, std::vector<double> rates);

  bool IsIdentity() const;
  // r(t) at input time t (seconds).
  double RateAt(double input_s) const;
  // u(t): output time of input time t (t >= 0; negative t maps linearly).
  double OutputTime(double input_s) const;
  // The inverse of OutputTime.
  double InputTime(double output_s) const;

 private:
  TimeWarp(std::vector<double> times, std::vector<double> rates);

  std::vector<double> times_;    // knot input times
  std::vector<double> rates_;    // rates at the knots
  std::vector<double> outputs_;  // u at the knots
};

// The frames a clip of `duration_s` at `frame_time_s` gets played through
// a warp (ApplyTimeWarp): how many, and the input time each shows.
struct WarpTiming {
  int frames = 0;
  double frame_time_s = 0.0;
  double input_duration_s = 0.0;
  double output_start_s = 0.0;  // the warp's output time of input time 0
  // Output frame k's input time, within the input.
  double InputTime(const TimeWarp& warp, int k) const;
};
// Errors when the output would have more than max_frames frames.
Result<WarpTiming> PlanTimeWarp(double duration_s, double frame_time_s, const TimeWarp& warp,
                                int max_frames = 10'000'000);

// The clip played through the warp at its own frame rate (same skeleton).
// An identity warp returns a copy. Errors when the output would have more
// than max_frames frames.
Result<Clip> ApplyTimeWarp(const Clip& clip, const TimeWarp& warp, int max_frames = 10'000'000);

// ApplyTimeWarp's clip, to the bit, made in the clip's own buffers: output
// frames overwrite input frames that no later output frame reads (the few
// still read are set aside first). A slower warp grows the clip within its
// frame_capacity() (Clip::CopyWithRoom); past it, the clip is warped
// through a copy as ApplyTimeWarp does. Errors as ApplyTimeWarp's, and the
// clip is then left as it was only if the error came before any frame was
// written (a non-finite sample leaves it part warped).
Status ApplyTimeWarpInPlace(const TimeWarp& warp, Clip* clip, int max_frames = 10'000'000);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_TIME_WARP_H_
