#include "engine/synthesis/stylize.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/common/stop_token.h"
#include "engine/features/body_track.h"
#include "engine/features/features.h"
#include "engine/model/clip_analysis.h"
#include "engine/model/cue_ridge.h"
#include "engine/model/emotion_space.h"
#include "engine/model/feature_attribution.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/resample.h"
#include "engine/motion/rotation.h"
#include "engine/synthesis/compact_deltas.h"
#include "engine/synthesis/foot_contacts.h"
#include "engine/synthesis/ik.h"
#include "engine/synthesis/joint_limits.h"
#include "engine/synthesis/keyframe_interpolation.h"
#include "engine/synthesis/motion_cues.h"
#include "engine/synthesis/rcm_functions.h"
#include "engine/synthesis/rule_tracks.h"
#include "engine/synthesis/rules.h"
#include "engine/synthesis/time_warp.h"
#include "engine/synthesis/warped_reference.h"

namespace circumplex {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// A rule coefficient's bounds: they must hold c = 1 (the identity, where
// every solve starts) and stay within [floor, ceiling].
// A rule's bounds: within `limits` and holding 1, each end named on its own
// (`min_name` for "pelvis_range.min", `max_name` for "pelvis_range.max").
Status CheckCoefficientRange(const std::string& min_name, const std::string& max_name,
                             const Interval<double>& range, const Interval<double>& limits) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckIn(min_name, range.min, {limits.min, 1.0}));
  return CheckIn(max_name, range.max, {1.0, limits.max});
}

void Progress(const StylizeControl& control, StylizeStage stage, double fraction) {
  if (control.progress) control.progress(stage, std::clamp(fraction, 0.0, 1.0));
}

// Share of the whole job at the start of each stage (rough, from the
// Release bench: rules and IK dominate).
constexpr double kStageStart[] = {0.0, 0.1, 0.55, 0.9, 0.95, 1.0};

struct Keyframe {
  int frame = 0;   // 30 Hz frame
  int window = 0;  // index of its window in the analysis
};

// Keyframes: every stride-th 30 Hz frame and the last one (so the end of
// the clip is edited rather than held from the last full stride).
std::vector<Keyframe> ChooseKeyframes(int frames, int stride, int num_windows, int window_frames) {
  std::vector<Keyframe> out;
  for (int f = 0; f < frames; f += stride) out.push_back({f, 0});
  if (out.back().frame != frames - 1) out.push_back({frames - 1, 0});
  for (Keyframe& k : out) {
    // The window centred on the keyframe (start + length / 2 = frame),
    // shifted inside the clip near its ends.
    k.window = std::clamp(k.frame - window_frames / 2, 0, num_windows - 1);
  }
  return out;
}

// The window's normalised features f, unclamped (as the rules' residuals
// use them), and the desired f* = f + shift, clamped to [0, 1] but never
// past f itself, so an edit never drags a feature that already lies outside
// the training range back across it, and a zero shift gives f* = f exactly.
void DesiredFeatures(const FeatureNormalization& normalization, const Eigen::VectorXd& raw,
                     const Eigen::VectorXd& shift, Eigen::VectorXd* current,
                     Eigen::VectorXd* desired) {
  *current = normalization.ApplyRowUnclamped(raw);
  desired->resize(kNumDerivedFeatures);
  for (int c = 0; c < kNumDerivedFeatures; ++c) {
    const double f = (*current)[c];
    if (!(normalization.max[c] - normalization.min[c] > 0.0)) {
      (*desired)[c] = f;  // 0.5, never used: such columns get no residual
      continue;
    }
    (*desired)[c] = std::clamp(f + shift[c], std::min(0.0, f), std::max(1.0, f));
  }
}

// The exemplar-guided shift of one pose cluster (normalised columns, zero
// outside the cluster's selected ones): the change of the clip's mean
// features in the cluster, `mean_row`, that carries them onto the nearest
// training exemplar whose label lies closer to `target` than the cluster's
// own prediction does. The analyser (model.h, Predictor::kExemplars) moves
// the point only once the mean features pass the midpoint to another
// exemplar; the RCMF shift, a mean over every motion content, often points
// at none. Nothing when no exemplar is closer or the model predicts with
// the RBF regression.
std::optional<Eigen::VectorXd> ExemplarShift(const ClusterModel& cm, Predictor predictor,
                                             const Eigen::VectorXd& mean_row,
                                             const AffectPoint& target) {
  if (predictor != Predictor::kExemplars || cm.exemplars.rows() == 0) return std::nullopt;
  const std::vector<int>& sel = cm.selection.selected;
  Eigen::VectorXd picked(static_cast<Eigen::Index>(sel.size()));
  for (size_t i = 0; i < sel.size(); ++i) picked[i] = mean_row[sel[i]];
  const Eigen::VectorXd projected = cm.pca.ProjectRow(picked);
  const Eigen::RowVectorXd query =
      projected.transpose().cwiseProduct(cm.exemplar_scale.transpose());
  const AffectPoint here = cm.PredictFromExemplars(projected);
  const double here_distance =
      std::hypot(here.valence - target.valence, here.arousal - target.arousal);
  Eigen::Index best = -1;
  double best_d2 = 0.0;
  for (Eigen::Index e = 0; e < cm.exemplars.rows(); ++e) {
    const double label_distance = std::hypot(cm.exemplar_points(e, 0) - target.valence,
                                             cm.exemplar_points(e, 1) - target.arousal);
    if (!(label_distance < here_distance - 1e-9)) continue;
    const double d2 = (cm.exemplars.row(e) - query).squaredNorm();
    if (best < 0 || d2 < best_d2) {
      best = e;
      best_d2 = d2;
    }
  }
  if (best < 0) return std::nullopt;
  const Eigen::VectorXd step_projected =
      ((cm.exemplars.row(best) - query).array() / cm.exemplar_scale.transpose().array())
          .transpose();
  const Eigen::VectorXd step_selected = cm.pca.components * step_projected;
  Eigen::VectorXd shift = Eigen::VectorXd::Zero(kNumDerivedFeatures);
  for (size_t i = 0; i < sel.size(); ++i)
    shift[sel[i]] = step_selected[static_cast<Eigen::Index>(i)];
  return shift;
}

}  // namespace

