// Internal: the per-frame series behind the basic features.
//
// Every basic feature that is summarised by window statistics (max, min,
// std, mean, or the shares of hands level) is first computed here for every
// frame; the per-window values (deceleration peaks, total distance) come from
// per-frame indicator and step series that the window code sums. Each
// series' definition and unit is documented next to its computation in
// basic_series_t.h, whose formulas basic_features.cc runs over a whole clip
// and the window evaluator over one window.
#ifndef CIRCUMPLEX_ENGINE_FEATURES_BASIC_FEATURES_H_
#define CIRCUMPLEX_ENGINE_FEATURES_BASIC_FEATURES_H_

#include <vector>

#include "engine/features/body_track.h"
#include "engine/features/window_stats.h"

namespace circumplex::features_internal {

// Deceleration peaks (basic feature 15) count only decelerations of the
// body-wide speed stronger than this, body heights / s^2 (about 1.2 m/s^2
// for a 1.7 m body): slower changes are drift or capture noise, not an
// Effort "time" accent. On the 174 Bandai-Namco clips every local minimum
// of the speed's rate gives 3.7 peaks/s almost regardless of style (bows
// included); this threshold keeps 1.9/s on average, from 0 for slow bows to
// about 5 for waving and running.
constexpr double kDecelerationThresholdBhPerS2 = 0.7;
// Span of the pelvis ground path whose area feature 36 measures, seconds.
constexpr double kAreaSpanS = 1.0;

enum Series : int {
  // Basic features 1..14, in table order.
  kFootHipLeft,
  kFootHipRight,
  kHandShoulderLeft,
  kHandShoulderRight,
  kHandHand,
  kHandHeadLeft,
  kHandHeadRight,
  kHandHipLeft,
  kHandHipRight,
  kHipGround,
  kHipGroundMinusFootHip,
  kFootFoot,
  kHandChestLeft,
  kHandChestRight,
  // 16..20
  kPelvisSpeed,
  kHandSpeedLeft,
  kHandSpeedRight,
  kFootSpeedLeft,
  kFootSpeedRight,
  // 21..25
  kPelvisAcceleration,
  kHandAccelerationLeft,
  kHandAccelerationRight,
  kFootAccelerationLeft,
  kFootAccelerationRight,
  kJerk,             // 26
  kVolume5Joints,    // 27
  kVolumeAllJoints,  // 28
  kTorsoHeight,      // 29
  kHandsUp,          // 30, three shares
  kHandsMiddle,
  kHandsDown,
  kVolumeUpperBody,  // 31..34
  kVolumeLowerBody,
  kVolumeRightSide,
  kVolumeLeftSide,
  kAreaPerSecond,     // 36
  kDecelerationPeak,  // 15: 1 at a peak frame, else 0
  kPelvisStep,        // 35: horizontal pelvis step from the previous frame
  kNumSeries
};

// Which series feeds which basic feature's window statistics (the others:
// 15 and 35 sum kDecelerationPeak and kPelvisStep, 30 averages the three
// hands-level shares, 37 is computed per window).
struct SeriesFeature {
  Series series;
  int basic;
};
inline constexpr SeriesFeature kStatSeries[] = {
    {kFootHipLeft, 1},
    {kFootHipRight, 2},
    {kHandShoulderLeft, 3},
    {kHandShoulderRight, 4},
    {kHandHand, 5},
    {kHandHeadLeft, 6},
    {kHandHeadRight, 7},
    {kHandHipLeft, 8},
    {kHandHipRight, 9},
    {kHipGround, 10},
    {kHipGroundMinusFootHip, 11},
    {kFootFoot, 12},
    {kHandChestLeft, 13},
    {kHandChestRight, 14},
    {kPelvisSpeed, 16},
    {kHandSpeedLeft, 17},
    {kHandSpeedRight, 18},
    {kFootSpeedLeft, 19},
    {kFootSpeedRight, 20},
    {kPelvisAcceleration, 21},
    {kHandAccelerationLeft, 22},
    {kHandAccelerationRight, 23},
    {kFootAccelerationLeft, 24},
    {kFootAccelerationRight, 25},
    {kJerk, 26},
    {kVolume5Joints, 27},
    {kVolumeAllJoints, 28},
    {kTorsoHeight, 29},
    {kVolumeUpperBody, 31},
    {kVolumeLowerBody, 32},
    {kVolumeRightSide, 33},
    {kVolumeLeftSide, 34},
    {kAreaPerSecond, 36},
};

// Every series over frames [first_frame, first_frame + num_frames) of a
// track; (*this)[s][i] is frame first_frame + i.
struct FrameSeries {
  int first_frame = 0;
  int num_frames = 0;
  std::vector<double> data;  // kNumSeries x num_frames, series-major

  double* operator[](Series s) { return data.data() + static_cast<size_t>(s) * num_frames; }
  const double* operator[](Series s) const {
    return data.data() + static_cast<size_t>(s) * num_frames;
  }
};

// Computes every series for a track of at least 4 frames.
FrameSeries ComputeFrameSeries(const BodyTrack& track);
// The same over frames [first, first + count) only (clamped to the track):
// the whole track's values at those frames, to the bit, for the price of
// those frames (and two more either side for the deceleration peaks, one
// second's span for the area).
FrameSeries ComputeFrameSeries(const BodyTrack& track, int first, int count);

// The track frames [first, first + count) that ComputeFrameSeries(track,
// first, count) reads for a track of `num_frames` frames at `frame_time_s`
// (first and count clamped as it clamps them): the range's own, three
// frames either side for the deceleration peaks' speeds (each a central
// difference), and the pelvis path of the area spans the range's frames
// take. A span's track holding these (BodyTrack::first_frame) gives the
// whole track's series.
WindowRange FrameSeriesReads(int num_frames, double frame_time_s, int first, int count);

// 15: deceleration peaks of the body-wide speed (basic_series_t.h's
// BodySpeed) of n >= 2 frames. Its rate of change is a central difference
// (one-sided at the ends), into speed_rate; a frame is a peak (peak[f] = 1,
// else 0) when that rate is a local minimum (strictly below the previous
// frame, not above the next, so a flat minimum counts once; never the first
// or last frame) below -kDecelerationThresholdBhPerS2 (file units / s^2
// before normalising). The window code turns counts into peaks per second.
void DecelerationPeaks(const double* body_speed, int n, double frame_time_s, double* speed_rate,
                       double* peak);
// The same over frames [lo, hi) of an n-frame body speed (body_speed,
// speed_rate and peak indexed by frame - lo): a frame's peak is the whole
// speed's when two frames either side of it are in the range or past an
// end of the speed; others are 0.
void DecelerationPeaks(const double* body_speed, int lo, int hi, int n, double frame_time_s,
                       double* speed_rate, double* peak);

}  // namespace circumplex::features_internal

#endif  // CIRCUMPLEX_ENGINE_FEATURES_BASIC_FEATURES_H_
