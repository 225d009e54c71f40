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

void ComputeDistances(const TrackViewT<double>& t, FrameSeries* s) {
  for (int f = 0; f < t.num_frames; ++f) {
    for (const DistancePair& d : kDistancePairs) (*s)[d.series][f] = PartDistance(t, f, d.a, d.b);
    const double hip_ground = HipGroundAt(t, f);
    (*s)[kHipGround][f] = hip_ground;
    (*s)[kHipGroundMinusFootHip][f] =
        HipGroundMinusFootHip(hip_ground, (*s)[kFootHipLeft][f], (*s)[kFootHipRight][f]);
  }
}

void ComputeKinematics(const TrackViewT<double>& t, double dt, FrameSeries* s) {
  const int n = t.num_frames;
  double* speed[5];
  double* accel[5];
  for (int i = 0; i < 5; ++i) {
    speed[i] = (*s)[kSpeedSeries[i]];
    accel[i] = (*s)[kAccelerationSeries[i]];
  }
  double* jerk = (*s)[kJerk];
  std::vector<double> body_speed(n);
  for (int f = 0; f < n; ++f) {
    // The frame's stencils once for all parts.
    const Stencil vs = VelocityStencil(f, n), as = AccelerationStencil(f, n),
                  js = JerkStencil(f, n);
    const double v_scale = StencilScale(vs, 1, dt), a_scale = StencilScale(as, 2, dt),
                 j_scale = StencilScale(js, 3, dt);
    for (int i = 0; i < 5; ++i) {  // pelvis, hands, feet
      speed[i][f] = SafeNorm(t.Derivative(kKinematicParts[i], vs, v_scale));
      accel[i][f] = SafeNorm(t.Derivative(kKinematicParts[i], as, a_scale));
    }
    jerk[f] =
        MeanJerk<double>([&](BodyPart part) { return SafeNorm(t.Derivative(part, js, j_scale)); });
    // 15: the body-wide speed from the hand and foot speeds just computed
    // and the head's.
    body_speed[f] = BodySpeed<double>([&](BodyPart part) {
      switch (part) {
        case BodyPart::kLeftHand: return speed[1][f];
        case BodyPart::kRightHand: return speed[2][f];
        case BodyPart::kLeftFoot: return speed[3][f];
        case BodyPart::kRightFoot: return speed[4][f];
        default: return SafeNorm(t.Derivative(part, vs, v_scale));
      }
    });
  }
  std::vector<double> speed_rate(n);
  DecelerationPeaks(body_speed.data(), n, dt, speed_rate.data(), (*s)[kDecelerationPeak]);
}

void ComputeShape(const TrackViewT<double>& t, FrameSeries* s) {
  constexpr Series kVolumes[] = {kVolume5Joints,   kVolumeAllJoints, kVolumeUpperBody,
                                 kVolumeLowerBody, kVolumeRightSide, kVolumeLeftSide};
  for (int f = 0; f < t.num_frames; ++f) {
    for (Series v : kVolumes) (*s)[v][f] = FrameBoxVolumeT(t, f, VolumeParts(v));
    double up, down;
    HandsLevelAt(t, f, &up, &down);
    (*s)[kHandsUp][f] = up;
    (*s)[kHandsDown][f] = down;
    (*s)[kHandsMiddle][f] = 1.0 - up - down;
  }
}

void ComputeSpace(const TrackViewT<double>& t, double dt, FrameSeries* s) {
  const int n = t.num_frames;
  double* step = (*s)[kPelvisStep];
  step[0] = 0.0;
  for (int f = 1; f < n; ++f) step[f] = PelvisStepAt(t, f);
  std::vector<Eigen::Vector2d> path(n);
  for (int f = 0; f < n; ++f) path[f] = t.at(f, BodyPart::kPelvis).head<2>();
  const int span = AreaSpanFrames(n, dt);
  std::vector<double> hull_areas;
  SlidingHullAreas(path, span, &hull_areas);
  const double inv_span_s = 1.0 / (span * dt);
  double* area = (*s)[kAreaPerSecond];
  for (int f = 0; f < n; ++f) area[f] = hull_areas[AreaSpanStart(f, span, n)] * inv_span_s;
}

}  // namespace

void DecelerationPeaks(const double* body_speed, int n, double frame_time_s, double* speed_rate,
                       double* peak) {
  const double dt = frame_time_s;
  speed_rate[0] = (body_speed[1] - body_speed[0]) / dt;
  speed_rate[n - 1] = (body_speed[n - 1] - body_speed[n - 2]) / dt;
  for (int f = 1; f + 1 < n; ++f) {
    speed_rate[f] = (body_speed[f + 1] - body_speed[f - 1]) / (2.0 * dt);
  }
  std::fill(peak, peak + n, 0.0);
  for (int f = 1; f + 1 < n; ++f) {
    const double a = speed_rate[f];
    if (a < -kDecelerationThresholdBhPerS2 && a < speed_rate[f - 1] && a <= speed_rate[f + 1]) {
      peak[f] = 1.0;
    }
  }
}

FrameSeries ComputeFrameSeries(const BodyTrack& track) {
  FrameSeries s;
  s.num_frames = track.num_frames;
  s.data.assign(static_cast<size_t>(kNumSeries) * track.num_frames, 0.0);
  const TrackViewT<double> view = ViewOf(track);
  ComputeDistances(view, &s);
  ComputeKinematics(view, track.frame_time_s, &s);
  ComputeShape(view, &s);
  ComputeSpace(view, track.frame_time_s, &s);
  return s;
}

}  // namespace circumplex::features_internal