Status StylizeOptions::Validate(const OptionNamer& name) const {
  const auto field = [&name](std::string_view f) { return NameOption(name, "StylizeOptions", f); };
  if (!std::isfinite(target.valence) || !std::isfinite(target.arousal) ||
      Radius(target) > 1.0 + 1e-9) {
    return InvalidArgumentError(field("target") + " must lie in the unit disk, got (" +
                                MessageNumber(target.valence) + ", " +
                                MessageNumber(target.arousal) + ")");
  }
  CIRCUMPLEX_RETURN_IF_ERROR(CheckIn(field("strength"), strength, kStrengthLimits));
  CIRCUMPLEX_RETURN_IF_ERROR(
      CheckIn(field("keyframe_stride"), keyframe_stride, kKeyframeStrideLimits));
  const auto check_range = [&field](std::string_view f, const Interval<double>& range,
                                    const Interval<double>& limits) {
    return CheckCoefficientRange(field(std::string(f) + ".min"), field(std::string(f) + ".max"),
                                 range, limits);
  };
  CIRCUMPLEX_RETURN_IF_ERROR(check_range("pelvis_range", pelvis_range, kRuleCoefficientLimits));
  CIRCUMPLEX_RETURN_IF_ERROR(check_range("torso_range", torso_range, kRuleCoefficientLimits));
  CIRCUMPLEX_RETURN_IF_ERROR(check_range("hand_range", hand_range, kRuleCoefficientLimits));
  CIRCUMPLEX_RETURN_IF_ERROR(check_range("tempo_range", tempo_range, kTempoLimits));
  CIRCUMPLEX_RETURN_IF_ERROR(CheckIn(field("coefficient_smoothing_keyframes"),
                                     coefficient_smoothing_keyframes, kCoefficientSmoothingLimits));
  CIRCUMPLEX_RETURN_IF_ERROR(CheckIn(field("max_passes"), max_passes, kMaxPassesLimits));
  CIRCUMPLEX_RETURN_IF_ERROR(
      CheckIn(field("pass_tolerance"), pass_tolerance, kPassToleranceLimits));
  if (!kMaxNewStepDegLimits.Contains(max_new_step_deg) || max_new_step_deg == 0.0) {
    return InvalidArgumentError(field("max_new_step_deg") + " must be in (0, " +
                                MessageNumber(kMaxNewStepDegLimits.max) + "], got " +
                                MessageNumber(max_new_step_deg));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(
      CheckIn(field("max_solver_iterations"), max_solver_iterations, kSolverIterationsLimits));
  CIRCUMPLEX_RETURN_IF_ERROR(
      region.Validate([&field](std::string_view f) { return field("region." + std::string(f)); }));
  CIRCUMPLEX_RETURN_IF_ERROR(curve.Validate(name));
  return Status::Ok();
}

const char* TempoHoldText(TempoHold hold) {
  switch (hold) {
    case TempoHold::kFree: return "";
    case TempoHold::kByRegion: return "a partial edit keeps the input's timing";
  }
  return "";
}

const char* StylizeStageName(StylizeStage stage) {
  switch (stage) {
    case StylizeStage::kAnalysis: return "analysis";
    case StylizeStage::kRules: return "rules";
    case StylizeStage::kIk: return "ik";
    case StylizeStage::kInterpolation: return "interpolation";
    case StylizeStage::kValidation: return "validation";
  }
  return "?";
}

namespace {

// The analysis of a pass's input: its features' prediction and what the
// later stages read of the features. The window matrix (one row of 121
// values per 30 Hz frame, about the decoded clip's size) is made and read a
// span at a time (ExtractClipFeatureSpans), and the windows' clusters are
// released once these are taken from them: an edit holds up to three
// analyses at once (its input's, the pass's input's, the validation's).
struct Analysis {
  ClipFeatures features;  // without windows.values, poses or clusters
  // Without its windows where the caller needs no timeline (they are a
  // vector of 32 bytes a window): a pass reads their clusters only.
  ClipPrediction prediction;
  std::vector<int> window_clusters;  // each window's pose cluster
  Eigen::VectorXd feature_mean;      // the windows' mean features, normalised
  MotionCues cues;                   // their motion cues (MotionCuesOfMean)
  // The mean normalised features of the windows in each pose cluster (by
  // their predicted cluster; zero for a cluster without windows): the
  // `mean_row` of ExemplarShift. Empty unless the model's predictor is the
  // exemplars', the only one guidance runs with.
  std::vector<Eigen::VectorXd> cluster_means;
  // The keyframes a pass on this clip edits (ChooseKeyframes at the
  // analysed frames and keyframe_stride) and, column k, the raw features of
  // keyframe k's window: all ChooseTargets reads of the matrix.
  int keyframe_stride = 0;  // 0: none kept
  std::vector<Keyframe> keyframes;
  Eigen::MatrixXd keyframe_features;
  // The caller's input only: the model's inputs for this clip, to tell what
  // each achieved feature change pushes it towards (FeatureChange::push).
  std::optional<FeatureProbe> probe;
};

enum class WithProbe : bool { kNo = false, kYes = true };

Result<Analysis> Analyse(const Model& model, const Clip& clip,
                         const ClipExtractionOptions& extraction, int keyframe_stride,
                         WithProbe with_probe = WithProbe::kNo) {
  Analysis a;
  // Besides the prediction, the analysis keeps the keyframes' rows only,
  // taken span by span, so the whole clip's matrix is never held: only a
  // probe of a model other than the cue ridge reads every row.
  const auto keep_keyframes = [&](const ClipFeatures& f, int first, const Eigen::MatrixXd& rows) {
    if (first == 0 && keyframe_stride > 0) {
      const int frames = f.analysed_frames;
      a.keyframe_stride = keyframe_stride;
      a.keyframes = ChooseKeyframes(frames, keyframe_stride, f.windows.num_windows(),
                                    std::min(kWindowFrames, frames));
      a.keyframe_features.resize(kNumDerivedFeatures,
                                 static_cast<Eigen::Index>(a.keyframes.size()));
    }
    for (size_t k = 0; k < a.keyframes.size(); ++k) {
      const int w = a.keyframes[k].window;
      if (w >= first && w < first + rows.rows()) {
        a.keyframe_features.col(static_cast<Eigen::Index>(k)) = rows.row(w - first).transpose();
      }
    }
    return Status::Ok();
  };
  const bool keep_rows =
      with_probe == WithProbe::kYes && model.options.predictor != Predictor::kCueRidge;
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      PredictedFeatures predicted,
      ExtractAndPredict(model, clip, extraction, keep_rows, keep_keyframes));
  a.features = std::move(predicted.features);
  a.prediction = std::move(predicted.prediction);
  a.feature_mean = model.normalization.ApplyRow(predicted.clip_mean);
  a.cues = MotionCuesOfMean(predicted.clip_mean);
  // Only exemplar-guided passes read the cluster means, and only the
  // exemplar predictor has exemplars to guide them (Stylize).
  if (model.options.predictor == Predictor::kExemplars) {
    a.cluster_means = std::move(predicted.cluster_sums);
    for (size_t c = 0; c < a.cluster_means.size(); ++c) {
      if (predicted.cluster_counts[c] > 0) a.cluster_means[c] /= predicted.cluster_counts[c];
    }
  }
  if (with_probe == WithProbe::kYes) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(FeatureProbe probe,
                                FeatureProbe::Create(model, a.features, predicted.clip_mean));
    a.probe.emplace(std::move(probe));
  }
  a.features.windows.values = Eigen::MatrixXd();
  a.window_clusters = std::move(a.features.window_clusters);
  a.features.window_clusters = std::vector<int>();
  a.features.assigned_by = nullptr;
  return a;
}

// Reports progress of one pass of `passes` as a share of the whole call.
struct PassProgress {
  const StylizeControl& control;
  int pass = 0, passes = 1;
  void operator()(StylizeStage stage, double fraction) const {
    Progress(control, stage, (pass + fraction) / passes);
  }
};

// Where a pass's relative edit starts in the disk: the analysed point,
// pulled towards the neutral centre as far as the analysis is unsure of it
// (ClipPrediction::confidence). A relative edit from a wrong point goes the
// wrong way (ALGORITHM.md 9: a clip misread as sad gets faster when asked
// for tired); the centre is the safe reading of a clip unlike the training
// data. A bundle without a confidence score edits from the point itself.
AffectPoint EditOrigin(const ClipPrediction& prediction) {
  if (!std::isfinite(prediction.novelty)) return prediction.point;
  return AffectPoint{prediction.confidence * prediction.point.valence,
                     prediction.confidence * prediction.point.arousal};
}

// How a pass chooses its desired features beyond the RCMF shift.
struct PassSteering {
  bool exemplar_guided = false;  // aim at exemplars (ExemplarShift)
  bool cue_guard = false;        // StylizeOptions::cue_guard
  CueRequest request;            // which way the edit moves each axis
};

// The direction of every kinematic column of the shift (speeds,
// accelerations, jerk, deceleration peaks, distance, area: what tempo and
// vigour change) follows the requested arousal; its size stays the RCMF's.
// The RCMF is a mean over the training motions and emotions and need not
// agree with the cue: tired walks faster than sad in the training data
// (ALGORITHM.md 9), so RCMF(tired) - RCMF(sad) asks for speed.
void AlignKinematicShift(const CueRequest& request, Eigen::VectorXd* shift) {
  if (request.arousal == 0) return;
  for (int c = 0; c < kNumDerivedFeatures; ++c) {
    if (IsKinematicFeature(c)) (*shift)[c] = request.arousal * std::fabs((*shift)[c]);
  }
}

// One pass's state: what it works on (the caller's, not owned) and what
// each stage leaves for the later ones, in stage order.
struct PassContext {
  PassContext(const Model& model, const RcmFunctions& rcm, const Clip& clip, const Analysis& input,
              const StylizeOptions& options, const ClipExtractionOptions& extraction,
              const StylizeControl& control, const PassProgress& progress,
              const PassSteering& steering)
      : model(model),
        rcm(rcm),
        clip(clip),
        input(input),
        options(options),
        extraction(extraction),
        control(control),
        progress(progress),
        steering(steering) {}
  PassContext(const PassContext&) = delete;
  PassContext& operator=(const PassContext&) = delete;

  const Model& model;
  const RcmFunctions& rcm;
  const Clip& clip;       // the pass's input, at its own rate
  const Analysis& input;  // its analysis
  const StylizeOptions& options;
  const ClipExtractionOptions& extraction;
  const StylizeControl& control;
  const PassProgress& progress;
  const PassSteering steering;

  // PrepareClip30: the clip the features saw (30 Hz).
  std::optional<Clip> resampled;  // when `clip` is not at 30 Hz already
  const Clip* clip30 = nullptr;   // `clip` or *resampled
  // ChooseTargets: the keyframes, the point each aims at, and what makes
  // each one's rule problem (MakeRuleKeyframe): the shift of every pose
  // cluster's features when all keyframes share one target (none with a
  // curve), and the frames of a keyframe's window.
  std::vector<Keyframe> keyframes;
  std::vector<AffectPoint> keyframe_targets;
  std::vector<std::optional<Eigen::VectorXd>> cluster_shifts;
  int window_frames = 0;
  // PrepareRuleTracks: the body track the rules read (whole, or a span of
  // keyframes at a time) and the rule body.
  std::optional<RuleTracks> tracks;
  // SolveRules: g1..g3 per keyframe.
  std::vector<KeyframeCoefficients> coefficients;
  // MeasureGoalMoves: how far the rules move each edited keyframe's goal
  // parts (kGoalParts, body frame), all the IK reads of the track.
  std::vector<std::array<Eigen::Vector3d, 4>> goal_moves;
  // SolveKeyframeIk: the rig (LockFeet uses it too) and each keyframe's change.
  std::optional<IkRig> rig;
  CompactKeyframeDeltas deltas;
};

// The clip the features saw (30 Hz); the rules and the IK work on it.
// ExtractClipFeatures analyses a clip already at about 30 Hz in place
// (same frame count) and resamples any other; do the same. Its track is
// made once the keyframes are chosen (PrepareRuleTracks).
Status PrepareClip30(PassContext* p) {
  const ClipFeatures& features = p->input.features;
  p->clip30 = &p->clip;
  if (features.analysed_frames != p->clip.num_frames() ||
      std::abs(p->clip.frame_rate_hz() - kAnalysisRateHz) > 0.01 * kAnalysisRateHz) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(p->resampled, ResampleClip(p->clip, kAnalysisRateHz));
    p->clip30 = &*p->resampled;
  }
  if (p->clip30->num_frames() != features.analysed_frames) {
    return InternalError("stylize: the 30 Hz clip has " + std::to_string(p->clip30->num_frames()) +
                         " frames, the analysis " + std::to_string(features.analysed_frames));
  }
  return Status::Ok();
}

