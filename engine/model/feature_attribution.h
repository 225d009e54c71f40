// Feature attribution: which features move the analysis model's estimate of
// one clip, and which way (issue 12, "Explanations").
//
// The model is used as it is, whatever its predictor: FeatureProbe keeps
// exactly what PredictClip (clip_analysis.h) feeds the predictor for this
// clip (the clip's mean raw features for the cue ridge, the mean of each
// occupied pose cluster's normalized windows for clip-mean fits, every
// normalized window for window fits), edits one column of those inputs and
// asks the predictor again. Every answer is a finite difference of the
// model's real feature -> emotion map, not of a linearisation, so it holds
// for the non-linear predictors too; for the linear cue ridge the
// single-feature differences add up (up to its soft clamp near the rim).
//
// Units: edits are in normalized units, where the training range of a
// feature is [0, 1] (FeatureNormalization). For the cue ridge, which reads
// raw features, a change d becomes d * (max - min) in raw units; the
// per-cluster predictors read clamped inputs, so an edited input is clamped
// to [0, 1] as analysis would clamp it. A feature constant in training
// (max == min) carries nothing: editing it changes nothing.
//
// Two uses share it: Stylize reports what each achieved feature change
// pushes the input towards (FeatureChange::push), and AttributeClip says
// which features put a clip where it is, against the training mean.
// Deterministic: no randomness, no threads, a fixed evaluation order.
#ifndef CIRCUMPLEX_ENGINE_MODEL_FEATURE_ATTRIBUTION_H_
#define CIRCUMPLEX_ENGINE_MODEL_FEATURE_ATTRIBUTION_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/common/status.h"
#include "engine/model/clip_analysis.h"
#include "engine/model/emotion_space.h"
#include "engine/model/model.h"

namespace circumplex {

// A change of the model's estimate shorter than this (distance in the disk,
// whose radius is 1) has no direction worth naming: DescribePush calls it
// "none". 0.01 is half a percent of the disk's diameter, below what the
// text reports resolve at two decimals and about a fortieth of the mean
// edit the paper's user studies asked for (23% of the diameter).
constexpr double kNegligiblePush = 0.01;

// The nearest of Russell's words to the direction of `push` (a change of
// the estimate, not a point), or "none" when it is shorter than
// kNegligiblePush.
std::string DescribePush(const AffectPoint& push);

// One edit of one feature column of the predictor's input.
struct FeatureEdit {
  enum class Kind { kShift, kSet };
  int column = 0;  // Model::feature_names order, 0..120
  Kind kind = Kind::kShift;
  double amount = 0.0;  // normalized units: the change (kShift) or the new value (kSet)

  static FeatureEdit Shift(int column, double delta) { return {column, Kind::kShift, delta}; }
  static FeatureEdit Set(int column, double value) { return {column, Kind::kSet, value}; }
};

// The model's estimate of one clip, re-evaluated with features edited.
// Holds a pointer to the model, which must outlive it.
class FeatureProbe {
 public:
  // `model` valid (ValidateModel), `features` from ExtractClipFeatures.
  // Fails on features of the wrong shape (no windows, not 121 columns, a
  // pose per window missing).
  static Result<FeatureProbe> Create(const Model& model, const ClipFeatures& features);
  // The same given the clip's mean raw features (ClipPredictionBuilder's
  // clip_mean). A cue-ridge model reads nothing else, so its features need
  // no window matrix (ExtractClipFeatureSpans'); other models' still do.
  static Result<FeatureProbe> Create(const Model& model, const ClipFeatures& features,
                                     const Eigen::VectorXd& clip_mean);

  // The unedited estimate: PredictClip's point for the same features.
  const AffectPoint& point() const { return point_; }
  // The columns the model reads for this clip, increasing: the cue ridge's
  // cues, or the union of the selected features of the clusters the clip's
  // windows fall in.
  const std::vector<int>& read_features() const { return read_features_; }
  // The clip's mean of every feature (121), normalized but not clamped, so
  // a value outside [0, 1] says how far past the training range it lies.
  const Eigen::VectorXd& clip_values() const { return clip_values_; }

  // The estimate with `edits` applied together (in order, to every input
  // row). Fails on a column outside 0..120 or a non-finite amount.
  Result<AffectPoint> Estimate(const std::vector<FeatureEdit>& edits) const;
  // Estimate of the single shift minus point(): how far, and which way,
  // moving one feature by `delta` moves the clip.
  Result<AffectPoint> Push(int column, double delta) const;

 private:
  enum class Mode { kCueRidge, kClusterMeans, kWindows };
  FeatureProbe() = default;
  AffectPoint Evaluate(const std::vector<FeatureEdit>& edits) const;
  void ApplyEdits(const std::vector<FeatureEdit>& edits, Eigen::Ref<Eigen::VectorXd> row) const;

  const Model* model_ = nullptr;
  Mode mode_ = Mode::kCueRidge;
  // The predictor's inputs: one raw row (cue ridge), one normalized row per
  // occupied cluster (cluster means) or per window (windows).
  Eigen::MatrixXd rows_;
  std::vector<int> row_clusters_;    // the cluster model each row goes to
  std::vector<double> row_weights_;  // cluster means: the cluster's share of windows
  AffectPoint point_;
  std::vector<int> read_features_;
  Eigen::VectorXd clip_values_;
};

// One feature's part in where the clip sits.
struct FeatureAttribution {
  int feature = 0;             // column, Model::feature_names order
  double value = 0.0;          // the clip's mean, normalized (FeatureProbe::clip_values)
  double training_mean = 0.0;  // TrainingMean, normalized
  // The clip's estimate minus its estimate with this one feature set to
  // the training mean, everything else kept: what this feature's distance
  // from the training data adds to the clip's point.
  AffectPoint contribution;
  std::string towards;  // DescribePush(contribution)
};

struct ClipAttribution {
  AffectPoint point;      // the model's estimate of the clip (the analysed point)
  AffectPoint reference;  // its estimate with every read feature at the training mean
  int features_read = 0;  // FeatureProbe::read_features().size()
  // The read features by the length of their contribution, largest first
  // (ties: lower column first), at most max_features of them.
  std::vector<FeatureAttribution> features;
};

constexpr int kDefaultAttributions = 8;

// The training data's mean of every feature (121), normalized: the mean
// over the model's emotion centres of their mean normalized features, so
// each trained label counts once (a centre is itself a mean over groups).
Eigen::VectorXd TrainingMean(const Model& model);

// Which features put the clip where it is, relative to the training data.
// `model` valid, `features` from ExtractClipFeatures (with the analysis's
// window stride, so `point` is the analysed point). Fails on bad features
// or max_features < 1. Costs one prediction per read feature, plus two.
Result<ClipAttribution> AttributeClip(const Model& model, const ClipFeatures& features,
                                      int max_features = kDefaultAttributions);
// The same from the clip's probe (`model` is the probe's).
Result<ClipAttribution> AttributeClip(const Model& model, const FeatureProbe& probe,
                                      int max_features = kDefaultAttributions);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_FEATURE_ATTRIBUTION_H_
