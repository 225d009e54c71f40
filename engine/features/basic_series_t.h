// Internal: the per-frame formulas of the basic features, on a generic
// scalar T (see track_view_t.h for why and for the Jet-safety rules).
//
// Both consumers call these: ComputeFrameSeries (basic_features.cc) runs
// them with T = double over a whole clip, the window evaluator with T =
// double or a Jet over one window's frames, so every definition exists once.
// Formulas read positions through a View (track_view_t.h) whose Scalar is
// the arithmetic type. D, the type of the frame time, is that scalar when
// the frame time is differentiated and double when it is not (a Jet divided
// by a double is cheaper than by a Jet). Units: body heights and seconds (the file's length unit
// divided out).
#ifndef CIRCUMPLEX_ENGINE_FEATURES_BASIC_SERIES_T_H_
#define CIRCUMPLEX_ENGINE_FEATURES_BASIC_SERIES_T_H_

#include <algorithm>
#include <cmath>

#include "engine/features/basic_features.h"
#include "engine/features/shape_geometry.h"
#include "engine/features/track_view_t.h"

namespace circumplex::features_internal {

// Basic features 1..14 and 29: straight-line distances between two joints,
// file units before normalising. 1, 2: ankle to the same side's hip joint
// (leg extension); 3, 4: wrist to the same side's shoulder ball joint (arm
// extension); 5: wrist to wrist; 6, 7: wrist to the head joint; 8, 9:
// wrist to the same side's hip joint; 12: ankle to ankle (stance width or
// stride); 13, 14: wrist to the chest joint (arms near or away from the
// body); 29: torso height, pelvis to head joint (upright vs bent over).
struct DistancePair {
  Series series;
  BodyPart a, b;
};
inline constexpr DistancePair kDistancePairs[] = {
    {kFootHipLeft, BodyPart::kLeftFoot, BodyPart::kLeftHip},
    {kFootHipRight, BodyPart::kRightFoot, BodyPart::kRightHip},
    {kHandShoulderLeft, BodyPart::kLeftHand, BodyPart::kLeftShoulder},
    {kHandShoulderRight, BodyPart::kRightHand, BodyPart::kRightShoulder},
    {kHandHand, BodyPart::kLeftHand, BodyPart::kRightHand},
    {kHandHeadLeft, BodyPart::kLeftHand, BodyPart::kHead},
    {kHandHeadRight, BodyPart::kRightHand, BodyPart::kHead},
    {kHandHipLeft, BodyPart::kLeftHand, BodyPart::kLeftHip},
    {kHandHipRight, BodyPart::kRightHand, BodyPart::kRightHip},
    {kFootFoot, BodyPart::kLeftFoot, BodyPart::kRightFoot},
    {kHandChestLeft, BodyPart::kLeftHand, BodyPart::kChest},
    {kHandChestRight, BodyPart::kRightHand, BodyPart::kChest},
    {kTorsoHeight, BodyPart::kPelvis, BodyPart::kHead},
};

// The joints of features 16..26 (pelvis, hands, feet) and their series.
inline constexpr BodyPart kKinematicParts[5] = {BodyPart::kPelvis, BodyPart::kLeftHand,
                                                BodyPart::kRightHand, BodyPart::kLeftFoot,
                                                BodyPart::kRightFoot};
inline constexpr Series kSpeedSeries[5] = {kPelvisSpeed, kHandSpeedLeft, kHandSpeedRight,
                                           kFootSpeedLeft, kFootSpeedRight};
inline constexpr Series kAccelerationSeries[5] = {kPelvisAcceleration, kHandAccelerationLeft,
                                                  kHandAccelerationRight, kFootAccelerationLeft,
                                                  kFootAccelerationRight};
// The end joints whose mean speed is the body-wide speed of feature 15, in
// the order of the sum (hands, feet, head).
inline constexpr BodyPart kBodySpeedParts[5] = {BodyPart::kLeftHand, BodyPart::kRightHand,
                                                BodyPart::kLeftFoot, BodyPart::kRightFoot,
                                                BodyPart::kHead};
// Weight of each of five joints in a mean over them (jerk, body-wide speed).
constexpr double kFiveJointWeight = 0.2;

// Box volume part sets.
namespace volume_parts {
using P = BodyPart;
// Feature 27: head, hands and feet (the body's reach).
inline constexpr P kEnd[5] = {P::kHead, P::kLeftHand, P::kRightHand, P::kLeftFoot, P::kRightFoot};
// Feature 28: every mapped body part.
inline constexpr P kAll[kNumBodyParts] = {
    P::kPelvis,   P::kChest,         P::kNeck,       P::kHead,      P::kLeftShoulder, P::kLeftElbow,
    P::kLeftHand, P::kRightShoulder, P::kRightElbow, P::kRightHand, P::kLeftHip,      P::kLeftKnee,
    P::kLeftFoot, P::kLeftToe,       P::kRightHip,   P::kRightKnee, P::kRightFoot,    P::kRightToe};
// 31: pelvis and everything above it.
inline constexpr P kUpper[] = {P::kPelvis,       P::kChest,         P::kNeck,      P::kHead,
                               P::kLeftShoulder, P::kRightShoulder, P::kLeftElbow, P::kRightElbow,
                               P::kLeftHand,     P::kRightHand};
// 32: pelvis and the legs.
inline constexpr P kLower[] = {P::kPelvis,    P::kLeftHip,   P::kRightHip,
                               P::kLeftKnee,  P::kRightKnee, P::kLeftFoot,
                               P::kRightFoot, P::kLeftToe,   P::kRightToe};
// 33, 34: one arm and leg plus the midline (head, chest, pelvis).
inline constexpr P kRight[] = {P::kRightShoulder, P::kRightElbow, P::kRightHand, P::kRightHip,
                               P::kRightKnee,     P::kRightFoot,  P::kRightToe,  P::kHead,
                               P::kChest,         P::kPelvis};
inline constexpr P kLeft[] = {P::kLeftShoulder, P::kLeftElbow, P::kLeftHand, P::kLeftHip,
                              P::kLeftKnee,     P::kLeftFoot,  P::kLeftToe,  P::kHead,
                              P::kChest,        P::kPelvis};
}  // namespace volume_parts

// The part set of a volume series (27: box around head, hands and feet; 28:
// around every mapped part; 31..34: upper body, lower body, right and left
// side), file units^3; count 0 for other series.
inline PartSet VolumeParts(Series s) {
  auto set = [](const auto& parts) {
    return PartSet{parts, static_cast<int>(sizeof(parts) / sizeof(parts[0]))};
  };
  switch (s) {
    case kVolume5Joints: return set(volume_parts::kEnd);
    case kVolumeAllJoints: return set(volume_parts::kAll);
    case kVolumeUpperBody: return set(volume_parts::kUpper);
    case kVolumeLowerBody: return set(volume_parts::kLower);
    case kVolumeRightSide: return set(volume_parts::kRight);
    case kVolumeLeftSide: return set(volume_parts::kLeft);
    default: return PartSet{nullptr, 0};
  }
}

// Finite differences of one part's track (at least 4 frames), as stencils
// sum_i weight[i] * p(frame[i]) / (divisor * dt^order). Central
// differences where the neighbours exist; at the ends, the one-sided
// difference over the first or last frames (velocity: 2 frames;
// acceleration: the neighbour's 3-frame value; jerk: the 4-frame third
// difference), so every frame has a value and none reads past the track.
// Velocity in body heights / s, acceleration / s^2, jerk / s^3. The views
// evaluate them (TrackViewT::Derivative, MixedViewT::Derivative), so a Jet
// part's stencil can be one fused pass over its derivative vectors. Every
// stencil's first weight is 1 and, with 2 or 4 terms, its last -1 (the
// plain view relies on it).
inline Stencil VelocityStencil(int f, int n) {
  if (f == 0) return {2, {1, 0}, {1.0, -1.0}, 1.0};
  if (f == n - 1) return {2, {n - 1, n - 2}, {1.0, -1.0}, 1.0};
  return {2, {f + 1, f - 1}, {1.0, -1.0}, 2.0};
}
inline Stencil AccelerationStencil(int f, int n) {
  const int g = std::clamp(f, 1, n - 2);
  return {3, {g + 1, g, g - 1}, {1.0, -2.0, 1.0}, 1.0};
}
inline Stencil JerkStencil(int f, int n) {
  if (f < 2) return {4, {3, 2, 1, 0}, {1.0, -3.0, 3.0, -1.0}, 1.0};
  if (f + 2 >= n) return {4, {n - 1, n - 2, n - 3, n - 4}, {1.0, -3.0, 3.0, -1.0}, 1.0};
  return {4, {f + 2, f + 1, f - 1, f - 2}, {1.0, -2.0, 2.0, -1.0}, 2.0};
}

// The scale of a stencil of derivative `order` (1..3): divisor * dt^order.
template <typename D>
D StencilScale(const Stencil& s, int order, const D& dt) {
  switch (order) {
    case 1: return s.divisor * dt;
    case 2: return s.divisor * (dt * dt);
    default: return s.divisor * (dt * dt * dt);
  }
}

template <typename View, typename D>
Vec3T<typename View::Scalar> VelocityAt(const View& t, BodyPart part, int f, const D& dt) {
  const Stencil s = VelocityStencil(f, t.num_frames);
  return t.Derivative(part, s, StencilScale(s, 1, dt));
}

template <typename View, typename D>
Vec3T<typename View::Scalar> AccelerationAt(const View& t, BodyPart part, int f, const D& dt) {
  const Stencil s = AccelerationStencil(f, t.num_frames);
  return t.Derivative(part, s, StencilScale(s, 2, dt));
}

template <typename View, typename D>
Vec3T<typename View::Scalar> JerkAt(const View& t, BodyPart part, int f, const D& dt) {
  const Stencil s = JerkStencil(f, t.num_frames);
  return t.Derivative(part, s, StencilScale(s, 3, dt));
}

template <typename View>
typename View::Scalar PartDistance(const View& t, int f, BodyPart a, BodyPart b) {
  return t.Distance(f, a, b);
}

// 10: pelvis (root/hips joint) height above the floor plane, file units.
template <typename View>
typename View::Scalar HipGroundAt(const View& t, int f) {
  return t.at(f, BodyPart::kPelvis).z();
}

// 11: pelvis height minus the mean of the two foot-hip distances (1, 2):
// the part of the pelvis height that the legs' straight-line extension does
// not explain, which shifts as the legs bend, spread or lift a foot (the
// paper's "how much the legs are bent"), file units.
template <typename T>
T HipGroundMinusFootHip(const T& hip_ground, const T& foot_hip_left, const T& foot_hip_right) {
  return hip_ground - 0.5 * (foot_hip_left + foot_hip_right);
}

// 26: jerk, the mean over pelvis, hands and feet of |d3p/dt3|, file units
// / s^3; jerk_norm(part) gives each part's |d3p/dt3| at the frame.
template <typename T, typename JerkNorm>
T MeanJerk(JerkNorm jerk_norm) {
  T sum(0.0);
  for (BodyPart part : kKinematicParts) sum += kFiveJointWeight * jerk_norm(part);
  return sum;
}

template <typename View, typename D>
typename View::Scalar MeanJerkAt(const View& t, int f, const D& dt) {
  return MeanJerk<typename View::Scalar>(
      [&](BodyPart part) { return SafeNorm(JerkAt(t, part, f, dt)); });
}

// Feature 15's body-wide speed: the mean speed of head, hands and feet,
// speed_of(part) giving each part's speed at the frame.
template <typename T, typename SpeedOf>
T BodySpeed(SpeedOf speed_of) {
  T sum(0.0);
  for (BodyPart part : kBodySpeedParts) sum += kFiveJointWeight * speed_of(part);
  return sum;
}

// How a series that depends on one frame and its neighbours only is
// computed: distances (1..14, 29), heights (10, 11), speeds (16..20:
// |dp/dt|, file units / s), accelerations (21..25: |d2p/dt2|, file units /
// s^2) and jerk (26). Resolved once per series, so the per-frame call is
// one switch.
struct PointFormula {
  enum Kind { kNone, kDistance, kSpeed, kAcceleration, kHipGround, kHipMinusFootHip, kJerk };
  Kind kind = kNone;
  BodyPart a = BodyPart::kPelvis, b = BodyPart::kPelvis;
};

constexpr PointFormula PointFormulaOf(Series s) {
  for (const DistancePair& d : kDistancePairs) {
    if (d.series == s) return {PointFormula::kDistance, d.a, d.b};
  }
  for (int i = 0; i < 5; ++i) {
    if (kSpeedSeries[i] == s) return {PointFormula::kSpeed, kKinematicParts[i], kKinematicParts[i]};
    if (kAccelerationSeries[i] == s) {
      return {PointFormula::kAcceleration, kKinematicParts[i], kKinematicParts[i]};
    }
  }
  if (s == kHipGround) return {PointFormula::kHipGround, BodyPart::kPelvis, BodyPart::kPelvis};
  if (s == kHipGroundMinusFootHip) {
    return {PointFormula::kHipMinusFootHip, BodyPart::kPelvis, BodyPart::kPelvis};
  }
  if (s == kJerk) return {PointFormula::kJerk, BodyPart::kPelvis, BodyPart::kPelvis};
  return {};
}

// The jerk of PointSeriesAt: by default MeanJerkAt; the evaluator passes
// one that takes constant parts' terms in double.
template <typename View, typename D>
struct DefaultMeanJerk {
  typename View::Scalar operator()(const View& t, int f, const D& dt) const {
    return MeanJerkAt(t, f, dt);
  }
};

template <typename View, typename D, typename Jerk = DefaultMeanJerk<View, D>>
typename View::Scalar PointSeriesAt(const View& t, const PointFormula& formula, int f, const D& dt,
                                    const Jerk& jerk = Jerk()) {
  using S = typename View::Scalar;
  switch (formula.kind) {
    case PointFormula::kDistance: return PartDistance(t, f, formula.a, formula.b);
    case PointFormula::kSpeed: return SafeNorm(VelocityAt(t, formula.a, f, dt));
    case PointFormula::kAcceleration: return SafeNorm(AccelerationAt(t, formula.a, f, dt));
    case PointFormula::kHipGround: return HipGroundAt(t, f);
    case PointFormula::kHipMinusFootHip:
      return HipGroundMinusFootHip<S>(
          HipGroundAt(t, f), PartDistance(t, f, BodyPart::kLeftFoot, BodyPart::kLeftHip),
          PartDistance(t, f, BodyPart::kRightFoot, BodyPart::kRightHip));
    case PointFormula::kJerk: return jerk(t, f, dt);
    case PointFormula::kNone: break;
  }
  return S(0.0);
}

// 30: hands level at frame f. Each wrist is up (above the head joint),
// down (below the pelvis joint) or middle (between, inclusive); the shares
// average the two hands (0, 0.5 or 1), so window means are the share of
// hand-frames at each level; unitless and piecewise constant, so values only.
template <typename View>
void HandsLevelAt(const View& t, int f, double* up, double* down) {
  const double head = t.at(f, BodyPart::kHead).z();
  const double pelvis = t.at(f, BodyPart::kPelvis).z();
  *up = 0.0;
  *down = 0.0;
  for (BodyPart hand : {BodyPart::kLeftHand, BodyPart::kRightHand}) {
    const double h = t.at(f, hand).z();
    if (h > head) {
      *up += 0.5;
    } else if (h < pelvis) {
      *down += 0.5;
    }
  }
}

// 35 (summed per window): the horizontal pelvis step from frame f - 1 to f
// (f >= 1), file units.
template <typename View>
typename View::Scalar PelvisStepAt(const View& t, int f) {
  return SafeNorm(t.at(f, BodyPart::kPelvis).template head<2>() -
                  t.at(f - 1, BodyPart::kPelvis).template head<2>());
}

// 36: area per second. For frame f, the convex-hull area of the pelvis
// ground positions over the kAreaSpanS (1 s = 30 frames) span centred on
// f, shifted to lie inside the track (the whole track if shorter), divided
// by the span's duration (frames x frame time): file units^2 / s.
inline int AreaSpanFrames(int num_frames, double frame_time_s) {
  return std::max(1,
                  std::min(num_frames, static_cast<int>(std::lround(kAreaSpanS / frame_time_s))));
}
inline int AreaSpanStart(int f, int span, int num_frames) {
  return std::clamp(f - span / 2, 0, num_frames - span);
}

}  // namespace circumplex::features_internal

#endif  // CIRCUMPLEX_ENGINE_FEATURES_BASIC_SERIES_T_H_