// The track the rules read of the keyframes' windows, and the rule body.
Status PrepareRuleTracks(PassContext* p) {
  std::vector<int> window_begins(p->keyframes.size());
  for (size_t k = 0; k < p->keyframes.size(); ++k) window_begins[k] = p->keyframes[k].window;
  const ClipFeatures& features = p->input.features;
  CIRCUMPLEX_ASSIGN_OR_RETURN(p->tracks,
                              RuleTracks::Create(*p->clip30, features.map, features.body,
                                                 std::move(window_begins), p->window_frames));
  return Status::Ok();
}

// The shift of the desired features of a keyframe in `cluster` that aims
// at `target`: the cluster's RCMF shift (scaled by the strength);
// exemplar-guided, the cluster's selected columns aim at an exemplar
// instead.
Eigen::VectorXd KeyframeShift(const PassContext& p, int cluster, const AffectPoint& target) {
  Eigen::VectorXd shift = p.rcm.Shift(cluster, EditOrigin(p.input.prediction), target);
  if (p.steering.exemplar_guided) {
    const ClusterModel& cm = p.model.ModelForCluster(cluster);
    const std::optional<Eigen::VectorXd> guided =
        ExemplarShift(cm, p.model.options.predictor, p.input.cluster_means[cluster], target);
    if (guided) {
      for (int column : cm.selection.selected) shift[column] = (*guided)[column];
    }
  }
  if (p.steering.cue_guard) AlignKinematicShift(p.steering.request, &shift);
  return p.options.strength * shift;
}

// The keyframes, the point each aims at (the target, or the curve at the
// keyframe's time) and, without a curve, each pose cluster's shift.
Status ChooseTargets(PassContext* p) {
  const Model& model = p->model;
  const ClipFeatures& features = p->input.features;
  const int frames = p->clip30->num_frames();
  p->window_frames = std::min(kWindowFrames, frames);
  p->keyframes = ChooseKeyframes(frames, p->options.keyframe_stride, features.windows.num_windows(),
                                 p->window_frames);
  // The analysis kept the features of these keyframes' windows only.
  const bool kept = p->input.keyframe_stride == p->options.keyframe_stride &&
                    p->input.keyframes.size() == p->keyframes.size() &&
                    std::equal(p->keyframes.begin(), p->keyframes.end(), p->input.keyframes.begin(),
                               [](const Keyframe& a, const Keyframe& b) {
                                 return a.frame == b.frame && a.window == b.window;
                               });
  if (!kept) return InternalError("stylize: the analysis kept other keyframes' features");
  if (p->steering.exemplar_guided &&
      p->input.cluster_means.size() != static_cast<size_t>(model.clusters.num_clusters())) {
    return InternalError("stylize: exemplar guidance without the clusters' mean features");
  }
  const EmotionCurve& curve = p->options.curve;
  p->keyframe_targets.resize(p->keyframes.size());
  if (curve.empty()) p->cluster_shifts.resize(model.clusters.num_clusters());
  for (size_t k = 0; k < p->keyframes.size(); ++k) {
    // With a curve every keyframe has its own target, so no shift is shared.
    p->keyframe_targets[k] = curve.empty()
                                 ? p->options.target
                                 : curve.At(p->keyframes[k].frame * p->clip30->frame_time_s());
    const int cluster = p->input.window_clusters[p->keyframes[k].window];
    if (curve.empty() && !p->cluster_shifts[cluster]) {
      p->cluster_shifts[cluster] = KeyframeShift(*p, cluster, p->options.target);
    }
  }
  return Status::Ok();
}

// Keyframe k's rule problem: its window, and the desired features its
// shift gives the features the analysis kept of that window. Made again
// whenever a stage needs it (the rules, the tempo, the report), to the
// bit, so the pass never holds every keyframe's.
void MakeRuleKeyframe(const PassContext& p, int k, RuleKeyframe* t) {
  const int w = p.keyframes[k].window;
  const int cluster = p.input.window_clusters[w];
  std::optional<Eigen::VectorXd> own;
  if (p.cluster_shifts.empty()) own = KeyframeShift(p, cluster, p.keyframe_targets[k]);
  const Eigen::VectorXd& shift = own ? *own : *p.cluster_shifts[cluster];
  t->frame = p.keyframes[k].frame;
  t->window_begin = w;  // window stride 1: window w starts at frame w
  t->window_end = w + p.window_frames;
  DesiredFeatures(p.model.normalization,
                  p.input.keyframe_features.col(static_cast<Eigen::Index>(k)), shift, &t->current,
                  &t->desired);
  t->selected = &p.model.ModelForCluster(cluster).selection.selected;
}

// The Ceres statistics and the keyframes' mean coefficients (the eight
// hand ones averaged per keyframe) into the diagnostics.
void RecordRuleDiagnostics(const RuleStats& stats,
                           const std::vector<KeyframeCoefficients>& coefficients,
                           StylizeDiagnostics* diag) {
  diag->rule_solves = stats.solves;
  diag->rule_iterations = stats.iterations;
  diag->rule_initial_cost = stats.initial_cost;
  diag->rule_final_cost = stats.final_cost;
  double sum_pelvis = 0.0, sum_torso = 0.0, sum_hands = 0.0;
  for (const KeyframeCoefficients& c : coefficients) {
    sum_pelvis += c.pelvis;
    sum_torso += c.torso;
    for (double h : c.hands) sum_hands += h / kNumHandCoefficients;
    diag->edited_keyframes += c.IsIdentity() ? 0 : 1;
  }
  diag->mean_pelvis = sum_pelvis / coefficients.size();
  diag->mean_torso = sum_torso / coefficients.size();
  diag->mean_hands = sum_hands / coefficients.size();
  const auto spread = [&coefficients](auto value) {
    CoefficientSpread s{std::numeric_limits<double>::infinity(), 0.0,
                        -std::numeric_limits<double>::infinity()};
    int n = 0;
    for (const KeyframeCoefficients& c : coefficients) {
      value(c, [&](double v) {
        s.min = std::min(s.min, v);
        s.max = std::max(s.max, v);
        s.mean += v;
        ++n;
      });
    }
    if (n == 0) return CoefficientSpread{};
    s.mean = std::clamp(s.mean / n, s.min, s.max);  // no rounding past the ends
    return s;
  };
  diag->pelvis = spread([](const KeyframeCoefficients& c, auto add) { add(c.pelvis); });
  diag->torso = spread([](const KeyframeCoefficients& c, auto add) { add(c.torso); });
  diag->left_hand = spread([](const KeyframeCoefficients& c, auto add) {
    for (int i = 0; i < 4; ++i) add(c.hands[i]);
  });
  diag->right_hand = spread([](const KeyframeCoefficients& c, auto add) {
    for (int i = 4; i < 8; ++i) add(c.hands[i]);
  });
}

// The keyframes' selected features ranked by their mean desired change
// (Stylize fills in what the returned output achieved, and its push).
std::vector<FeatureChange> ExplainFeatures(const PassContext& p) {
  const int n = kNumDerivedFeatures;
  Eigen::VectorXd desired = Eigen::VectorXd::Zero(n);
  Eigen::VectorXi count = Eigen::VectorXi::Zero(n);
  RuleKeyframe t;
  for (size_t k = 0; k < p.keyframes.size(); ++k) {
    MakeRuleKeyframe(p, static_cast<int>(k), &t);
    for (const int c : *t.selected) {
      desired[c] += t.desired[c] - t.current[c];
      ++count[c];
    }
  }
  std::vector<FeatureChange> changes;
  for (int c = 0; c < n; ++c) {
    if (count[c] == 0) continue;
    FeatureChange change;
    change.feature = c;
    change.desired = desired[c] / count[c];
    changes.push_back(change);
  }
  std::stable_sort(changes.begin(), changes.end(),
                   [](const FeatureChange& a, const FeatureChange& b) {
                     return std::abs(a.desired) > std::abs(b.desired);
                   });
  if (changes.size() > static_cast<size_t>(kMaxFeatureChanges)) changes.resize(kMaxFeatureChanges);
  return changes;
}

// The features the analysis model reads for the input, with what their
// achieved change pushes it towards, by the push's length (largest first,
// ties to the lower column): the edit as the model that judges it saw it.
// `aimed` lends its desired changes where the rules aimed at one of them.
Result<std::vector<FeatureChange>> ExplainReadFeatures(const FeatureProbe& probe,
                                                       const Eigen::VectorXd& input_mean,
                                                       const Eigen::VectorXd& output_mean,
                                                       const std::vector<FeatureChange>& aimed) {
  std::vector<FeatureChange> changes;
  changes.reserve(probe.read_features().size());
  for (const int f : probe.read_features()) {
    FeatureChange c;
    c.feature = f;
    for (const FeatureChange& a : aimed) {
      if (a.feature == f) c.desired = a.desired;
    }
    c.achieved = output_mean[f] - input_mean[f];
    CIRCUMPLEX_ASSIGN_OR_RETURN(c.push, probe.Push(f, c.achieved));
    c.push_word = DescribePush(c.push);
    changes.push_back(std::move(c));
  }
  const auto length = [](const AffectPoint& p) { return std::hypot(p.valence, p.arousal); };
  std::stable_sort(changes.begin(), changes.end(),
                   [&length](const FeatureChange& a, const FeatureChange& b) {
                     return length(a.push) > length(b.push);
                   });
  if (changes.size() > static_cast<size_t>(kMaxFeatureChanges)) changes.resize(kMaxFeatureChanges);
  return changes;
}

