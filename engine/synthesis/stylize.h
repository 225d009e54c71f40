// Stylize: re-perform a clip towards a target emotion (ALGORITHM.md
// sections 6-7), keeping its content and the look of captured motion.
//
//   analyse the clip -> keyframes (every keyframe_stride-th 30 Hz frame)
//   -> desired features f* = f + s * (RCMF(target) - RCMF(current))
//   -> rules g1 pelvis height, g2 head/torso, g3 hands, g4 tempo, solved in
//      that order with Ceres per keyframe -> full-body IK per keyframe (feet
//      pinned in contact) -> per-joint rotation change slerped to every
//      original frame -> time warp (tempo) resampled to the input's rate
//   -> re-analysis of the output (the achieved point).
//
// The output has the input's skeleton (hierarchy, names, channel layout) and
// frame rate; only its duration may change (tempo). Engine code: no gRPC.
// Cancellation is cooperative: the flag and the deadline are checked between
// keyframes and inside every Ceres solve, so a cancelled call returns
// CANCELLED (or DEADLINE_EXCEEDED) within milliseconds.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_STYLIZE_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_STYLIZE_H_

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/common/interval.h"
#include "engine/common/status.h"
#include "engine/common/stop_token.h"
#include "engine/model/clip_analysis.h"
#include "engine/model/emotion_space.h"
#include "engine/model/model.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"
#include "engine/synthesis/edit_region.h"
#include "engine/synthesis/emotion_curve.h"
#include "engine/synthesis/option_limits.h"
#include "engine/synthesis/rules.h"

namespace circumplex {

struct StylizeOptions {
  AffectPoint target;       // in the unit disk (|target| <= 1)
  double strength = 1.0;    // s in f* = f + s * (RCMF(e*) - RCMF(e))
  int keyframe_stride = 5;  // 30 Hz frames between keyframes
  // Rule coefficient bounds (c = 1 is the identity), within
  // kRuleCoefficientLimits (kTempoLimits for the tempo) and holding 1.
  Interval<double> pelvis_range = kDefaultPelvisRange;  // g1
  Interval<double> torso_range = kDefaultTorsoRange;    // g2
  Interval<double> hand_range = kDefaultHandRange;      // g3, each of the 8
  Interval<double> tempo_range = kDefaultTempoRange;    // g4
  int max_solver_iterations = 5;  // per rule per keyframe (warm starts converge in ~2)
  bool pin_feet = true;           // hold feet in ground contact where they were
  bool edit_tempo = true;         // false: g4 is skipped (c4 = 1, the duration is kept)
  // Gaussian smoothing of the rule coefficients over keyframes (sigma, in
  // keyframes; 0: none): keeps independent per-keyframe optima from
  // shaking the control joints (rules.h, SmoothCoefficients).
  double coefficient_smoothing_keyframes = 1.0;
  // Keyframe changes to frames: a C1 spline (true) or slerp/lerp (false);
  // see keyframe_interpolation.h.
  bool cubic_interpolation = true;
  // Closed loop: after a pass, when its output analyses farther than
  // pass_tolerance from the target, the next pass edits that output again
  // relative to its own analysed point (as a user repeating the edit would),
  // up to max_passes in all; the pass closest to the target is returned.
  // 1 is the paper's single pass. A pass that lands within the tolerance
  // ends the loop, so the cap only costs where the edit keeps missing; the
  // guards below end it early too. Two by default: each further pass
  // moves unseen clips a little further by a model that did not steer them,
  // and costs as much as the first (models/README.md has the figures).
  int max_passes = 2;
  double pass_tolerance = 0.1;  // distance in the disk
  // When no pass of the loop ends closer to the target than the input, the
  // loop runs once more, and after its first stalled pass (one gaining
  // less than 0.01) every pass aims the cluster's selected features at the
  // nearest training exemplar labelled closer to the target instead of the
  // RCMF shift: the exemplar analyser moves the point only once the clip's
  // mean features pass the midpoint to another exemplar, and the RCMF
  // shift, a mean over every motion content, often points at none. The
  // closer loop wins. Costs up to max_passes more passes, only on misses;
  // needs max_passes >= 2 and the exemplar predictor (Predictor::kExemplars;
  // with any other the rerun is skipped: there is no exemplar to aim at).
  bool exemplar_guidance = true;
  // Naturalness guard of the closed loop: a further pass whose output has a
  // frame-to-frame joint rotation step above this many degrees where the
  // input played at the same tempo has none is discarded and ends the loop
  // (passes compound the edit; the first pass is always kept, so a first
  // pass that adds one is redone with the tempo alone).
  // With pin_feet, a further pass whose planted feet slide more than 10%
  // faster than the input's at the same tempo is discarded the same way.
  double max_new_step_deg = 30.0;
  // Cue guard (motion_cues.h): an edit that asks for lower arousal never
  // plays faster and one that asks for higher never slower (the tempo
  // bounds narrow to that side of 1), and a further pass that moves the
  // hand or root speed against the requested arousal, or the torso height
  // against the requested valence, is discarded and ends the loop. The
  // analyser steers the loop; the cues keep it honest on clips the
  // analyser misreads.
  bool cue_guard = true;
  // Where the edit applies (edit_region.h): the whole clip by default. A
  // partial region turns the tempo rule off (the output keeps the input's
  // timing) and reports the analysis of the blended output as achieved.
  EditRegion region;
  // A target that changes along the clip (emotion_curve.h); when it has
  // keys it replaces `target`: each keyframe aims at the curve at its input
  // time, and the loop and the guards at the curve's mean.
  EmotionCurve curve;

