// EmotionCurve: a Stylize target that changes along the clip.
//
// Keys (input seconds, point in the disk), strictly increasing in time,
// interpolated linearly in the disk (the disk is convex, so every point
// between two keys is inside it); before the first key the curve holds the
// first point, after the last the last. Each keyframe is solved towards the
// curve at its input time. The edit's global decisions (the closed loop's
// distance, the cue guard's direction) use the curve's mean over the clip.
//
// Time: keys are given in input time. A pass after the first edits the
// previous pass's output, whose seconds are input seconds divided by the
// tempo so far; `input_seconds_per_second` carries that factor, so a key
// stays on the same motion whatever the warp. The output's time of a key
// is its input time divided by the edit's tempo (OutputTime).
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_EMOTION_CURVE_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_EMOTION_CURVE_H_

#include <string_view>
#include <vector>

#include "engine/common/interval.h"
#include "engine/common/status.h"
#include "engine/model/emotion_space.h"

namespace circumplex {

struct CurveKey {
  double time_s = 0.0;  // input seconds, >= 0
  AffectPoint point;    // in the unit disk
};

// The most keys a curve may have (a key a second for a minute's clip).
constexpr int kMaxCurveKeys = 64;

struct EmotionCurve {
  std::vector<CurveKey> keys;  // empty: no curve (the single target applies)
  // Input seconds per second of the clip being edited (1 on the input).
  double input_seconds_per_second = 1.0;

  bool empty() const { return keys.empty(); }
  // The point at `clip_time_s` of the clip being edited.
  AffectPoint At(double clip_time_s) const;
  // The time average of At over input seconds [0, duration_s].
  AffectPoint Mean(double duration_s) const;
  // A key's time in an output played `tempo` times faster.
  static double OutputTime(double input_time_s, double tempo) { return input_time_s / tempo; }

  // At most kMaxCurveKeys keys, times finite, >= 0 and strictly
  // increasing, points finite and in the disk. Errors name the key as
  // `name` maps "curve[i].time_s" and "curve[i].point".
  Status Validate(const OptionNamer& name = {}) const;
};

// A curve key's word: an emotion word (FindWord) or "neutral" / "normal",
// the disk's center (the dataset's label for motion without an emotion).
bool CurveWordPoint(std::string_view word, AffectPoint* point);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_EMOTION_CURVE_H_