// Rules g1 -> g2 -> g3 per keyframe (warm-started from the previous
// keyframe when both lie in the same cluster), smoothed over keyframes,
// then g4 (the tempo, into diag->tempo) over all of them.
Status SolveRules(PassContext* p, StylizeDiagnostics* diag) {
  const StylizeOptions& options = p->options;
  RuleSolveOptions rule_options;
  rule_options.bounds = {options.pelvis_range, options.torso_range, options.hand_range,
                         options.tempo_range};
  rule_options.max_iterations = options.max_solver_iterations;
  rule_options.tempo = options.edit_tempo;
  rule_options.stop = p->control.stop;
  RuleStats stats;
  std::vector<KeyframeCoefficients>& coefficients = p->coefficients;
  coefficients.reserve(p->keyframes.size());
  const RuleKeyframeSource targets = [p](int k, RuleKeyframe* out) {
    MakeRuleKeyframe(*p, k, out);
  };
  RuleKeyframe target;
  for (size_t k = 0; k < p->keyframes.size(); ++k) {
    CIRCUMPLEX_RETURN_IF_ERROR(p->control.stop.Check("stylize"));
    p->progress(StylizeStage::kRules,
                kStageStart[1] + (kStageStart[2] - kStageStart[1]) * k / p->keyframes.size());
    const bool same_cluster = k > 0 && p->input.window_clusters[p->keyframes[k].window] ==
                                           p->input.window_clusters[p->keyframes[k - 1].window];
    targets(static_cast<int>(k), &target);
    CIRCUMPLEX_ASSIGN_OR_RETURN(const BodyTrack* track,
                                p->tracks->ForKeyframe(static_cast<int>(k)));
    CIRCUMPLEX_ASSIGN_OR_RETURN(
        KeyframeCoefficients c,
        SolveSpatialRules(*track, p->tracks->rule_body(), p->model.normalization, target,
                          rule_options, same_cluster ? &coefficients.back() : nullptr, &stats));
    coefficients.push_back(c);
  }
  SmoothCoefficients(options.coefficient_smoothing_keyframes,
                     Span<KeyframeCoefficients>(coefficients));
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      diag->tempo, SolveTempoRule(p->tracks->Source(), p->tracks->rule_body(),
                                  Span<const KeyframeCoefficients>(coefficients), targets,
                                  p->model.normalization, rule_options, &stats));
  RecordRuleDiagnostics(stats, coefficients, diag);
  return Status::Ok();
}

// The body parts the rules move and the IK effectors placing them.
constexpr BodyPart kGoalParts[4] = {BodyPart::kPelvis, BodyPart::kHead, BodyPart::kLeftHand,
                                    BodyPart::kRightHand};
constexpr IkEffector kGoalEffectors[4] = {IkEffector::kPelvis, IkEffector::kHead,
                                          IkEffector::kLeftHand, IkEffector::kRightHand};

// The move of each goal part the rules' edited frame makes at every edited
// keyframe (unedited ones get none): the track goes once these are taken,
// before the IK.
Status MeasureGoalMoves(PassContext* p) {
  p->goal_moves.assign(p->keyframes.size(), {});
  for (size_t k = 0; k < p->keyframes.size(); ++k) {
    if (p->coefficients[k].IsIdentity()) continue;
    const int frame = p->keyframes[k].frame;
    CIRCUMPLEX_ASSIGN_OR_RETURN(const BodyTrack* track,
                                p->tracks->ForKeyframe(static_cast<int>(k)));
    const std::array<Eigen::Vector3d, kNumBodyParts> edited =
        EditFrame(*track, p->tracks->rule_body(), frame, p->coefficients[k]);
    for (int g = 0; g < 4; ++g) {
      p->goal_moves[k][g] =
          edited[static_cast<int>(kGoalParts[g])] - track->at(frame, kGoalParts[g]);
    }
  }
  return Status::Ok();
}

// The IK goals of edited keyframe k: the pelvis, head and hands moved as
// the rules' edited frame moves them (MeasureGoalMoves, carried into the
// world frame). Fills *world with the input's pose on that frame.
IkTargets KeyframeGoals(const PassContext& p, int k, std::vector<Eigen::Vector3d>* world) {
  const ClipFeatures& features = p.input.features;
  ComputeFramePose(*p.clip30, p.keyframes[k].frame, Span<Eigen::Vector3d>(*world), {});
  IkTargets goals;
  for (int g = 0; g < 4; ++g) {
    const int joint = features.map[kGoalParts[g]];
    goals[kGoalEffectors[g]] =
        (*world)[joint] + BodyToWorldDelta(features.body, p.goal_moves[k][g]);
  }
  // Both feet stay where they were: a planted one must not slide, a
  // swinging one keeps its path (lowering the pelvis bends the knees
  // rather than pushing a foot through the floor).
  if (p.options.pin_feet) PinFeet(*p.rig, Span<const Eigen::Vector3d>(*world), true, true, &goals);
  return goals;
}

// Full-body IK on the edited keyframes (warm-started from the previous
// keyframe when it was edited too): one change per keyframe (compactly), the
// identity where the coefficients are.
Status SolveKeyframeIk(PassContext* p, StylizeDiagnostics* diag) {
  const Clip& clip30 = *p->clip30;
  CIRCUMPLEX_ASSIGN_OR_RETURN(p->rig, IkRig::Create(clip30.skeleton(), p->input.features.map));
  const JointLimits limits = DefaultJointLimits(clip30.skeleton(), p->input.features.map);
  IkOptions ik_options;
  ik_options.stop = p->control.stop;
  const int slots = clip30.skeleton().num_translated_joints();
  std::vector<Eigen::Vector3d> world(clip30.num_joints());
  std::vector<Eigen::Vector3d> edited_translations(slots);
  p->deltas.Reserve(static_cast<int>(p->keyframes.size()), clip30.num_joints(), slots);
  std::optional<IkSolution> previous;
  for (size_t k = 0; k < p->keyframes.size(); ++k) {
    const int frame = p->keyframes[k].frame;
    const double time_s = frame * clip30.frame_time_s();
    if (p->coefficients[k].IsIdentity()) {
      CIRCUMPLEX_RETURN_IF_ERROR(
          p->deltas.Append(KeyframeDelta::Identity(clip30.skeleton(), time_s)));
      previous.reset();
      continue;
    }
    CIRCUMPLEX_RETURN_IF_ERROR(p->control.stop.Check("stylize"));
    p->progress(StylizeStage::kIk,
                kStageStart[2] + (kStageStart[3] - kStageStart[2]) * k / p->keyframes.size());
    const IkTargets goals = KeyframeGoals(*p, static_cast<int>(k), &world);
    CIRCUMPLEX_ASSIGN_OR_RETURN(IkSolution solution,
                                SolveFrameIk(*p->rig, clip30, frame, goals, limits, ik_options,
                                             previous ? &*previous : nullptr));
    diag->ik_max_target_error_units =
        std::max(diag->ik_max_target_error_units, solution.report.max_target_error_units);
    diag->ik_max_pin_error_units =
        std::max(diag->ik_max_pin_error_units, solution.report.max_pin_error_units);
    const Eigen::Vector3d* in_translations =
        clip30.translations().data() + static_cast<size_t>(frame) * slots;
    std::copy_n(in_translations, slots, edited_translations.begin());
    if (solution.translation_joint >= 0) {
      edited_translations[clip30.skeleton().translation_slot(solution.translation_joint)] =
          solution.local_translation;
    }
    CIRCUMPLEX_RETURN_IF_ERROR(p->deltas.Append(
        DeltaFromPoses(clip30, frame, Span<const Eigen::Quaterniond>(solution.local_rotations),
                       Span<const Eigen::Vector3d>(edited_translations), time_s)));
    previous = std::move(solution);
  }
  return Status::Ok();
}

// World positions of a clip's foot joints (ankles and mapped toes) only:
// the foot-contact functions read no other joint, and all joints' positions
// over the whole clip are half the decoded clip again, twice over where two
// clips are compared. Each frame's FK is ComputeFramePose's, so the values
// are those of WorldPositions.
struct FootWorld {
  std::vector<Eigen::Vector3d> positions;  // frames x joints, frame-major
  int joints = 0;
  HumanoidMap map;  // the feet renumbered into positions' columns, else -1

  Span<const Eigen::Vector3d> span() const { return Span<const Eigen::Vector3d>(positions); }
};

// The feet's world positions over `frames` frames of `skeleton`, each
// frame's whole pose from pose_at(f, positions, rotations).
template <typename PoseAt>
FootWorld FootWorldOf(const Skeleton& skeleton, int frames, const HumanoidMap& map,
                      PoseAt pose_at) {
  FootWorld out;
  out.map.joint.fill(-1);
  std::vector<int> columns;  // clip joint of each column
  for (BodyPart part :
       {BodyPart::kLeftFoot, BodyPart::kLeftToe, BodyPart::kRightFoot, BodyPart::kRightToe}) {
    const int joint = map[part];
    if (joint < 0) continue;
    const auto it = std::find(columns.begin(), columns.end(), joint);
    out.map.joint[static_cast<int>(part)] = static_cast<int>(it - columns.begin());
    if (it == columns.end()) columns.push_back(joint);
  }
  out.joints = static_cast<int>(columns.size());
  out.positions.resize(static_cast<size_t>(frames) * columns.size());
  std::vector<Eigen::Vector3d> position(skeleton.num_joints());
  std::vector<Eigen::Quaterniond> rotation(skeleton.num_joints());
  for (int f = 0; f < frames; ++f) {
    pose_at(f, Span<Eigen::Vector3d>(position), Span<Eigen::Quaterniond>(rotation));
    for (size_t c = 0; c < columns.size(); ++c) {
      out.positions[static_cast<size_t>(f) * columns.size() + c] = position[columns[c]];
    }
  }
  return out;
}

