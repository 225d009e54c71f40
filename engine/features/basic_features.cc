// Per-frame basic features over a whole clip: the formulas of
// basic_series_t.h (where each series' definition and unit is documented)
// run with T = double, organised so shared work (velocities, foot-hip
// distances) is done once per frame. Every length is in body heights (file
// units / BodyMetrics::height_units), every time in seconds.
#include "engine/features/basic_features.h"

#include <algorithm>
#include <cmath>

#include "engine/features/basic_series_t.h"
#include "engine/features/shape_geometry.h"

namespace circumplex::features_internal {
namespace {

// Each Compute* below fills frames [lo, hi) of the track into *s (index
// f - lo): every frame's formula reads the track's frames around it and
// the track's own length for its ends, so a range holds the whole track's
// values to the bit.

void ComputeDistances(const TrackViewT<double>& t, int lo, int hi, FrameSeries* s) {
  for (int f = lo; f < hi; ++f) {
    const int i = f - lo;
    for (const DistancePair& d : kDistancePairs) (*s)[d.series][i] = PartDistance(t, f, d.a, d.b);
    const double hip_ground = HipGroundAt(t, f);
    (*s)[kHipGround][i] = hip_ground;
    (*s)[kHipGroundMinusFootHip][i] =
        HipGroundMinusFootHip(hip_ground, (*s)[kFootHipLeft][i], (*s)[kFootHipRight][i]);
  }
}

void ComputeKinematics(const TrackViewT<double>& t, double dt, int lo, int hi, FrameSeries* s) {
  const int n = t.num_frames;
  double* speed[5];
  double* accel[5];
  for (int i = 0; i < 5; ++i) {
    speed[i] = (*s)[kSpeedSeries[i]];
    accel[i] = (*s)[kAccelerationSeries[i]];
  }
  double* jerk = (*s)[kJerk];
  // A peak at f compares the speed's rate at f - 1, f and f + 1, each a
  // difference of the body speed one frame further out: the body speed is
  // taken two frames beyond the range on either side (within the track).
  const int speed_lo = std::max(0, lo - 2), speed_hi = std::min(n, hi + 2);
  std::vector<double> body_speed(speed_hi - speed_lo);
  for (int f = speed_lo; f < speed_hi; ++f) {
    const bool held = f >= lo && f < hi;
    const int i = f - lo;
    // The frame's stencils once for all parts.
    const Stencil vs = VelocityStencil(f, n), as = AccelerationStencil(f, n),
                  js = JerkStencil(f, n);
    const double v_scale = StencilScale(vs, 1, dt), a_scale = StencilScale(as, 2, dt),
                 j_scale = StencilScale(js, 3, dt);
    double part_speed[5];
    for (int k = 0; k < 5; ++k) {  // pelvis, hands, feet
      part_speed[k] = SafeNorm(t.Derivative(kKinematicParts[k], vs, v_scale));
      if (!held) continue;
      speed[k][i] = part_speed[k];
      accel[k][i] = SafeNorm(t.Derivative(kKinematicParts[k], as, a_scale));
    }
    if (held) {
      jerk[i] = MeanJerk<double>(
          [&](BodyPart part) { return SafeNorm(t.Derivative(part, js, j_scale)); });
    }
    // 15: the body-wide speed from the hand and foot speeds just computed
    // and the head's.
    body_speed[f - speed_lo] = BodySpeed<double>([&](BodyPart part) {
      switch (part) {
        case BodyPart::kLeftHand: return part_speed[1];
        case BodyPart::kRightHand: return part_speed[2];
        case BodyPart::kLeftFoot: return part_speed[3];
        case BodyPart::kRightFoot: return part_speed[4];
        default: return SafeNorm(t.Derivative(part, vs, v_scale));
      }
    });
  }
  std::vector<double> speed_rate(body_speed.size()), peak(body_speed.size());
  DecelerationPeaks(body_speed.data(), speed_lo, speed_hi, n, dt, speed_rate.data(), peak.data());
  std::copy(peak.begin() + (lo - speed_lo), peak.begin() + (hi - speed_lo),
            (*s)[kDecelerationPeak]);
}

void ComputeShape(const TrackViewT<double>& t, int lo, int hi, FrameSeries* s) {
  constexpr Series kVolumes[] = {kVolume5Joints,   kVolumeAllJoints, kVolumeUpperBody,
                                 kVolumeLowerBody, kVolumeRightSide, kVolumeLeftSide};
  for (int f = lo; f < hi; ++f) {
    const int i = f - lo;
    for (Series v : kVolumes) (*s)[v][i] = FrameBoxVolumeT(t, f, VolumeParts(v));
    double up, down;
    HandsLevelAt(t, f, &up, &down);
    (*s)[kHandsUp][i] = up;
    (*s)[kHandsDown][i] = down;
    (*s)[kHandsMiddle][i] = 1.0 - up - down;
  }
}

void ComputeSpace(const TrackViewT<double>& t, double dt, int lo, int hi, FrameSeries* s) {
  const int n = t.num_frames;
  double* step = (*s)[kPelvisStep];
  for (int f = lo; f < hi; ++f) step[f - lo] = f == 0 ? 0.0 : PelvisStepAt(t, f);
  // The hulls of the spans the range's frames take (AreaSpanStart rises
  // with f): each hull is of its own span's points, wherever the sliding
  // starts.
  const int span = AreaSpanFrames(n, dt);
  const int first_start = AreaSpanStart(lo, span, n);
  const int last_start = AreaSpanStart(hi - 1, span, n);
  std::vector<Eigen::Vector2d> path(last_start + span - first_start);
  for (size_t k = 0; k < path.size(); ++k) {
    path[k] = t.at(first_start + static_cast<int>(k), BodyPart::kPelvis).head<2>();
  }
  std::vector<double> hull_areas;
  SlidingHullAreas(path, span, &hull_areas);
  const double inv_span_s = 1.0 / (span * dt);
  double* area = (*s)[kAreaPerSecond];
  for (int f = lo; f < hi; ++f) {
    area[f - lo] = hull_areas[AreaSpanStart(f, span, n) - first_start] * inv_span_s;
  }
}

}  // namespace

void DecelerationPeaks(const double* body_speed, int n, double frame_time_s, double* speed_rate,
                       double* peak) {
  DecelerationPeaks(body_speed, 0, n, n, frame_time_s, speed_rate, peak);
}

void DecelerationPeaks(const double* body_speed, int lo, int hi, int n, double frame_time_s,
                       double* speed_rate, double* peak) {
  const double dt = frame_time_s;
  // Indexed by frame - lo. A frame's rate is the whole track's where its
  // neighbours are in the range (or it is an end of the track), and a
  // peak's where its neighbours' rates are.
  const auto rate_known = [&](int f) { return f == 0 || f == n - 1 || (f > lo && f + 1 < hi); };
  for (int f = lo; f < hi; ++f) {
    const int i = f - lo;
    if (f == 0) {
      speed_rate[i] = (body_speed[1] - body_speed[0]) / dt;
    } else if (f == n - 1) {
      speed_rate[i] = (body_speed[i] - body_speed[i - 1]) / dt;
    } else if (rate_known(f)) {
      speed_rate[i] = (body_speed[i + 1] - body_speed[i - 1]) / (2.0 * dt);
    } else {
      speed_rate[i] = 0.0;
    }
  }
  std::fill(peak, peak + (hi - lo), 0.0);
  for (int f = std::max(1, lo + 1); f + 1 < std::min(n, hi); ++f) {
    if (!rate_known(f - 1) || !rate_known(f + 1)) continue;
    const int i = f - lo;
    const double a = speed_rate[i];
    if (a < -kDecelerationThresholdBhPerS2 && a < speed_rate[i - 1] && a <= speed_rate[i + 1]) {
      peak[i] = 1.0;
    }
  }
}

FrameSeries ComputeFrameSeries(const BodyTrack& track) {
  return ComputeFrameSeries(track, 0, track.num_frames);
}

FrameSeries ComputeFrameSeries(const BodyTrack& track, int first, int count) {
  FrameSeries s;
  first = std::clamp(first, 0, track.num_frames);
  count = std::clamp(count, 0, track.num_frames - first);
  s.first_frame = first;
  s.num_frames = count;
  s.data.assign(static_cast<size_t>(kNumSeries) * count, 0.0);
  if (count == 0) return s;
  const TrackViewT<double> view = ViewOf(track);
  const int end = first + count;
  ComputeDistances(view, first, end, &s);
  ComputeKinematics(view, track.frame_time_s, first, end, &s);
  ComputeShape(view, first, end, &s);
  ComputeSpace(view, track.frame_time_s, first, end, &s);
  return s;
}

WindowRange FrameSeriesReads(int num_frames, double frame_time_s, int first, int count) {
  const int n = num_frames;
  first = std::clamp(first, 0, n);
  count = std::clamp(count, 0, n - first);
  if (count == 0) return WindowRange{first, 0};
  const int end = first + count;
  // ComputeKinematics: body speeds two frames beyond the range, each a
  // velocity stencil one frame further out (the accelerations' and jerks'
  // stencils, and the one-sided ones at the track's ends, stay inside that).
  int lo = std::max(0, first - 3), hi = std::min(n, end + 3);
  // ComputeSpace: the pelvis path from the first area span's start to the
  // last one's end (the pelvis steps read one frame back, inside the above).
  const int span = AreaSpanFrames(n, frame_time_s);
  lo = std::min(lo, AreaSpanStart(first, span, n));
  hi = std::max(hi, AreaSpanStart(end - 1, span, n) + span);
  return WindowRange{lo, hi - lo};
}

}  // namespace circumplex::features_internal