  // Checks every option against its limits. An error names the option as
  // `name` maps its field ("strength", "pelvis_range.min", "target"): the
  // default gives "StylizeOptions.strength must be in [0, 2], got 3"; the
  // server passes "header." + field, a CLI its flag.
  Status Validate(const OptionNamer& name = {}) const;
};

enum class StylizeStage { kAnalysis, kRules, kIk, kInterpolation, kValidation };
const char* StylizeStageName(StylizeStage stage);  // "analysis", ...

// Caller-owned controls of one call. All optional.
struct StylizeControl {
  StopToken stop;  // the caller's cancel flag and deadline
  // Called from the working thread with the stage and the fraction of the
  // whole job done, [0, 1]; must be cheap and must not throw.
  std::function<void(StylizeStage stage, double fraction)> progress;
};

struct StylizeTimings {
  double analysis_s = 0, rules_s = 0, ik_s = 0, interpolation_s = 0, validation_s = 0;
  double total_s = 0;
};

// A rule coefficient over the keyframes (1 is the identity).
struct CoefficientSpread {
  double min = 1.0, mean = 1.0, max = 1.0;
};

// One selected feature the rules aimed at: the mean desired change over
// the keyframes aiming at it, and the change of the clip's mean that the
// output achieved, both in normalized units (the training range is [0, 1]);
// then what that achieved change alone does to the analysis model's
// estimate of the input (feature_attribution.h: the input's features with
// only this one moved by `achieved`, everything else held). The achieved
// change, not the desired one: the push says what the edit did through
// this feature. Zero for a feature the analysis model does not read (the
// cue ridge reads 26 cues; the rules aim at the clusters' selections).
struct FeatureChange {
  int feature = 0;  // column, Model::feature_names order
  double desired = 0.0;
  double achieved = 0.0;
  AffectPoint push;       // a change of (valence, arousal), not a point
  std::string push_word;  // DescribePush(push): its direction's word, or "none"
};

// What the rules and the IK did, for reports and tests.
// Why an edit held the tempo at 1 when the request let it move.
enum class TempoHold {
  kFree,      // nothing held it
  kByRegion,  // a partial edit (StylizeOptions::region) blends into the
              // input frame by frame, so it keeps the input's timing
};
// The reason in words for a summary ("" for kFree).
const char* TempoHoldText(TempoHold hold);

struct StylizeDiagnostics {
  int keyframes = 0;         // 30 Hz keyframes (every keyframe_stride-th frame and the last)
  int edited_keyframes = 0;  // keyframes whose coefficients are not all 1 (IK solved)
  // c4: > 1 plays faster; output duration ~ input / c4. With several passes
  // the product of theirs: the output is the input played through each
  // pass's uniform warp in turn (pass_tempos, in order; ApplyTimeWarp of
  // each reproduces the output's frame count exactly).
  double tempo = 1.0;
  std::vector<double> pass_tempos;
  // Means over keyframes of g1, g2 and the eight g3 coefficients.
  double mean_pelvis = 1.0, mean_torso = 1.0, mean_hands = 1.0;
  // The same over keyframes, as min/mean/max: g1 (pelvis height), g2 (head
  // over the torso), g3 per hand (its four coefficients together).
  CoefficientSpread pelvis, torso, left_hand, right_hand;
  // The selected features with the largest desired changes, most asked
  // first (at most kMaxFeatureChanges), beside what the output achieved.
  std::vector<FeatureChange> feature_changes;
  // What the analysis model saw change: the features it reads for the input
  // (FeatureProbe::read_features; the cue ridge's cues by default, which the
  // rules mostly do not aim at), by the length of their push, largest first
  // (at most kMaxFeatureChanges; ties: lower column first). `desired` is the
  // rules' mean ask where a keyframe aimed at the feature, else 0.
  std::vector<FeatureChange> read_feature_changes;
  int rule_solves = 0, rule_iterations = 0;
  // Sum over solves of Ceres' cost (1/2 sum r^2) before and after.
  double rule_initial_cost = 0.0, rule_final_cost = 0.0;
  // Worst IK miss over keyframes (file units): goals, and pinned feet.
  double ik_max_target_error_units = 0.0, ik_max_pin_error_units = 0.0;
  int planted_left_frames = 0, planted_right_frames = 0;  // input frames with feet locked
  int passes = 1;  // passes run (StylizeOptions::max_passes); the rest describes the returned one
  // Passes discarded by the naturalness guard: a new rotation jump
  // (max_new_step_deg) or planted feet sliding 10% faster than the input's.
  int rejected_passes = 0;
  int guided_passes = 0;        // passes run with exemplar guidance (exemplar_guidance)
  int cue_rejected_passes = 0;  // passes discarded by the cue guard (cue_guard)
  // Set when the returned pass (the first, always kept) moved a cue
  // against the request: which, and how far (ReversedCue).
  std::string reversed_cue;
  // Why the tempo stayed at 1 although it was asked to move (edit_tempo);
  // kFree when it was free to move (TempoHoldText gives the words).
  TempoHold tempo_held = TempoHold::kFree;
  // The point each keyframe of the returned pass was solved towards (the
  // target, or the curve at the keyframe's input time).
  std::vector<AffectPoint> keyframe_targets;
};

constexpr int kMaxFeatureChanges = 8;

struct StylizeResult {
  Clip clip;             // the edited clip, same skeleton and rate
  AffectPoint input;     // the input's analysed point
  AffectPoint target;    // as requested
  AffectPoint achieved;  // the output's analysed point
  double input_duration_s = 0;
  double output_duration_s = 0;
  StylizeTimings timings;
  StylizeDiagnostics diagnostics;
  // The output's analysis windows (centre time in output seconds, point):
  // the achieved timeline, to set beside a curve.
  std::vector<WindowPrediction> achieved_timeline;
  // The output's mean features, normalized (what feature_changes' achieved
  // values are measured from).
  Eigen::VectorXd output_feature_mean;
};

// `model` must be valid (bundle loading validates it).
Result<StylizeResult> Stylize(const Model& model, const Clip& clip, const StylizeOptions& options,
                              const StylizeControl& control = {});

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_STYLIZE_H_
