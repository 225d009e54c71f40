// Per-frame basic features. Every length is in body heights (file units /
// BodyMetrics::height_units), every time in seconds; the "unit before
// normalisation" in each comment is the file's length unit that the height
// divides out.
#include "engine/features/basic_features.h"

#include <algorithm>
#include <cmath>

#include "engine/features/shape_geometry.h"

namespace circumplex::features_internal {
namespace {

using P = BodyPart;

// The end joints (extremities) whose mean speed is the body-wide speed of
// feature 15, and whose box is feature 27. (Features 16..26 track pelvis,
// hands and feet; see ComputeKinematics.)
constexpr P kEndParts[5] = {P::kHead, P::kLeftHand, P::kRightHand, P::kLeftFoot, P::kRightFoot};
constexpr P kAllParts[kNumBodyParts] = {
    P::kPelvis,   P::kChest,         P::kNeck,       P::kHead,      P::kLeftShoulder, P::kLeftElbow,
    P::kLeftHand, P::kRightShoulder, P::kRightElbow, P::kRightHand, P::kLeftHip,      P::kLeftKnee,
    P::kLeftFoot, P::kLeftToe,       P::kRightHip,   P::kRightKnee, P::kRightFoot,    P::kRightToe};
// Pelvis and everything above it.
constexpr P kUpperBody[] = {P::kPelvis,       P::kChest,         P::kNeck,      P::kHead,
                            P::kLeftShoulder, P::kRightShoulder, P::kLeftElbow, P::kRightElbow,
                            P::kLeftHand,     P::kRightHand};
// Pelvis and the legs.
constexpr P kLowerBody[] = {P::kPelvis,   P::kLeftHip,   P::kRightHip, P::kLeftKnee, P::kRightKnee,
                            P::kLeftFoot, P::kRightFoot, P::kLeftToe,  P::kRightToe};
// One arm and leg plus the midline (head, chest, pelvis).
constexpr P kRightSide[] = {P::kRightShoulder, P::kRightElbow, P::kRightHand, P::kRightHip,
                            P::kRightKnee,     P::kRightFoot,  P::kRightToe,  P::kHead,
                            P::kChest,         P::kPelvis};
constexpr P kLeftSide[] = {P::kLeftShoulder, P::kLeftElbow, P::kLeftHand, P::kLeftHip, P::kLeftKnee,
                           P::kLeftFoot,     P::kLeftToe,   P::kHead,     P::kChest,   P::kPelvis};

template <size_t N>
PartSet Set(const P (&parts)[N]) {
  return {parts, static_cast<int>(N)};
}

struct Derivatives {
  std::vector<Eigen::Vector3d> velocity;      // body heights / s
  std::vector<Eigen::Vector3d> acceleration;  // body heights / s^2
  std::vector<Eigen::Vector3d> jerk;          // body heights / s^3
};

// Finite differences of one part's track at frame time dt (n >= 4 frames).
// Central differences where the neighbours exist; at the ends, the
// one-sided difference over the first or last frames (velocity: 2 frames;
// acceleration: the neighbour's 3-frame value; jerk: the 4-frame third
// difference), so every frame has a value and none reads past the clip.
Derivatives Differentiate(const BodyTrack& track, P part) {
  const int n = track.num_frames;
  const double dt = track.frame_time_s;
  auto p = [&](int f) -> const Eigen::Vector3d& { return track.at(f, part); };
  Derivatives d;
  d.velocity.resize(n);
  d.acceleration.resize(n);
  d.jerk.resize(n);
  d.velocity[0] = (p(1) - p(0)) / dt;
  d.velocity[n - 1] = (p(n - 1) - p(n - 2)) / dt;
  for (int f = 1; f + 1 < n; ++f) {
    d.velocity[f] = (p(f + 1) - p(f - 1)) / (2.0 * dt);
    d.acceleration[f] = (p(f + 1) - 2.0 * p(f) + p(f - 1)) / (dt * dt);
  }
  d.acceleration[0] = d.acceleration[1];
  d.acceleration[n - 1] = d.acceleration[n - 2];
  const double dt3 = dt * dt * dt;
  const Eigen::Vector3d jerk_first = (p(3) - 3.0 * p(2) + 3.0 * p(1) - p(0)) / dt3;
  const Eigen::Vector3d jerk_last = (p(n - 1) - 3.0 * p(n - 2) + 3.0 * p(n - 3) - p(n - 4)) / dt3;
  for (int f = 0; f < n; ++f) {
    if (f < 2) {
      d.jerk[f] = jerk_first;
    } else if (f + 2 >= n) {
      d.jerk[f] = jerk_last;
    } else {
      d.jerk[f] = (p(f + 2) - 2.0 * p(f + 1) + 2.0 * p(f - 1) - p(f - 2)) / (2.0 * dt3);
    }
  }
  return d;
}

double Distance(const BodyTrack& t, int f, P a, P b) { return (t.at(f, a) - t.at(f, b)).norm(); }

void ComputeDistances(const BodyTrack& t, FrameSeries* s) {
  for (int f = 0; f < t.num_frames; ++f) {
    // 1, 2: ankle to the same side's hip joint (leg extension), file units.
    const double foot_hip_l = Distance(t, f, P::kLeftFoot, P::kLeftHip);
    const double foot_hip_r = Distance(t, f, P::kRightFoot, P::kRightHip);
    (*s)[kFootHipLeft][f] = foot_hip_l;
    (*s)[kFootHipRight][f] = foot_hip_r;
    // 3, 4: wrist to the same side's shoulder ball joint (arm extension), file units.
    (*s)[kHandShoulderLeft][f] = Distance(t, f, P::kLeftHand, P::kLeftShoulder);
    (*s)[kHandShoulderRight][f] = Distance(t, f, P::kRightHand, P::kRightShoulder);
    // 5: wrist to wrist, file units.
    (*s)[kHandHand][f] = Distance(t, f, P::kLeftHand, P::kRightHand);
    // 6, 7: wrist to the head joint, file units.
    (*s)[kHandHeadLeft][f] = Distance(t, f, P::kLeftHand, P::kHead);
    (*s)[kHandHeadRight][f] = Distance(t, f, P::kRightHand, P::kHead);
    // 8, 9: wrist to the same side's hip joint, file units.
    (*s)[kHandHipLeft][f] = Distance(t, f, P::kLeftHand, P::kLeftHip);
    (*s)[kHandHipRight][f] = Distance(t, f, P::kRightHand, P::kRightHip);
    // 10: pelvis (root/hips joint) height above the floor plane, file units.
    const double hip_ground = t.at(f, P::kPelvis).z();
    (*s)[kHipGround][f] = hip_ground;
    // 11: pelvis height minus the mean of the two foot-hip distances (1, 2):
    // the part of the pelvis height that the legs' straight-line extension
    // does not explain, which shifts as the legs bend, spread or lift a foot
    // (the paper's "how much the legs are bent"), file units.
    (*s)[kHipGroundMinusFootHip][f] = hip_ground - 0.5 * (foot_hip_l + foot_hip_r);
    // 12: ankle to ankle (stance width or stride), file units.
    (*s)[kFootFoot][f] = Distance(t, f, P::kLeftFoot, P::kRightFoot);
    // 13, 14: wrist to the chest joint (arms near or away from the body), file units.
    (*s)[kHandChestLeft][f] = Distance(t, f, P::kLeftHand, P::kChest);
    (*s)[kHandChestRight][f] = Distance(t, f, P::kRightHand, P::kChest);
    // 29: torso height, straight-line pelvis to head joint (upright vs
    // bent over), file units.
    (*s)[kTorsoHeight][f] = Distance(t, f, P::kPelvis, P::kHead);
  }
}

void ComputeKinematics(const BodyTrack& t, FrameSeries* s) {
  const int n = t.num_frames;
  // Derivatives of the six parts that need them, each computed once; the
  // first five (pelvis, hands, feet) are the joints of features 16..26.
  constexpr P kMoving[6] = {P::kPelvis,   P::kLeftHand,  P::kRightHand,
                            P::kLeftFoot, P::kRightFoot, P::kHead};
  Derivatives d[6];
  for (int i = 0; i < 6; ++i) d[i] = Differentiate(t, kMoving[i]);

  const Series speed_series[5] = {kPelvisSpeed, kHandSpeedLeft, kHandSpeedRight, kFootSpeedLeft,
                                  kFootSpeedRight};
  const Series accel_series[5] = {kPelvisAcceleration, kHandAccelerationLeft,
                                  kHandAccelerationRight, kFootAccelerationLeft,
                                  kFootAccelerationRight};
  double* jerk = (*s)[kJerk];
  std::fill(jerk, jerk + n, 0.0);
  for (int i = 0; i < 5; ++i) {  // pelvis, hands, feet
    double* speed = (*s)[speed_series[i]];
    double* accel = (*s)[accel_series[i]];
    for (int f = 0; f < n; ++f) {
      // 16..20: speed |dp/dt| of pelvis, hands, feet, file units / s.
      speed[f] = d[i].velocity[f].norm();
      // 21..25: acceleration magnitude |d2p/dt2| of the same, file units / s^2.
      accel[f] = d[i].acceleration[f].norm();
      // 26: jerk, the mean over the same five joints of |d3p/dt3|, file units / s^3.
      jerk[f] += 0.2 * d[i].jerk[f].norm();
    }
  }

  // 15: deceleration peaks. Body-wide speed = mean speed of the five end
  // joints (head, hands, feet); its rate of change is a central difference,
  // and a frame is a peak when that rate is a local minimum (strictly below
  // the previous frame, not above the next, so a flat minimum counts once)
  // below -kDecelerationThresholdBhPerS2 (file units / s^2 before
  // normalising). The window code turns the count into peaks per second.
  std::vector<double> body_speed(n, 0.0);
  for (int i = 1; i < 6; ++i) {  // hands, feet, head
    for (int f = 0; f < n; ++f) body_speed[f] += 0.2 * d[i].velocity[f].norm();
  }
  const double dt = t.frame_time_s;
  std::vector<double> speed_rate(n);
  speed_rate[0] = (body_speed[1] - body_speed[0]) / dt;
  speed_rate[n - 1] = (body_speed[n - 1] - body_speed[n - 2]) / dt;
  for (int f = 1; f + 1 < n; ++f) {
    speed_rate[f] = (body_speed[f + 1] - body_speed[f - 1]) / (2.0 * dt);
  }
  double* peak = (*s)[kDecelerationPeak];
  std::fill(peak, peak + n, 0.0);
  for (int f = 1; f + 1 < n; ++f) {
    const double a = speed_rate[f];
    if (a < -kDecelerationThresholdBhPerS2 && a < speed_rate[f - 1] && a <= speed_rate[f + 1]) {
      peak[f] = 1.0;
    }
  }
}

void ComputeShape(const BodyTrack& t, FrameSeries* s) {
  for (int f = 0; f < t.num_frames; ++f) {
    // 27: box volume around head, hands and feet (the body's reach), file units^3.
    (*s)[kVolume5Joints][f] = FrameBoxVolume(t, f, Set(kEndParts));
    // 28: box volume around every mapped body part, file units^3.
    (*s)[kVolumeAllJoints][f] = FrameBoxVolume(t, f, Set(kAllParts));
    // 31..34: box volumes of the upper body (pelvis and above), the lower
    // body (pelvis and legs), and each side (one arm and leg with head, chest
    // and pelvis), file units^3.
    (*s)[kVolumeUpperBody][f] = FrameBoxVolume(t, f, Set(kUpperBody));
    (*s)[kVolumeLowerBody][f] = FrameBoxVolume(t, f, Set(kLowerBody));
    (*s)[kVolumeRightSide][f] = FrameBoxVolume(t, f, Set(kRightSide));
    (*s)[kVolumeLeftSide][f] = FrameBoxVolume(t, f, Set(kLeftSide));
    // 30: hands level. Each wrist is up (above the head joint), down (below
    // the pelvis joint) or middle (between, inclusive); the per-frame
    // shares average the two hands (0, 0.5 or 1), so the window means are
    // the share of hand-frames at each level; unitless.
    const double head = t.at(f, P::kHead).z();
    const double pelvis = t.at(f, P::kPelvis).z();
    double up = 0.0, down = 0.0;
    for (P hand : {P::kLeftHand, P::kRightHand}) {
      const double h = t.at(f, hand).z();
      if (h > head) {
        up += 0.5;
      } else if (h < pelvis) {
        down += 0.5;
      }
    }
    (*s)[kHandsUp][f] = up;
    (*s)[kHandsDown][f] = down;
    (*s)[kHandsMiddle][f] = 1.0 - up - down;
  }
}

void ComputeSpace(const BodyTrack& t, FrameSeries* s) {
  const int n = t.num_frames;
  std::vector<Eigen::Vector2d> path(n);
  for (int f = 0; f < n; ++f) path[f] = t.at(f, P::kPelvis).head<2>();
  // 35 (summed per window): horizontal pelvis path length, file units.
  double* step = (*s)[kPelvisStep];
  step[0] = 0.0;
  for (int f = 1; f < n; ++f) step[f] = (path[f] - path[f - 1]).norm();
  // 36: area per second. For frame f, the convex-hull area of the pelvis
  // ground positions over the kAreaSpanS (1 s = 30 frames) span centred on f,
  // shifted to lie inside the clip (the whole clip if shorter), divided by
  // the span's duration (frames x frame time): file units^2 / s.
  const int span =
      std::max(1, std::min(n, static_cast<int>(std::lround(kAreaSpanS / t.frame_time_s))));
  std::vector<double> hull_areas;
  SlidingHullAreas(path, span, &hull_areas);
  const double inv_span_s = 1.0 / (span * t.frame_time_s);
  double* area = (*s)[kAreaPerSecond];
  for (int f = 0; f < n; ++f) {
    const int start = std::clamp(f - span / 2, 0, n - span);
    area[f] = hull_areas[start] * inv_span_s;
  }
}

}  // namespace

FrameSeries ComputeFrameSeries(const BodyTrack& track) {
  FrameSeries s;
  s.num_frames = track.num_frames;
  s.data.assign(static_cast<size_t>(kNumSeries) * track.num_frames, 0.0);
  ComputeDistances(track, &s);
  ComputeKinematics(track, &s);
  ComputeShape(track, &s);
  ComputeSpace(track, &s);
  return s;
}

}  // namespace circumplex::features_internal