FootWorld FootWorldPositions(const Clip& clip, const HumanoidMap& map) {
  return FootWorldOf(clip.skeleton(), clip.num_frames(), map,
                     [&clip](int f, Span<Eigen::Vector3d> p, Span<Eigen::Quaterniond> r) {
                       ComputeFramePose(clip, f, p, r);
                     });
}

// The same of a warped reference, frame by frame (the arithmetic of
// FootWorldPositions on the warped clip).
FootWorld FootWorldPositions(WarpedReference& reference, const HumanoidMap& map) {
  return FootWorldOf(reference.skeleton(), reference.num_frames(), map,
                     [&reference](int f, Span<Eigen::Vector3d> p, Span<Eigen::Quaterniond> r) {
                       const Eigen::Quaterniond* rotations = reference.rotations(f);
                       const Eigen::Vector3d* translations = reference.translations(f);
                       ComputePose(reference.skeleton(), rotations, translations, p, r);
                     });
}

// What FeetToHold reads of the pass's input, taken before an edit in
// place overwrites it: the contacts the input shows, and how low its feet
// may go in the output (FootFloorBounds), a third of its foot positions.
struct InputFeet {
  FootContacts contacts;
  std::vector<double> floor_bounds;
};

// The input's feet for a pass that plays the edit at `tempo`. Contacts as
// the input shows them and as it plays at the new tempo: slowed down, a
// foot that barely moved counts as planted in the output's time (speeds
// scale by c4), so it is held there too. A held foot follows the input's
// own path, so holding more frames never adds sliding.
Result<InputFeet> MeasureInputFeet(const PassContext& p, double tempo) {
  const Clip& clip = p.clip;
  const ClipFeatures& features = p.input.features;
  const FootWorld world = FootWorldPositions(clip, features.map);
  InputFeet out;
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      out.contacts, DetectFootContacts(world.span(), world.joints, world.map, features.body,
                                       clip.frame_time_s()));
  if (tempo != 1.0) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(const FootContacts at_tempo,
                                DetectFootContacts(world.span(), world.joints, world.map,
                                                   features.body, clip.frame_time_s() / tempo));
    for (int f = 0; f < out.contacts.num_frames(); ++f) {
      out.contacts.left[f] |= at_tempo.left[f];
      out.contacts.right[f] |= at_tempo.right[f];
    }
  }
  out.floor_bounds = FootFloorBounds(world.span(), features.body);
  return out;
}

// The input frames on which LockFeet holds each foot of `edited` (the
// interpolated output, at the input's tempo): the input's contacts, and
// where the edit takes a foot into the floor.
FootContacts FeetToHold(const PassContext& p, InputFeet input, const Clip& edited) {
  const ClipFeatures& features = p.input.features;
  FootContacts contacts = std::move(input.contacts);
  const FootWorld edited_world = FootWorldPositions(edited, features.map);
  MarkFootFloorViolations(Span<const double>(input.floor_bounds), edited_world.span(),
                          edited_world.joints, edited_world.map, features.body, &contacts);
  // One frame more on either side of each contact: a foot's speed on
  // the first and last contact frames is a central difference that
  // reaches the frames beside them, and short stances (a dash) are
  // mostly such frames.
  DilateContacts(&contacts.left);
  DilateContacts(&contacts.right);
  return contacts;
}

// What turns a pass's input into its output once the rules and the IK are
// solved: enough to remake the output, bit for bit, from the same input
// (RemakeOutput) instead of holding it (RunPasses).
struct PassRecipe {
  CompactKeyframeDeltas deltas;
  DeltaInterpolation interpolation = DeltaInterpolation::kSlerp;
  std::optional<FootContacts> contacts;  // the feet LockFeet held, when it ran
  std::optional<IkRig> rig;
  double tempo = 1.0;
  int edited_keyframes = 0;
};

// The frames `clip` has played at `tempo`: a copy of it made with room for
// them is warped in place (ApplyTimeWarpInPlace).
Result<int> FramesAtTempo(const Clip& clip, double tempo) {
  if (tempo == 1.0) return clip.num_frames();
  CIRCUMPLEX_ASSIGN_OR_RETURN(const TimeWarp warp, TimeWarp::Uniform(tempo));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const WarpTiming timing,
                              PlanTimeWarp(clip.duration_s(), clip.frame_time_s(), warp));
  return timing.frames;
}

// The output of `recipe` on `input`: InterpolateAndLockFeet's steps with the
// contacts it found, in one clip made with room for the warp.
Result<Clip> RemakeOutput(const Clip& input, const PassRecipe& recipe) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const int frames, FramesAtTempo(input, recipe.tempo));
  Clip out = input.CopyWithRoom(frames);
  if (recipe.edited_keyframes > 0) {
    CIRCUMPLEX_RETURN_IF_ERROR(
        ApplyKeyframeDeltasInPlace(recipe.deltas, recipe.interpolation, &out));
    if (recipe.contacts) {
      CIRCUMPLEX_RETURN_IF_ERROR(LockFeet(input, *recipe.contacts, *recipe.rig, &out));
    }
  }
  if (recipe.tempo != 1.0) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(const TimeWarp warp, TimeWarp::Uniform(recipe.tempo));
    CIRCUMPLEX_RETURN_IF_ERROR(ApplyTimeWarpInPlace(warp, &out));
  }
  return out;
}

// The pass's input as the start of its output: `consumable` itself (the
// pass's input, p.clip, which its caller no longer needs; it is left with
// no frames), else a copy with room for `room_frames`.
Status TakeInput(const PassContext& p, Clip* consumable, int room_frames, Clip* out) {
  if (consumable == nullptr) {
    *out = p.clip.CopyWithRoom(room_frames);
    return Status::Ok();
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      Clip no_frames, Clip::Create(consumable->skeleton(), consumable->frame_time_s(), 0, {}, {}));
  *out = std::move(*consumable);
  *consumable = std::move(no_frames);
  return Status::Ok();
}

// The keyframes' changes interpolated to every input frame, the feet
// locked, then the tempo applied: result->clip and its duration. With
// `recipe`, what made it goes there (the deltas and the rig move out of p).
// The output is made in one clip, warped in place: `consumable` (see
// TakeInput), changed once what the feet need of the input is measured, or
// a copy of the input with room for `room_frames` (at least the pass's
// output; a later pass may slow it further).
Status InterpolateAndLockFeet(PassContext& p, StylizeResult* result, PassRecipe* recipe,
                              Clip* consumable, int room_frames) {
  StylizeDiagnostics& diag = result->diagnostics;
  const DeltaInterpolation interpolation =
      p.options.cubic_interpolation ? DeltaInterpolation::kCubic : DeltaInterpolation::kSlerp;
  CIRCUMPLEX_ASSIGN_OR_RETURN(const int output_frames, FramesAtTempo(p.clip, diag.tempo));
  room_frames = std::max(room_frames, output_frames);
  std::optional<FootContacts> held;
  if (diag.edited_keyframes > 0) {
    std::optional<InputFeet> input_feet;
    // What LockFeet reads of an input that the edit will overwrite, on every
    // frame (which ones it holds is known only once the edit is made).
    std::optional<FootPins> pins;
    if (p.options.pin_feet) {
      CIRCUMPLEX_ASSIGN_OR_RETURN(input_feet, MeasureInputFeet(p, diag.tempo));
      if (consumable != nullptr) {
        CIRCUMPLEX_ASSIGN_OR_RETURN(pins, MeasureFootPins(p.clip, *p.rig));
      }
    }
    CIRCUMPLEX_RETURN_IF_ERROR(TakeInput(p, consumable, room_frames, &result->clip));
    CIRCUMPLEX_RETURN_IF_ERROR(ApplyKeyframeDeltasInPlace(p.deltas, interpolation, &result->clip));
    // Applied, the keyframes' changes go before the feet are held, unless
    // the recipe keeps them.
    if (recipe != nullptr) recipe->deltas = std::move(p.deltas);
    p.deltas = CompactKeyframeDeltas();
    if (p.options.pin_feet) {
      held = FeetToHold(p, std::move(*input_feet), result->clip);
      input_feet.reset();
      diag.planted_left_frames = held->CountLeft();
      diag.planted_right_frames = held->CountRight();
      CIRCUMPLEX_RETURN_IF_ERROR(pins ? LockFeet(*pins, *held, *p.rig, &result->clip)
                                      : LockFeet(p.clip, *held, *p.rig, &result->clip));
    }
    pins.reset();
  } else {
    // Unedited keyframes leave the input as it is, to be warped.
    CIRCUMPLEX_RETURN_IF_ERROR(TakeInput(p, consumable, room_frames, &result->clip));
  }
  // Unedited keyframes' changes (identities) go before the warp; an
  // unedited output is remade from the tempo alone (RemakeOutput).
  p.deltas = CompactKeyframeDeltas();
  if (diag.tempo != 1.0) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(const TimeWarp warp, TimeWarp::Uniform(diag.tempo));
    CIRCUMPLEX_RETURN_IF_ERROR(ApplyTimeWarpInPlace(warp, &result->clip));
  }
  result->output_duration_s = result->clip.duration_s();
  if (recipe != nullptr) {
    recipe->interpolation = interpolation;
    recipe->contacts = std::move(held);
    recipe->rig = std::move(p.rig);
    recipe->tempo = diag.tempo;
    recipe->edited_keyframes = diag.edited_keyframes;
  }
  return Status::Ok();
}

