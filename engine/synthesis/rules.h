// The four feature-modification rules of the paper's Table 2 (ALGORITHM.md
// section 7, step 4), and the per-keyframe solves that pick their
// coefficients. c = 1 is the identity of every rule.
//
// Geometry lives in the body track's space (body_track.h: x, y horizontal,
// h above the floor, all in body heights), where the features are computed;
// the full-body IK then realises the moved control parts on the skeleton.
// Each rule moves whole frames of the track so the features see a
// consistent body:
//   g1(c1) pelvis height h. c1 >= 1 lowers it, h' = h / c1 (never through
//       the floor, steps shrink near it); c1 < 1 raises it towards the
//       T-pose height h_T, h' = h + max(h_T - h, 0) (1 - c1) (never above
//       h_T). The upper body (chest, neck, head, arms) and the hips move
//       with the pelvis, the knees half as much, the feet stay.
//   g2(c2) head. d = pelvis - head, d_T = (0, 0, -L_T) (upright, L_T the
//       pelvis-to-head chain length); d' = d_T - (d_T - d) / c2, so c2 > 1
//       straightens towards upright and c2 < 1 bends further. The head moves
//       by d - d'; the neck, chest and each shoulder by that times its share
//       w = |p - pelvis| / |head - pelvis| (clamped to [0, 1]) of the torso,
//       the way a spine bends; elbows and hands follow their shoulder.
//   g3(c) hands, four coefficients per hand (head, chest, pelvis, ground):
//       p_hand += [d_head (c_head - 1) + d_chest (c_chest - 1)
//                  + d_pelvis (c_pelvis - 1) + d_ground (c_ground - 1)] / 4
//       with d_j the vector from the hand to joint j (ground: straight down
//       to the floor); the elbow moves half as much.
//   g4(c4) tempo: the frame rate times c4 (c4 > 1 faster), one global value
//       (see SolveTempoRule for why).
//
// Solving (paper Eq. 6): per keyframe t, min_c sum_i (f*_ti - f_ti(c))^2 over
// the rule's affected columns that the keyframe's cluster selected, with
// f_t(c) the features of keyframe t's window after displacing every frame of
// it with c (c is constant over the window; the IK applies it at the
// keyframe itself). Rules run in order g1 -> g2 -> g3, each on the window
// its predecessors edited; g4 then runs once over every keyframe's edited
// window. Residuals are in normalised units (Model::normalization, not
// clamped, so the gradient survives outside the training range) plus a
// weak prior kCoefficientPrior (c - 1)^2 that settles directions the
// features do not see (g3 has eight coefficients for a handful of
// features). Ceres' bounded trust-region solver (Levenberg-Marquardt) with
// automatic derivatives starts at c = 1; cancellation and the deadline are
// checked after every iteration.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_RULES_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_RULES_H_

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "engine/common/interval.h"
#include "engine/common/span.h"
#include "engine/common/status.h"
#include "engine/common/stop_token.h"
#include "engine/features/body_track.h"
#include "engine/features/window_evaluator.h"
#include "engine/model/normalization.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"
#include "engine/synthesis/option_limits.h"

namespace circumplex {

enum class RuleId : int { kPelvis = 0, kTorso, kHands, kTempo };
constexpr int kNumRules = 4;

// g3's coefficients: left hand head, chest, pelvis, ground, then the right.
constexpr int kNumHandCoefficients = 8;
enum HandCoefficient : int { kHandToHead = 0, kHandToChest, kHandToPelvis, kHandToGround };

// Weight of the (c - 1)^2 prior, against squared normalised feature errors:
// moving a coefficient by 0.1 costs what a feature error of 0.01 does.
constexpr double kCoefficientPrior = 1e-2;

struct KeyframeCoefficients {
  double pelvis = 1.0;                                                     // g1
  double torso = 1.0;                                                      // g2
  std::array<double, kNumHandCoefficients> hands{1, 1, 1, 1, 1, 1, 1, 1};  // g3

