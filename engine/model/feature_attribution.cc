#include "engine/model/feature_attribution.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "engine/features/features.h"
#include "engine/model/pose_clusters.h"

namespace circumplex {
namespace {

AffectPoint Minus(const AffectPoint& a, const AffectPoint& b) {
  return AffectPoint{a.valence - b.valence, a.arousal - b.arousal};
}

// A probe of every window needs the clip's window matrix (one row each).
Status CheckWindowMatrix(const Eigen::MatrixXd& windows) {
  if (windows.rows() >= 1 && windows.cols() == kNumDerivedFeatures) return Status::Ok();
  return InvalidArgumentError("feature attribution: " + std::to_string(windows.rows()) +
                              " windows of " + std::to_string(windows.cols()) +
                              " features, expected at least 1 window of " +
                              std::to_string(kNumDerivedFeatures));
}

}  // namespace

std::string DescribePush(const AffectPoint& push) {
  // NearestWord names a direction; its radius argument is here the
  // threshold below which a change is too small to have one.
  const EmotionWord* word = NearestWord(push, kNegligiblePush);
  return word != nullptr ? word->name : "none";
}

Result<FeatureProbe> FeatureProbe::Create(const Model& model, const ClipFeatures& features) {
  const Eigen::MatrixXd& windows = features.windows.values;
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWindowMatrix(windows));
  return Create(model, features, windows.colwise().mean().transpose());
}

Result<FeatureProbe> FeatureProbe::Create(const Model& model, const ClipFeatures& features,
                                          const Eigen::VectorXd& clip_mean) {
  if (clip_mean.size() != kNumDerivedFeatures) {
    return InvalidArgumentError("feature attribution: a clip mean of " +
                                std::to_string(clip_mean.size()) + " features, expected " +
                                std::to_string(kNumDerivedFeatures));
  }
  FeatureProbe probe;
  probe.model_ = &model;
  const FeatureNormalization& norm = model.normalization;
  probe.clip_values_ = norm.ApplyRowUnclamped(clip_mean);

  if (model.options.predictor == Predictor::kCueRidge) {
    // The cue ridge reads the clip's mean raw features, as PredictClip
    // computes them.
    probe.mode_ = Mode::kCueRidge;
    probe.rows_ = clip_mean.transpose();
    probe.read_features_ = model.cue_ridge.columns;
    probe.point_ = probe.Evaluate({});
    return probe;
  }

  const Eigen::MatrixXd& windows = features.windows.values;
  const Eigen::Index num_windows = windows.rows();
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWindowMatrix(windows));
  const bool assigned = features.assigned_by == &model.clusters;
  const size_t have = assigned ? features.window_clusters.size() : features.window_poses.size();
  if (have != static_cast<size_t>(num_windows)) {
    return InvalidArgumentError("feature attribution: " + std::to_string(have) +
                                (assigned ? " clusters" : " poses") + " for " +
                                std::to_string(num_windows) + " windows");
  }
  // Each window's cluster and normalized row, as PredictClip assigns them.
  const int num_clusters = model.clusters.num_clusters();
  std::vector<int> window_clusters(num_windows);
  Eigen::MatrixXd normalized(num_windows, kNumDerivedFeatures);
  for (Eigen::Index w = 0; w < num_windows; ++w) {
    window_clusters[w] = features.ClusterOf(model.clusters, static_cast<int>(w));
    normalized.row(w) = norm.ApplyRow(windows.row(w).transpose()).transpose();
  }
  if (model.options.fit_target == FitTarget::kClipMeans) {
    // One row per occupied cluster: the mean of its windows, weighted by
    // its share of the windows.
    probe.mode_ = Mode::kClusterMeans;
    std::vector<Eigen::VectorXd> sums(num_clusters, Eigen::VectorXd::Zero(kNumDerivedFeatures));
    std::vector<int> counts(num_clusters, 0);
    for (Eigen::Index w = 0; w < num_windows; ++w) {
      sums[window_clusters[w]] += normalized.row(w).transpose();
      ++counts[window_clusters[w]];
    }
    std::vector<Eigen::VectorXd> means;
    for (int c = 0; c < num_clusters; ++c) {
      if (counts[c] == 0) continue;
      means.push_back(sums[c] / counts[c]);
      probe.row_clusters_.push_back(c);
      probe.row_weights_.push_back(static_cast<double>(counts[c]) / num_windows);
    }
    probe.rows_.resize(static_cast<Eigen::Index>(means.size()), kNumDerivedFeatures);
    for (size_t r = 0; r < means.size(); ++r) probe.rows_.row(r) = means[r].transpose();
  } else {
    probe.mode_ = Mode::kWindows;
    probe.rows_ = std::move(normalized);
    probe.row_clusters_ = std::move(window_clusters);
  }
  std::vector<bool> read(kNumDerivedFeatures, false);
  for (const int c : probe.row_clusters_) {
    for (const int f : model.ModelForCluster(c).selection.selected) read[f] = true;
  }
  for (int f = 0; f < kNumDerivedFeatures; ++f) {
    if (read[f]) probe.read_features_.push_back(f);
  }
  probe.point_ = probe.Evaluate({});
  return probe;
}