// Once the IK has solved the keyframes, any 30 Hz copy of the pass's input
// is not read again (the interpolation works on the input at its own
// rate): it goes before the output clip is made, as the track went before
// the IK.
void ReleaseRuleState(PassContext* p) {
  p->goal_moves = {};
  if (p->resampled) {
    p->clip30 = nullptr;
    p->resampled.reset();
  }
}

// Validation: the output analysed like any clip, into *output and
// result->achieved. The output's keyframe rows are kept for a next pass
// only.
Status ValidateOutput(const PassContext& p, StylizeResult* result, Analysis* output,
                      bool next_pass_possible) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(*output, Analyse(p.model, result->clip, p.extraction,
                                               next_pass_possible ? p.options.keyframe_stride : 0));
  result->achieved = output->prediction.point;
  result->achieved_timeline = std::move(output->prediction.windows);
  return Status::Ok();
}

// An analysis without its keyframe rows (two thirds of a feature vector per
// 30 Hz frame at the default stride): a pass that needs them refuses it
// (ChooseTargets).
void DropKeyframeRows(Analysis* analysis) {
  analysis->keyframe_stride = 0;
  analysis->keyframes = std::vector<Keyframe>();
  analysis->keyframe_features = Eigen::MatrixXd();
}

// What a pass may take from, and must leave for, the loop around it
// (RunPasses), so that no more than it needs is alive at once. All optional.
struct PassHandover {
  PassRecipe* recipe = nullptr;      // receives what made the output (RemakeOutput)
  std::function<void()> input_done;  // called once the pass's input is not read again
  // The pass's input itself, which the loop no longer needs: edited in
  // place (InterpolateAndLockFeet).
  Clip* consumable_input = nullptr;
  // The pass's `input` again, writable, when nothing after the pass reads
  // its keyframe rows: they go once the rules have read them.
  Analysis* owned_input = nullptr;
  // False on the loop's last pass: no later pass reads the output's
  // keyframe rows, so its analysis keeps none.
  bool next_pass_possible = true;
  // Frames the clips the pass makes have room for (Clip::CopyWithRoom), so
  // that this pass and later ones slow them in place.
  int room_frames = 0;
  // Called with the output before it is validated; true discards the pass
  // there (it returns unvalidated, *output untouched): a check that needs
  // only the clip then spares the validation, and what it frees is not
  // alive during it.
  std::function<Result<bool>(const StylizeResult&)> discard_before_validation;
};

// One pass of the pipeline (the paper's synthesis) on `clip`, whose
// analysis is `input`: targets, rules, IK, interpolation and feet,
// validation, each stage timed. Fills the result except `input` (the
// caller's) and leaves the output's analysis in *output.
Result<StylizeResult> StylizePass(const Model& model, const RcmFunctions& rcm, const Clip& clip,
                                  const Analysis& input, const StylizeOptions& options,
                                  const ClipExtractionOptions& extraction,
                                  const StylizeControl& control, const PassProgress& progress,
                                  const PassSteering& steering, Analysis* output,
                                  const PassHandover& handover = {}) {
  const Clock::time_point start = Clock::now();
  CIRCUMPLEX_RETURN_IF_ERROR(control.stop.Check("stylize"));
  PassContext p(model, rcm, clip, input, options, extraction, control, progress, steering);

  //--- Targets: keyframes and their desired features (timed as analysis).
  CIRCUMPLEX_RETURN_IF_ERROR(PrepareClip30(&p));
  CIRCUMPLEX_RETURN_IF_ERROR(ChooseTargets(&p));
  CIRCUMPLEX_RETURN_IF_ERROR(PrepareRuleTracks(&p));
  // The output clip is made by InterpolateAndLockFeet; until then an empty
  // one (no frames) holds its place, so the input is not copied needlessly.
  CIRCUMPLEX_ASSIGN_OR_RETURN(Clip no_frames,
                              Clip::Create(clip.skeleton(), clip.frame_time_s(), 0, {}, {}));
  StylizeResult result{std::move(no_frames), input.prediction.point, options.target,
                       AffectPoint{},        clip.duration_s(),      0.0,
                       StylizeTimings{},     StylizeDiagnostics{},   {}};
  result.diagnostics.keyframes = static_cast<int>(p.keyframes.size());
  result.diagnostics.keyframe_targets = p.keyframe_targets;
  const Clock::time_point analysed = Clock::now();
  result.timings.analysis_s = Seconds(start, analysed);

  //--- Rules g1 -> g2 -> g3 per keyframe, then g4 over all of them.
  CIRCUMPLEX_RETURN_IF_ERROR(SolveRules(&p, &result.diagnostics));
  // The report keeps what the rules aimed at; nothing reads the keyframe
  // rows they were made from again.
  result.diagnostics.feature_changes = ExplainFeatures(p);
  if (handover.owned_input != nullptr) {
    DropKeyframeRows(handover.owned_input);
  }
  const Clock::time_point ruled = Clock::now();
  result.timings.rules_s = Seconds(analysed, ruled);

  //--- Full-body IK on the edited keyframes.
  progress(StylizeStage::kIk, kStageStart[2]);
  CIRCUMPLEX_RETURN_IF_ERROR(MeasureGoalMoves(&p));
  p.tracks.reset();
  CIRCUMPLEX_RETURN_IF_ERROR(SolveKeyframeIk(&p, &result.diagnostics));
  ReleaseRuleState(&p);
  const Clock::time_point iked = Clock::now();
  result.timings.ik_s = Seconds(ruled, iked);

  //--- Interpolation to every input frame, feet locked, tempo.
  CIRCUMPLEX_RETURN_IF_ERROR(control.stop.Check("stylize"));
  progress(StylizeStage::kInterpolation, kStageStart[3]);
  CIRCUMPLEX_RETURN_IF_ERROR(InterpolateAndLockFeet(
      p, &result, handover.recipe, handover.consumable_input, handover.room_frames));
  // The input is not read again: a caller that can remake it frees it
  // before validation, the pass's largest transient.
  if (handover.input_done) handover.input_done();
  const Clock::time_point interpolated = Clock::now();
  result.timings.interpolation_s = Seconds(iked, interpolated);
  if (handover.discard_before_validation) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(const bool discard, handover.discard_before_validation(result));
    if (discard) {
      result.timings.total_s = Seconds(start, Clock::now());
      return result;
    }
  }

  //--- Validation: the output analysed like any clip.
  CIRCUMPLEX_RETURN_IF_ERROR(control.stop.Check("stylize"));
  progress(StylizeStage::kValidation, kStageStart[4]);
  CIRCUMPLEX_RETURN_IF_ERROR(ValidateOutput(p, &result, output, handover.next_pass_possible));
  result.output_feature_mean = output->feature_mean;
  const Clock::time_point end = Clock::now();
  result.timings.validation_s = Seconds(interpolated, end);
  result.timings.total_s = Seconds(start, end);
  progress(StylizeStage::kValidation, kStageStart[5]);
  return result;
}

// Less gain than this (distance in the disk) over a pass's input is a
// stall.
constexpr double kMinPassGain = 0.01;

void Accumulate(const StylizeTimings& t, StylizeTimings* sum) {
  sum->analysis_s += t.analysis_s;
  sum->rules_s += t.rules_s;
  sum->ik_s += t.ik_s;
  sum->interpolation_s += t.interpolation_s;
  sum->validation_s += t.validation_s;
}

// True when `output` has a frame-to-frame joint rotation step above
// limit_rad at a frame and joint where `reference` (the input at the same
// tempo, same frame count) has none.
bool AddsRotationJump(WarpedReference& reference, const Clip& output, double limit_rad) {
  if (reference.num_frames() != output.num_frames()) return true;
  const int joints = output.num_joints();
  for (int f = 1; f < output.num_frames(); ++f) {
    for (int j = 0; j < joints; ++j) {
      const double step = QuaternionAngleRad(output.local_rotation(f - 1, j).conjugate() *
                                             output.local_rotation(f, j));
      if (step <= limit_rad) continue;
      const Eigen::Quaterniond* before = reference.rotations(f - 1);
      const Eigen::Quaterniond* after = reference.rotations(f);
      const double ref = QuaternionAngleRad(before[j].conjugate() * after[j]);
      if (ref <= limit_rad) return true;
    }
  }
  return false;
}

// AddsRotationJump of a first pass: against the input played at the pass's
// tempo.
Result<bool> PassAddsRotationJump(const Clip& input, const StylizeResult& pass, double limit_rad) {
  WarpedReference reference(input);
  CIRCUMPLEX_RETURN_IF_ERROR(reference.AddTempo(pass.diagnostics.tempo));
  return AddsRotationJump(reference, pass.clip, limit_rad);
}

// Foot sliding a further pass may add over the input played at the same
// tempo: passes each hold the feet of their own input, and small slides
// compound (a turning walk gained 50% over six passes).
constexpr double kMaxSlidingGrowth = 1.1;