  bool IsIdentity() const;
};

// T-pose references and reaches of one body, in body heights.
struct RuleBody {
  double pelvis_tpose_height = 0.0;  // h_T: the pelvis above the floor on straight legs
  double torso_tpose_length = 0.0;   // L_T: pelvis to head along the skeleton's chain
  // How far the head gets from the pelvis in this clip (its most upright
  // moment): g2 never asks for more, since no spine bend could reach it and
  // the IK would lift the whole body towards the head instead.
  double torso_reach = 0.0;
  // Shoulder to wrist with the arm straight (upper arm plus forearm, 0.995
  // of it), left and right: g3 keeps each hand within it, so the IK reaches
  // every hand goal without leaning the torso after it.
  std::array<double, 2> arm_reach{};
};

// h_T = the legs' straight length (hip-knee plus knee-ankle, median over
// frames of the track) + the pelvis's height above the hip joints + the
// planted ankle's height (both medians); L_T from the skeleton's bone
// lengths between pelvis and head; the reaches from the track (max and
// medians over frames). Errors when a length is not positive.
Result<RuleBody> MeasureRuleBody(const Clip& clip, const HumanoidMap& map, const BodyMetrics& body,
                                 const BodyTrack& track);

// The per-frame part of MeasureRuleBody from a track's frames given one at
// a time, in frame order (each frame's kNumBodyParts parts), so that a long
// clip's whole track need not be held: Finish gives MeasureRuleBody's
// values to the bit. What it holds is six values per frame.
class RuleBodyMeter {
 public:
  void Add(const Eigen::Vector3d* parts);
  Result<RuleBody> Finish(const Clip& clip, const HumanoidMap& map, const BodyMetrics& body);