void FeatureProbe::ApplyEdits(const std::vector<FeatureEdit>& edits,
                              Eigen::Ref<Eigen::VectorXd> row) const {
  const FeatureNormalization& norm = model_->normalization;
  for (const FeatureEdit& e : edits) {
    const double range = norm.max[e.column] - norm.min[e.column];
    if (!(range > 0.0)) continue;  // constant in training: normalized, it is always 0.5
    double& x = row[e.column];
    if (mode_ == Mode::kCueRidge) {
      x = e.kind == FeatureEdit::Kind::kShift ? x + e.amount * range
                                              : norm.min[e.column] + e.amount * range;
    } else {
      // Normalized inputs stay in [0, 1], as analysis clamps them.
      x = std::clamp(e.kind == FeatureEdit::Kind::kShift ? x + e.amount : e.amount, 0.0, 1.0);
    }
  }
}

AffectPoint FeatureProbe::Evaluate(const std::vector<FeatureEdit>& edits) const {
  const Model& model = *model_;
  Eigen::VectorXd row(kNumDerivedFeatures);
  // The same sums in the same order as PredictClip, so no edits gives its
  // point exactly.
  switch (mode_) {
    case Mode::kCueRidge: {
      row = rows_.row(0).transpose();
      ApplyEdits(edits, row);
      return model.cue_ridge.Predict(row);
    }
    case Mode::kClusterMeans: {
      AffectPoint p;
      for (Eigen::Index r = 0; r < rows_.rows(); ++r) {
        row = rows_.row(r).transpose();
        ApplyEdits(edits, row);
        const AffectPoint pc =
            model.ModelForCluster(row_clusters_[r]).Predict(row, model.options.predictor);
        p.valence += row_weights_[r] * pc.valence;
        p.arousal += row_weights_[r] * pc.arousal;
      }
      return ClampToDisk(p);
    }
    case Mode::kWindows: {
      double sum_v = 0.0, sum_a = 0.0;
      for (Eigen::Index r = 0; r < rows_.rows(); ++r) {
        row = rows_.row(r).transpose();
        ApplyEdits(edits, row);
        const AffectPoint pw =
            model.ModelForCluster(row_clusters_[r]).Predict(row, model.options.predictor);
        sum_v += pw.valence;
        sum_a += pw.arousal;
      }
      const double n = static_cast<double>(rows_.rows());
      return ClampToDisk(AffectPoint{sum_v / n, sum_a / n});
    }
  }
  return point_;
}

Result<AffectPoint> FeatureProbe::Estimate(const std::vector<FeatureEdit>& edits) const {
  for (const FeatureEdit& e : edits) {
    if (e.column < 0 || e.column >= kNumDerivedFeatures) {
      return InvalidArgumentError("feature attribution: column " + std::to_string(e.column) +
                                  " outside 0.." + std::to_string(kNumDerivedFeatures - 1));
    }
    if (!std::isfinite(e.amount)) {
      return InvalidArgumentError("feature attribution: the edit of column " +
                                  std::to_string(e.column) + " is not finite");
    }
  }
  return Evaluate(edits);
}

Result<AffectPoint> FeatureProbe::Push(int column, double delta) const {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const AffectPoint moved,
                              Estimate({FeatureEdit::Shift(column, delta)}));
  return Minus(moved, point_);
}

Eigen::VectorXd TrainingMean(const Model& model) {
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(kNumDerivedFeatures);
  if (model.emotions.empty()) return mean;  // a valid model has centres
  for (const EmotionCentre& e : model.emotions) mean += e.mean_normalized_features;
  return mean / static_cast<double>(model.emotions.size());
}

Result<ClipAttribution> AttributeClip(const Model& model, const ClipFeatures& features,
                                      int max_features) {
  if (max_features < 1) {
    return InvalidArgumentError("feature attribution: max_features must be >= 1, got " +
                                std::to_string(max_features));
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(const FeatureProbe probe, FeatureProbe::Create(model, features));
  return AttributeClip(model, probe, max_features);
}

Result<ClipAttribution> AttributeClip(const Model& model, const FeatureProbe& probe,
                                      int max_features) {
  if (max_features < 1) {
    return InvalidArgumentError("feature attribution: max_features must be >= 1, got " +
                                std::to_string(max_features));
  }
  const Eigen::VectorXd training_mean = TrainingMean(model);
  ClipAttribution out;
  out.point = probe.point();
  out.features_read = static_cast<int>(probe.read_features().size());
  std::vector<FeatureEdit> all_at_mean;
  for (const int f : probe.read_features()) {
    const FeatureEdit at_mean = FeatureEdit::Set(f, training_mean[f]);
    all_at_mean.push_back(at_mean);
    CIRCUMPLEX_ASSIGN_OR_RETURN(const AffectPoint without, probe.Estimate({at_mean}));
    FeatureAttribution a;
    a.feature = f;
    a.value = probe.clip_values()[f];
    a.training_mean = training_mean[f];
    a.contribution = Minus(probe.point(), without);
    a.towards = DescribePush(a.contribution);
    out.features.push_back(std::move(a));
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(out.reference, probe.Estimate(all_at_mean));
  // Stable over increasing columns: equal lengths keep the lower column first.
  std::stable_sort(out.features.begin(), out.features.end(),
                   [](const FeatureAttribution& a, const FeatureAttribution& b) {
                     return Radius(a.contribution) > Radius(b.contribution);
                   });
  if (out.features.size() > static_cast<size_t>(max_features)) out.features.resize(max_features);
  return out;
}

}  // namespace circumplex