// True when `output` slides its planted feet more than kMaxSlidingGrowth
// times as fast as `reference` (the input at the same tempo, same frame
// count) does over the contacts the reference shows.
Result<bool> AddsFootSliding(WarpedReference& reference, const Clip& output, const HumanoidMap& map,
                             const BodyMetrics& body) {
  const FootWorld world_ref = FootWorldPositions(reference, map);
  CIRCUMPLEX_ASSIGN_OR_RETURN(const FootContacts contacts,
                              DetectFootContacts(world_ref.span(), world_ref.joints, world_ref.map,
                                                 body, reference.frame_time_s()));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const FootSliding ref,
                              MeasureFootSliding(world_ref.span(), world_ref.joints, world_ref.map,
                                                 body, reference.frame_time_s(), contacts));
  const FootWorld world_out = FootWorldPositions(output, map);
  CIRCUMPLEX_ASSIGN_OR_RETURN(const FootSliding out,
                              MeasureFootSliding(world_out.span(), world_out.joints, world_out.map,
                                                 body, output.frame_time_s(), contacts));
  // The small absolute slack ignores growth far below what shows.
  return out.mean_speed_body_per_s > kMaxSlidingGrowth * ref.mean_speed_body_per_s + 1e-4;
}

// A later pass is discarded when, against `reference` (the input through
// the same warps), it adds a rotation jump or, with pinned feet, foot
// sliding.
Result<bool> LaterPassIsUnnatural(WarpedReference& reference, const Clip& output,
                                  const StylizeOptions& options, const HumanoidMap& map,
                                  const BodyMetrics& body) {
  if (AddsRotationJump(reference, output, options.max_new_step_deg * M_PI / 180.0)) return true;
  if (!options.pin_feet) return false;
  return AddsFootSliding(reference, output, map, body);
}

// The options with the spatial rules held at identity: only the tempo moves.
StylizeOptions TempoOnly(StylizeOptions options) {
  options.pelvis_range.min = options.pelvis_range.max = 1.0;
  options.torso_range.min = options.torso_range.max = 1.0;
  options.hand_range.min = options.hand_range.max = 1.0;
  return options;
}

// With the cue guard, the tempo stays on the requested side of 1: tempo is
// the strongest arousal cue, so a lower-arousal edit never plays faster and
// a higher-arousal one never slower, whatever the analyser says.
StylizeOptions CueGuardedOptions(StylizeOptions options, const CueRequest& request) {
  if (!options.cue_guard) return options;
  if (request.arousal < 0) options.tempo_range.max = 1.0;
  if (request.arousal > 0) options.tempo_range.min = 1.0;
  return options;
}

// The tempo bounds hold for the whole edit, not per pass: a pass gets what
// the earlier passes' warps (`pass_tempos`) left of tempo_range.
StylizeOptions PassOptions(const StylizeOptions& edit_options,
                           const std::vector<double>& pass_tempos) {
  StylizeOptions pass_options = edit_options;
  double tempo_so_far = 1.0;
  for (double t : pass_tempos) tempo_so_far *= t;
  pass_options.tempo_range.min = std::min(1.0, edit_options.tempo_range.min / tempo_so_far);
  pass_options.tempo_range.max = std::max(1.0, edit_options.tempo_range.max / tempo_so_far);
  // A later pass edits the warped output: its seconds are input seconds / tempo.
  pass_options.curve.input_seconds_per_second = tempo_so_far;
  return pass_options;
}

// What one run of the closed loop leaves: its closest pass and its costs.
struct PassLoop {
  std::optional<StylizeResult> best;
  StylizeTimings timings;
  int passes = 0;
  int rejected = 0;
  int guided = 0;
  int cue_rejected = 0;  // passes discarded by the cue guard
};

// The keyframe rows of `clip`'s analysis at `keyframe_stride` made again
// where DropKeyframeRows took them (the analysis is deterministic, so they
// are the same values): one more analysis, paid only by a second loop.
Status RestoreKeyframeRows(const Model& model, const Clip& clip,
                           const ClipExtractionOptions& extraction, int keyframe_stride,
                           Analysis* analysis) {
  if (analysis->keyframe_stride == keyframe_stride) return Status::Ok();
  CIRCUMPLEX_ASSIGN_OR_RETURN(Analysis again, Analyse(model, clip, extraction, keyframe_stride));
  analysis->keyframe_stride = again.keyframe_stride;
  analysis->keyframes = std::move(again.keyframes);
  analysis->keyframe_features = std::move(again.keyframe_features);
  return Status::Ok();
}

// The closed loop (StylizeOptions::max_passes) from the input `clip`, whose
// analysis is `analysis`. Pass 1 edits the input; each further pass edits
// the previous output relative to where that output was analysed, like a
// user repeating the edit, until a pass lands within pass_tolerance of the
// target. With `guide_after_stall`, a pass that gains less than
// kMinPassGain on its input switches every later pass to exemplar-guided
// desired features (ExemplarShift). The first pass, redone or not, is the
// last to read the keyframe rows of the caller's analysis: they go after
// it (RestoreKeyframeRows makes them again for another loop).
Status RunPasses(const Model& model, const RcmFunctions& rcm, const Clip& clip,
                 Analysis* input_analysis, const StylizeOptions& options,
                 const ClipExtractionOptions& extraction, const StylizeControl& control,
                 bool guide_after_stall, PassLoop* loop) {
  // The analysis of the pass's input: the caller's for the first pass (not
  // copied), then the previous pass's validation, owned here.
  const Analysis* analysis = input_analysis;
  std::optional<Analysis> last_output;
  // The last pass's output, the next pass's input: loop->best's clip when
  // that pass was the best so far, else previous_owned (never a copy).
  const Clip* previous = nullptr;
  std::optional<Clip> previous_owned;
  std::vector<double> pass_tempos;
  // The input through the warps of the passes so far, made frame by frame
  // as the checks read it (never a whole clip: a slowed edit's is larger
  // than the input).
  WarpedReference reference(clip);
  bool guided = false;
  double input_distance = Distance(analysis->prediction.point, options.target);
  // The cue guard (motion_cues.h): which way the request moves each axis,
  // judged once from where the input's edit starts, and the input's cues.
  const CueRequest request = RequestedCues(EditOrigin(analysis->prediction), options.target);
  const MotionCues input_cues = analysis->cues;
  // The input's map and body measure every pass's feet.
  const HumanoidMap map = analysis->features.map;
  const BodyMetrics body = analysis->features.body;
  const StylizeOptions edit_options = CueGuardedOptions(options, request);
  // The most frames a pass's output may reach: the input at the slowest
  // tempo the edit allows, and a frame per pass for the warps' rounding.
  CIRCUMPLEX_ASSIGN_OR_RETURN(const int slowest_frames,
                              FramesAtTempo(clip, edit_options.tempo_range.min));
  const int room_frames = slowest_frames + options.max_passes;
  // The first pass is the best until a later one beats it, and it is the
  // second pass's input too. What made it is kept so that the second pass
  // can take its clip (editing it in place) or free it once it has read it,
  // before validating its own output; it is remade from `clip` (bit for
  // bit) if it is still the best when the loop ends.
  std::optional<PassRecipe> first_recipe;
  bool best_released = false;
  const auto release_best = [&] {
    // A pass that edited it in place has left it without frames already.
    if (loop->best->clip.num_frames() > 0) {
      Result<Clip> empty =
          Clip::Create(loop->best->clip.skeleton(), loop->best->clip.frame_time_s(), 0, {}, {});
      if (!empty.ok()) return;  // keep it
      loop->best->clip = std::move(*empty);
    }
    best_released = true;
  };
  for (int pass = 0; pass < options.max_passes; ++pass) {
    const Clip& pass_input = pass == 0 ? clip : *previous;
    const StylizeOptions pass_options = PassOptions(edit_options, pass_tempos);
    PassHandover handover;
    handover.recipe = pass == 0 && options.max_passes > 1 ? &first_recipe.emplace() : nullptr;
    // A best pass that can be remade gives its clip to the next pass: edited
    // in place, it becomes that pass's output (no second clip alive), or it
    // is freed before validation. So does a previous output the loop owns.
    if (pass > 0 && first_recipe && previous == &loop->best->clip) {
      handover.input_done = release_best;
      handover.consumable_input = &loop->best->clip;
    } else if (pass > 0 && previous_owned && previous == &*previous_owned) {
      handover.consumable_input = &*previous_owned;
    }
    // The caller's analysis stays whole: a first pass may be redone below,
    // and a second loop starts from it again.
    if (pass > 0) handover.owned_input = &*last_output;
    handover.next_pass_possible = pass + 1 < options.max_passes;
    handover.room_frames = room_frames;
    // The first pass is always kept, so its spatial edit must not add a
    // rotation jump either: fast motions (a dash, a run) already turn
    // joints by nearly the limit per frame and a small IK change pushes
    // them over. Such a pass is redone with the tempo alone, and it is
    // found so before its validation. One that stays is the last to read
    // the caller's keyframe rows: they go before its validation too.
    bool redo_first_pass = false;
    if (pass == 0) {
      handover.discard_before_validation = [&](const StylizeResult& edited) -> Result<bool> {
        if (edited.diagnostics.edited_keyframes > 0) {
          CIRCUMPLEX_ASSIGN_OR_RETURN(
              redo_first_pass,
              PassAddsRotationJump(clip, edited, options.max_new_step_deg * M_PI / 180.0));
        }
        if (!redo_first_pass) DropKeyframeRows(input_analysis);
        return redo_first_pass;
      };
    }
    Analysis output;
    CIRCUMPLEX_ASSIGN_OR_RETURN(
        StylizeResult r,
        StylizePass(model, rcm, pass_input, *analysis, pass_options, extraction, control,
                    PassProgress{control, pass, options.max_passes},
                    PassSteering{guided, options.cue_guard, request}, &output, handover));
    Accumulate(r.timings, &loop->timings);
    ++loop->passes;
    loop->guided += guided ? 1 : 0;
    if (redo_first_pass) {
      // The discarded try's clip goes before the redo makes its own (as
      // large as the input, or larger when slowed).
      CIRCUMPLEX_ASSIGN_OR_RETURN(
          r.clip, Clip::Create(r.clip.skeleton(), r.clip.frame_time_s(), 0, {}, {}));
      // The redo starts its own recipe: the try's changes go with it.
      PassHandover redo;
      redo.recipe = handover.recipe != nullptr ? &first_recipe.emplace() : nullptr;
      redo.next_pass_possible = handover.next_pass_possible;
      redo.room_frames = room_frames;
      // No pass reads the caller's keyframe rows after the redo's rules
      // (RestoreKeyframeRows makes them again for another loop).
      redo.owned_input = input_analysis;
      CIRCUMPLEX_ASSIGN_OR_RETURN(
          r, StylizePass(model, rcm, pass_input, *analysis, TempoOnly(pass_options), extraction,
                         control, PassProgress{control, pass, options.max_passes},
                         PassSteering{guided, options.cue_guard, request}, &output, redo));
      Accumulate(r.timings, &loop->timings);
      ++loop->passes;
      ++loop->rejected;
    }
    const double distance = Distance(r.achieved, options.target);
    // A pass that changed nothing would be repeated exactly: stop.
    const bool unchanged = r.diagnostics.edited_keyframes == 0 && r.diagnostics.tempo == 1.0;
    // Each pass warps its own input, so the returned clip is the input
    // played through every warp so far: report them and their product.
    pass_tempos.push_back(r.diagnostics.tempo);
    r.diagnostics.pass_tempos = pass_tempos;
    r.diagnostics.tempo = 1.0;
    for (double t : pass_tempos) r.diagnostics.tempo *= t;
    // A pass that moves a cue against the request follows the analyser
    // where the motion says otherwise: a later one is discarded and ends
    // the loop; the first is kept and reported.
    const std::string reversed =
        options.cue_guard ? ReversedCue(input_cues, output.cues, request) : std::string();
    r.diagnostics.reversed_cue = reversed;
    if (!reversed.empty()) {
      if (pass > 0) {
        ++loop->cue_rejected;
        break;
      }
    }
    // The input through the same warps: what the output is without the
    // spatial edits, frame for frame.
    CIRCUMPLEX_RETURN_IF_ERROR(reference.AddTempo(pass_tempos.back()));
    if (pass > 0) {
      CIRCUMPLEX_ASSIGN_OR_RETURN(const bool unnatural,
                                  LaterPassIsUnnatural(reference, r.clip, options, map, body));
      if (unnatural) {
        ++loop->rejected;
        break;
      }
    }
    const bool done =
        distance <= options.pass_tolerance || unchanged || pass + 1 == options.max_passes;
    if (guide_after_stall && !(distance < input_distance - kMinPassGain)) guided = true;
    input_distance = distance;
    // The pass input read above is no longer needed, so the best (or the
    // owned previous output) may be replaced now.
    if (!loop->best || distance < Distance(loop->best->achieved, options.target)) {
      loop->best = std::move(r);
      previous = &loop->best->clip;
      if (pass > 0) {
        best_released = false;
        first_recipe.reset();
      }
    } else {
      previous_owned = std::move(r.clip);
      previous = &*previous_owned;
    }
    if (done) break;
    last_output = std::move(output);
    analysis = &*last_output;
  }
  if (best_released) {
    // Nothing else of the loop is read again: free it before the remake.
    previous_owned.reset();
    last_output.reset();
    CIRCUMPLEX_ASSIGN_OR_RETURN(loop->best->clip, RemakeOutput(clip, *first_recipe));
  }
  return Status::Ok();
}

}  // namespace