 private:
  std::vector<double> legs_, pelvis_above_hips_, ankles_, arms_[2];
  double torso_reach_ = 0.0;
};

// Basic-feature rows (1..37) each spatial rule changes, by its geometry
// above (tempo: every column whose value depends on the frame time).
bool RuleAffectsColumn(RuleId rule, int column);
// Body parts a rule displaces (for WindowTrackT::differentiated).
std::array<bool, kNumBodyParts> RuleDisplacedParts(RuleId rule);
// How a tempo column scales with the frame-rate factor c4: as c4^order
// (1 speeds and per-second rates, 2 accelerations, 3 jerk); 0 for a column
// that does not depend on time.
int TempoOrder(int column);

//------------------------------------------------------------------------------
// Rule geometry on one frame. The *Move templates read the frame before the
// rule (`in`, kNumBodyParts positions in double) and write the parts the
// rule displaces (RuleDisplacedParts) into `out` as T, leaving the other
// entries of `out` untouched: the cost functors differentiate the
// coefficients without turning the whole body into Jets. The Apply*
// functions edit a double frame in place.

namespace rules_internal {
inline double ValueOf(double x) { return x; }
template <typename T>
double ValueOf(const T& x) {
  return ValueOf(x.a);  // ceres::Jet
}
template <typename T>
T SafeLength(const Eigen::Matrix<T, 3, 1>& v) {
  using std::sqrt;
  const T n2 = v.squaredNorm();
  return ValueOf(n2) > 0.0 ? sqrt(n2) : T(0.0);
}
inline const Eigen::Vector3d& At(const Eigen::Vector3d* frame, BodyPart p) {
  return frame[static_cast<int>(p)];
}
template <typename T>
Eigen::Matrix<T, 3, 1>& Out(Eigen::Matrix<T, 3, 1>* frame, BodyPart p) {
  return frame[static_cast<int>(p)];
}
}  // namespace rules_internal

template <typename T>
void PelvisRuleMove(const RuleBody& body, const T& c1, const Eigen::Vector3d* in,
                    Eigen::Matrix<T, 3, 1>* out) {
  using rules_internal::At;
  using rules_internal::Out;
  using P = BodyPart;
  const double h = At(in, P::kPelvis).z();
  T dh;
  if (rules_internal::ValueOf(c1) >= 1.0) {
    dh = h / c1 - h;
  } else {
    dh = std::max(body.pelvis_tpose_height - h, 0.0) * (1.0 - c1);
  }
  constexpr P kWithPelvis[] = {P::kPelvis,       P::kChest,     P::kNeck,     P::kHead,
                               P::kLeftShoulder, P::kLeftElbow, P::kLeftHand, P::kRightShoulder,
                               P::kRightElbow,   P::kRightHand, P::kLeftHip,  P::kRightHip};
  for (P p : kWithPelvis) {
    Out(out, p) = At(in, p).template cast<T>();
    Out(out, p).z() += dh;
  }
  for (P p : {P::kLeftKnee, P::kRightKnee}) {
    Out(out, p) = At(in, p).template cast<T>();
    Out(out, p).z() += 0.5 * dh;
  }
}

template <typename T>
void TorsoRuleMove(const RuleBody& body, const T& c2, const Eigen::Vector3d* in,
                   Eigen::Matrix<T, 3, 1>* out) {
  using rules_internal::At;
  using rules_internal::Out;
  using rules_internal::ValueOf;
  using P = BodyPart;
  using V = Eigen::Matrix<T, 3, 1>;
  const Eigen::Vector3d& pelvis = At(in, P::kPelvis);
  const Eigen::Vector3d d = pelvis - At(in, P::kHead);
  const Eigen::Vector3d d_t(0.0, 0.0, -body.torso_tpose_length);
  V d_new = d_t.template cast<T>() - (d_t - d).template cast<T>() / c2;
  const T length = rules_internal::SafeLength(d_new);
  if (ValueOf(length) > body.torso_reach) d_new *= body.torso_reach / length;
  const V move = d.template cast<T>() - d_new;  // the head's displacement
  // Shares of the torso (geometry, not unknowns).
  const double torso = d.norm();
  auto share = [&](P p) {
    if (!(torso > 0.0)) return 0.0;
    return std::clamp((At(in, p) - pelvis).norm() / torso, 0.0, 1.0);
  };
  auto put = [&](P p, double w) { Out(out, p) = At(in, p).template cast<T>() + w * move; };
  put(P::kHead, 1.0);
  put(P::kNeck, share(P::kNeck));
  put(P::kChest, share(P::kChest));
  const double w_left = share(P::kLeftShoulder), w_right = share(P::kRightShoulder);
  for (P p : {P::kLeftShoulder, P::kLeftElbow, P::kLeftHand}) put(p, w_left);
  for (P p : {P::kRightShoulder, P::kRightElbow, P::kRightHand}) put(p, w_right);
}

// The hand rule with its coefficients already scaled, a = (c - 1) / 4
// (kNumHandCoefficients values): the cost functor scales them once per
// evaluation rather than once per frame. Writes the two hands and elbows.
template <typename T>
void HandRuleMoveScaled(const RuleBody& body, const T* a, const Eigen::Vector3d* in,
                        Eigen::Matrix<T, 3, 1>* out) {
  using rules_internal::At;
  using rules_internal::Out;
  using rules_internal::ValueOf;
  using P = BodyPart;
  const P hands[2] = {P::kLeftHand, P::kRightHand};
  const P elbows[2] = {P::kLeftElbow, P::kRightElbow};
  const P shoulders[2] = {P::kLeftShoulder, P::kRightShoulder};
  for (int side = 0; side < 2; ++side) {
    const T* k = a + 4 * side;
    const Eigen::Vector3d& hand = At(in, hands[side]);
    const Eigen::Vector3d to_head = At(in, P::kHead) - hand;
    const Eigen::Vector3d to_chest = At(in, P::kChest) - hand;
    const Eigen::Vector3d to_pelvis = At(in, P::kPelvis) - hand;
    // d_head a_head + d_chest a_chest + d_pelvis a_pelvis + d_ground
    // a_ground, d_ground = (0, 0, -h): double vectors times T, coordinate by
    // coordinate (no vector temporaries of Jets).
    Eigen::Matrix<T, 3, 1>& moved = Out(out, hands[side]);
    for (int i = 0; i < 3; ++i) {
      moved[i] = to_head[i] * k[kHandToHead] + to_chest[i] * k[kHandToChest] +
                 to_pelvis[i] * k[kHandToPelvis];
    }
    moved[2] -= hand.z() * k[kHandToGround];
    // Within the straight arm's reach of the shoulder (never shortened: a
    // hand already beyond it, by capture noise, may stay where it is). The
    // test runs on values; only a clamped hand pays for a T length.
    const Eigen::Vector3d from_shoulder = hand - At(in, shoulders[side]);
    const double reach = std::max(body.arm_reach[side], from_shoulder.norm());
    const Eigen::Vector3d arm_value(ValueOf(moved[0]) + from_shoulder[0],
                                    ValueOf(moved[1]) + from_shoulder[1],
                                    ValueOf(moved[2]) + from_shoulder[2]);
    if (arm_value.norm() > reach) {
      Eigen::Matrix<T, 3, 1> arm;
      for (int i = 0; i < 3; ++i) arm[i] = moved[i] + from_shoulder[i];
      const T scale = reach / rules_internal::SafeLength(arm);
      for (int i = 0; i < 3; ++i) moved[i] = arm[i] * scale - from_shoulder[i];
    }
    // moved holds the displacement so far; the elbow takes half of it.
    Eigen::Matrix<T, 3, 1>& elbow = Out(out, elbows[side]);
    const Eigen::Vector3d& elbow_in = At(in, elbows[side]);
    for (int i = 0; i < 3; ++i) {
      elbow[i] = elbow_in[i] + 0.5 * moved[i];
      moved[i] += hand[i];
    }
  }
}

// c: kNumHandCoefficients values (HandCoefficient order, left hand first).
template <typename T>
void HandRuleMove(const RuleBody& body, const T* c, const Eigen::Vector3d* in,
                  Eigen::Matrix<T, 3, 1>* out) {
  T a[kNumHandCoefficients];
  for (int i = 0; i < kNumHandCoefficients; ++i) a[i] = 0.25 * (c[i] - 1.0);
  HandRuleMoveScaled(body, a, in, out);
}

inline void ApplyPelvisRule(const RuleBody& body, double c1, Eigen::Vector3d* frame) {
  std::array<Eigen::Vector3d, kNumBodyParts> in;
  std::copy(frame, frame + kNumBodyParts, in.begin());
  PelvisRuleMove(body, c1, in.data(), frame);
}
inline void ApplyTorsoRule(const RuleBody& body, double c2, Eigen::Vector3d* frame) {
  std::array<Eigen::Vector3d, kNumBodyParts> in;
  std::copy(frame, frame + kNumBodyParts, in.begin());
  TorsoRuleMove(body, c2, in.data(), frame);
}
inline void ApplyHandRule(const RuleBody& body, const double* c, Eigen::Vector3d* frame) {
  std::array<Eigen::Vector3d, kNumBodyParts> in;
  std::copy(frame, frame + kNumBodyParts, in.begin());
  HandRuleMove(body, c, in.data(), frame);
}

// Applies g1, g2 and g3 with the given coefficients to one frame.
inline void ApplySpatialRules(const RuleBody& body, const KeyframeCoefficients& c,
                              Eigen::Vector3d* frame) {
  ApplyPelvisRule(body, c.pelvis, frame);
  ApplyTorsoRule(body, c.torso, frame);
  ApplyHandRule(body, c.hands.data(), frame);
}

//------------------------------------------------------------------------------
// Solving.

struct RuleBounds {
  Interval<double> pelvis = kDefaultPelvisRange;
  Interval<double> torso = kDefaultTorsoRange;
  Interval<double> hand = kDefaultHandRange;
  Interval<double> tempo = kDefaultTempoRange;
};

struct RuleSolveOptions {
  RuleBounds bounds;
  int max_iterations = 20;  // per rule per keyframe
  bool tempo = true;        // false: c4 = 1
  StopToken stop;           // checked between keyframes and every iteration
};

// One keyframe's problem: its window of the track and what its features
// should become.
struct RuleKeyframe {
  int frame = 0;                         // the keyframe, a track frame
  int window_begin = 0, window_end = 0;  // its window, track frames
  // Normalised desired value of every column (kNumDerivedFeatures), the
  // window's own normalised values (unclamped; a rule none of whose columns
  // asks for a change is not solved, so c stays exactly 1), and the columns
  // each spatial rule may use (the keyframe cluster's selection).
  Eigen::VectorXd desired;
  Eigen::VectorXd current;
  const std::vector<int>* selected = nullptr;
};

struct RuleStats {
  int solves = 0;      // Ceres solves run
  int iterations = 0;  // their iterations
  int unusable = 0;    // solves whose result Ceres flagged unusable (kept c = 1)
  double initial_cost = 0.0, final_cost = 0.0;  // summed over solves
};

// Solves g1, g2, g3 for one keyframe. Each solve starts at c = 1, or at
// `warm_start` (may be null; the previous keyframe's solution when it shares
// the cluster, so its problem is nearly the same and a couple of iterations
// finish it); a rule whose residuals are already zero at c = 1 keeps c = 1
// exactly either way.
Result<KeyframeCoefficients> SolveSpatialRules(const BodyTrack& track, const RuleBody& body,
                                               const FeatureNormalization& normalization,
                                               const RuleKeyframe& keyframe,
                                               const RuleSolveOptions& options,
                                               const KeyframeCoefficients* warm_start,
                                               RuleStats* stats);

// Smooths each coefficient over the keyframes with a Gaussian of
// `sigma_keyframes` keyframes (truncated at 3 sigma, renormalised at the
// ends). Per-keyframe solves are independent, and the features' max and min
// make their cost landscapes rugged, so neighbouring keyframes can land on
// different optima (g2 flipping between 0.9 and 1.05 from one keyframe to
// the next); the IK would turn that into a shaking head and the analysis
// into extra acceleration. Smoothing works on c - 1, so a run of identity
// keyframes stays exactly the identity. sigma <= 0 leaves them as they are.
void SmoothCoefficients(double sigma_keyframes, Span<KeyframeCoefficients> coefficients);

// The keyframe's frame of the track after g1..g3 with `c`.
std::array<Eigen::Vector3d, kNumBodyParts> EditFrame(const BodyTrack& track, const RuleBody& body,
                                                     int frame, const KeyframeCoefficients& c);

// Solves g4: one tempo factor for the whole clip, over every keyframe's
// window after its spatial rules (`coefficients`, one per target) and every
// tempo column with a training range, selected or not. Why one value: the
// RCMF shift is the same for all keyframes of a cluster, so per-keyframe
// optima differ mostly by window noise; a uniform tempo keeps the
// performance's rhythm (a dance stays on its beat pattern, just faster or
// slower), cannot stutter, and the duration changes by exactly 1 / c4. Why
// every tempo column: models rarely select speeds (they differ more between
// a walk and a bow than between emotions), yet the relative edit only
// shifts each window's own speeds, and a sadder motion that keeps its speed
// looks wrong; the tempo changes no spatial feature, so it cannot undo the
// other rules. The solve holds three sums per time order, not a residual
// per keyframe and column (costs/rule_tempo_cost.h).
Result<double> SolveTempoRule(const BodyTrack& track, const RuleBody& body,
                              Span<const KeyframeCoefficients> coefficients,
                              Span<const RuleKeyframe> targets,
                              const FeatureNormalization& normalization,
                              const RuleSolveOptions& options, RuleStats* stats);

// Writes keyframe k's problem (0 <= k < the keyframe count) into *out,
// whose vectors it may reuse. A long clip's problems are two feature
// vectors per keyframe, together a third of its decoded values: a caller
// that can make them again from what it holds anyway (stylize.cc) makes
// them one at a time instead of keeping them all.
using RuleKeyframeSource = std::function<void(int k, RuleKeyframe* out)>;

// SolveTempoRule over coefficients.size() keyframes made by `targets`,
// each once, in keyframe order.
Result<double> SolveTempoRule(const BodyTrack& track, const RuleBody& body,
                              Span<const KeyframeCoefficients> coefficients,
                              const RuleKeyframeSource& targets,
                              const FeatureNormalization& normalization,
                              const RuleSolveOptions& options, RuleStats* stats);

// The track keyframe k's window (with its context frames) is read from:
// one track of the whole clip, or a span's holding that window
// (BodyTrack::first_frame), which a long clip makes a few keyframes at a
// time rather than holding its whole track. Asked for keyframes in order.
using RuleTrackSource = std::function<Result<const BodyTrack*>(int k)>;

// SolveTempoRule with each keyframe's window read from `tracks`.
Result<double> SolveTempoRule(const RuleTrackSource& tracks, const RuleBody& body,
                              Span<const KeyframeCoefficients> coefficients,
                              const RuleKeyframeSource& targets,
                              const FeatureNormalization& normalization,
                              const RuleSolveOptions& options, RuleStats* stats);

// Body-track displacement (body heights) to a world displacement (file units).
Eigen::Vector3d BodyToWorldDelta(const BodyMetrics& body, const Eigen::Vector3d& delta_body);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_RULES_H_