Result<StylizeResult> Stylize(const Model& model, const Clip& clip, const StylizeOptions& requested,
                              const StylizeControl& caller) {
  const Clock::time_point start = Clock::now();
  CIRCUMPLEX_RETURN_IF_ERROR(requested.Validate());
  // A partial edit blends into the input frame by frame: the input's timing.
  StylizeOptions options = requested;
  const bool tempo_held_by_region = !options.region.IsWhole() && options.edit_tempo;
  if (tempo_held_by_region) options.edit_tempo = false;
  if (!options.curve.empty()) options.target = options.curve.Mean(clip.duration_s());
  CIRCUMPLEX_RETURN_IF_ERROR(caller.stop.Check("stylize"));
  // Progress never goes back, also when a second loop runs.
  StylizeControl control = caller;
  if (caller.progress) {
    auto highest = std::make_shared<double>(0.0);
    control.progress = [highest, report = caller.progress](StylizeStage stage, double fraction) {
      if (fraction < *highest) return;
      *highest = fraction;
      report(stage, fraction);
    };
  }
  Progress(control, StylizeStage::kAnalysis, 0.0);
  ClipExtractionOptions extraction;
  extraction.window_stride = 1;
  CIRCUMPLEX_ASSIGN_OR_RETURN(Analysis analysis, Analyse(model, clip, extraction,
                                                         options.keyframe_stride, WithProbe::kYes));
  // What the user gets is the output's timeline, not the input's.
  analysis.prediction.windows = std::vector<WindowPrediction>();
  CIRCUMPLEX_ASSIGN_OR_RETURN(const RcmFunctions rcm, RcmFunctions::Fit(model));
  const double analysis_s = Seconds(start, Clock::now());
  const AffectPoint input_point = analysis.prediction.point;
  const Eigen::VectorXd& input_feature_mean = analysis.feature_mean;
  // Read-only: what each achieved feature change pushes the input towards.
  const FeatureProbe& input_probe = *analysis.probe;
  const double input_distance = Distance(input_point, options.target);

  // The paper's desired features (RCMF) first. When no pass of that loop
  // ends closer than the input, the loop runs again with exemplar guidance
  // after its first stall; the closer of the two loops' best passes wins.
  PassLoop loop;
  CIRCUMPLEX_RETURN_IF_ERROR(RunPasses(model, rcm, clip, &analysis, options, extraction, control,
                                       /*guide_after_stall=*/false, &loop));
  // Only the exemplar predictor has exemplars to aim at: with another the
  // second loop would repeat the first.
  if (options.exemplar_guidance && options.max_passes > 1 &&
      model.options.predictor == Predictor::kExemplars &&
      !(Distance(loop.best->achieved, options.target) < input_distance - kMinPassGain)) {
    PassLoop guided;
    CIRCUMPLEX_RETURN_IF_ERROR(
        RestoreKeyframeRows(model, clip, extraction, options.keyframe_stride, &analysis));
    CIRCUMPLEX_RETURN_IF_ERROR(RunPasses(model, rcm, clip, &analysis, options, extraction, control,
                                         /*guide_after_stall=*/true, &guided));
    Accumulate(guided.timings, &loop.timings);
    loop.passes += guided.passes;
    loop.rejected += guided.rejected;
    loop.guided += guided.guided;
    loop.cue_rejected += guided.cue_rejected;
    if (Distance(guided.best->achieved, options.target) <
        Distance(loop.best->achieved, options.target)) {
      loop.best = std::move(guided.best);
    }
  }
  StylizeResult& best = *loop.best;
  if (!options.region.IsWhole()) {
    // The input's analysis mapped the same skeleton already.
    CIRCUMPLEX_ASSIGN_OR_RETURN(best.clip,
                                BlendEdit(clip, best.clip, analysis.features.map, options.region));
    // What the user gets is the blend: it is what the achieved point says.
    CIRCUMPLEX_ASSIGN_OR_RETURN(Analysis blended,
                                Analyse(model, best.clip, extraction, /*keyframe_stride=*/0));
    best.achieved = blended.prediction.point;
    best.achieved_timeline = std::move(blended.prediction.windows);
    best.output_feature_mean = std::move(blended.feature_mean);
  }
  // Achieved against the caller's input, whichever pass was returned.
  for (FeatureChange& c : best.diagnostics.feature_changes) {
    c.achieved = best.output_feature_mean[c.feature] - input_feature_mean[c.feature];
    CIRCUMPLEX_ASSIGN_OR_RETURN(c.push, input_probe.Push(c.feature, c.achieved));
    c.push_word = DescribePush(c.push);
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      best.diagnostics.read_feature_changes,
      ExplainReadFeatures(input_probe, input_feature_mean, best.output_feature_mean,
                          best.diagnostics.feature_changes));
  if (tempo_held_by_region) best.diagnostics.tempo_held = TempoHold::kByRegion;
  best.input = input_point;
  best.input_duration_s = clip.duration_s();
  best.output_duration_s = best.clip.duration_s();
  best.diagnostics.passes = loop.passes;
  best.diagnostics.rejected_passes = loop.rejected;
  best.diagnostics.guided_passes = loop.guided;
  best.diagnostics.cue_rejected_passes = loop.cue_rejected;
  loop.timings.analysis_s += analysis_s;
  loop.timings.total_s = Seconds(start, Clock::now());
  best.timings = loop.timings;
  Progress(control, StylizeStage::kValidation, 1.0);
  return std::move(best);
}

}  // namespace circumplex
