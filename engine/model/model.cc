#include "engine/model/model.h"

#include <cmath>
#include <set>
#include <string>

#include "engine/features/features.h"

namespace circumplex {
namespace {

// Far beyond anything training makes; they bound work on a hostile bundle.
constexpr int kMaxClusters = 256;
constexpr int kMaxCenters = 4096;
constexpr int kMaxEmotions = 4096;
constexpr int kMaxExemplars = 1 << 20;

bool Finite(double x) { return std::isfinite(x); }

bool InDisk(const AffectPoint& p) {
  return Finite(p.valence) && Finite(p.arousal) &&
         Radius(p) <= 1.0 + 1e-3;  // manifests round points on the circle
}

Status ValidateClusterModel(const ClusterModel& m) {
  if (m.training_windows < 0 || m.training_clips < 0) {
    return InvalidArgumentError("negative training counts");
  }
  if (m.uses_global) return Status::Ok();
  const std::vector<int>& sel = m.selection.selected;
  if (sel.empty()) return InvalidArgumentError("no selected features");
  for (size_t i = 0; i < sel.size(); ++i) {
    if (sel[i] < 0 || sel[i] >= kNumDerivedFeatures) {
      return InvalidArgumentError("selected feature " + std::to_string(sel[i]) + " outside 0.." +
                                  std::to_string(kNumDerivedFeatures - 1));
    }
    if (i > 0 && sel[i] <= sel[i - 1]) {
      return InvalidArgumentError("selected features not strictly increasing");
    }
  }
  if (!m.selection.rows.empty() &&
      m.selection.rows.size() != static_cast<size_t>(kNumDerivedFeatures)) {
    return InvalidArgumentError("selection table has " + std::to_string(m.selection.rows.size()) +
                                " rows, expected " + std::to_string(kNumDerivedFeatures));
  }
  for (const FeatureSelectionRow& row : m.selection.rows) {
    const int reason = static_cast<int>(row.reason);
    if (reason < 0 || reason > static_cast<int>(SelectionReason::kNotEvaluable) ||
        !Finite(row.mean_effective_std) || !Finite(row.mean_consistent_std) || !Finite(row.score)) {
      return InvalidArgumentError("selection table row out of range");
    }
  }
  CIRCUMPLEX_RETURN_IF_ERROR(m.pca.Validate().WithContext("pca"));
  if (m.pca.input_dim() != static_cast<int>(sel.size())) {
    return InvalidArgumentError("pca input dimension " + std::to_string(m.pca.input_dim()) +
                                " != " + std::to_string(sel.size()) + " selected features");
  }
  CIRCUMPLEX_RETURN_IF_ERROR(m.regression.Validate().WithContext("regression"));
  if (m.regression.input_dim() != m.pca.output_dim()) {
    return InvalidArgumentError("regression input dimension " +
                                std::to_string(m.regression.input_dim()) + " != pca output " +
                                std::to_string(m.pca.output_dim()));
  }
  if (m.regression.num_centers() > kMaxCenters) {
    return InvalidArgumentError("too many regression centres");
  }
  if (m.exemplars.rows() < 1 || m.exemplars.rows() > kMaxExemplars ||
      m.exemplars.cols() != m.pca.output_dim() || m.exemplar_points.rows() != m.exemplars.rows() ||
      m.exemplar_points.cols() != 2) {
    return InvalidArgumentError("exemplars: " + std::to_string(m.exemplars.rows()) + " x " +
                                std::to_string(m.exemplars.cols()) + " rows with " +
                                std::to_string(m.exemplar_points.rows()) + " x " +
                                std::to_string(m.exemplar_points.cols()) +
                                " points for pca output " + std::to_string(m.pca.output_dim()));
  }
  if (!m.exemplars.allFinite()) return InvalidArgumentError("exemplars not finite");
  if (m.exemplar_scale.size() != m.exemplars.cols() || !m.exemplar_scale.allFinite() ||
      (m.exemplar_scale.size() > 0 && m.exemplar_scale.minCoeff() <= 0)) {
    return InvalidArgumentError("exemplar scale must hold " + std::to_string(m.exemplars.cols()) +
                                " positive finite values");
  }
  for (Eigen::Index i = 0; i < m.exemplar_points.rows(); ++i) {
    if (!InDisk(AffectPoint{m.exemplar_points(i, 0), m.exemplar_points(i, 1)})) {
      return InvalidArgumentError("exemplar point outside the unit disk");
    }
  }
  if (!Finite(m.exemplar_bandwidth) || m.exemplar_bandwidth < 0) {
    return InvalidArgumentError("exemplar bandwidth must be finite and >= 0");
  }
  return Status::Ok();
}

Status ValidateFigures(const EvaluationFigures& f) {
  const double values[] = {
      f.point.valence, f.point.arousal,     f.mean_predicted.valence, f.mean_predicted.arousal,
      f.mean_distance, f.quadrant_accuracy, f.arousal_sign_accuracy,  f.valence_sign_accuracy};
  for (const double v : values) {
    if (!Finite(v)) return InvalidArgumentError("evaluation figure is not finite");
  }
  if (f.num_clips < 0) return InvalidArgumentError("evaluation clip count is negative");
  return Status::Ok();
}

}  // namespace

Status TrainingOptions::Validate() const {
  auto bad = [](const std::string& what) { return InvalidArgumentError("option " + what); };
  if (window_stride < 1 || window_stride > 1000) return bad("window_stride must be in 1..1000");
  if (pose_stride < 1 || pose_stride > 1000) return bad("pose_stride must be in 1..1000");
  if (clustering.num_clusters < 1 || clustering.num_clusters > kMaxClusters) {
    return bad("clusters must be in 1.." + std::to_string(kMaxClusters));
  }
  if (clustering.max_poses < clustering.num_clusters || clustering.max_poses > 20000) {
    return bad("max_cluster_poses must be in clusters..20000");
  }
  if (min_cluster_clips < 1) return bad("min_cluster_clips must be >= 1");
  const FeatureSelectionOptions& s = selection;
  if (!Finite(s.effective_threshold) || s.effective_threshold < 0 ||
      !Finite(s.consistent_threshold) || s.consistent_threshold < 0) {
    return bad("selection thresholds must be finite and >= 0");
  }
  if (!(s.effective_fraction >= 0 && s.effective_fraction <= 1) ||
      !(s.consistent_fraction >= 0 && s.consistent_fraction <= 1)) {
    return bad("selection fractions must be in [0, 1]");
  }
  if (s.min_features < 1 || s.min_features > kNumDerivedFeatures) {
    return bad("min_features must be in 1.." + std::to_string(kNumDerivedFeatures));
  }
  if (!(pca.variance_fraction > 0 && pca.variance_fraction <= 1)) {
    return bad("pca_variance must be in (0, 1]");
  }
  if (pca.max_components < 0) return bad("pca max_components must be >= 0");
  if (!Finite(regression.ridge) || regression.ridge < 0) return bad("ridge must be >= 0");
  if (fit_target != FitTarget::kWindows && fit_target != FitTarget::kClipMeans) {
    return bad("fit_target must be windows or clip-means");
  }
  if (predictor != Predictor::kRbf && predictor != Predictor::kExemplars &&
      predictor != Predictor::kCueRidge) {
    return bad("predictor must be rbf, exemplars or cue-ridge");
  }
  if (!Finite(cue.ridge) || cue.ridge < 0 || cue.ridge > 1e6) {
    return bad("cue_ridge must be in [0, 1e6]");
  }
  if (!Finite(cue.log_offset_fraction) || !(cue.log_offset_fraction > 0) ||
      cue.log_offset_fraction > 10) {
    return bad("cue log offset must be in (0, 10]");
  }
  if (!Finite(exemplar_bandwidth_scale) || exemplar_bandwidth_scale < 0 ||
      exemplar_bandwidth_scale > 100) {
    return bad("exemplar_bandwidth must be in [0, 100]");
  }
  if (num_threads < 0) return bad("threads must be >= 0");
  return Status::Ok();
}

AffectPoint ClusterModel::Predict(const Eigen::VectorXd& normalized_features,
                                  Predictor predictor) const {
  const std::vector<int>& sel = selection.selected;
  Eigen::VectorXd picked(static_cast<Eigen::Index>(sel.size()));
  for (size_t i = 0; i < sel.size(); ++i) picked[i] = normalized_features[sel[i]];
  const Eigen::VectorXd projected = pca.ProjectRow(picked);
  if (predictor == Predictor::kExemplars) return PredictFromExemplars(projected);
  return regression.Predict(projected);
}

AffectPoint ClusterModel::PredictFromExemplars(const Eigen::VectorXd& projected) const {
  // Squared distances to every exemplar; weights relative to the nearest so
  // the exponentials never all underflow.
  const Eigen::RowVectorXd query = projected.transpose().cwiseProduct(exemplar_scale.transpose());
  const Eigen::VectorXd d2 = (exemplars.rowwise() - query).rowwise().squaredNorm();
  Eigen::Index nearest = 0;
  const double d2_min = d2.minCoeff(&nearest);
  if (exemplar_bandwidth <= 0.0) {
    return ClampToDisk(AffectPoint{exemplar_points(nearest, 0), exemplar_points(nearest, 1)});
  }
  const double inv_two_h2 = 1.0 / (2.0 * exemplar_bandwidth * exemplar_bandwidth);
  const Eigen::VectorXd w = (-(d2.array() - d2_min) * inv_two_h2).exp().matrix();
  const Eigen::Vector2d p = exemplar_points.transpose() * w / w.sum();
  return ClampToDisk(AffectPoint{p[0], p[1]});
}

Status ValidateModel(const Model& model) {
  if (model.feature_schema_version != kFeatureSchemaVersion) {
    return FailedPreconditionError("model uses feature schema version " +
                                   std::to_string(model.feature_schema_version) +
                                   ", this engine computes version " +
                                   std::to_string(kFeatureSchemaVersion) + " (retrain the model)");
  }
  const auto& schema = FeatureSchema();
  if (model.feature_names.size() != schema.size()) {
    return InvalidArgumentError("model lists " + std::to_string(model.feature_names.size()) +
                                " feature names, expected " + std::to_string(schema.size()));
  }
  for (size_t i = 0; i < schema.size(); ++i) {
    if (model.feature_names[i] != schema[i].name) {
      return FailedPreconditionError("feature " + std::to_string(i) + " is '" +
                                     model.feature_names[i] + "' in the model but '" +
                                     schema[i].name + "' in this engine");
    }
  }
  if (model.analysis_rate_hz != kAnalysisRateHz || model.window_frames != kWindowFrames) {
    return FailedPreconditionError("model analyses " + std::to_string(model.window_frames) +
                                   "-frame windows at " + std::to_string(model.analysis_rate_hz) +
                                   " Hz; this engine uses 35 frames at 30 Hz");
  }
  CIRCUMPLEX_RETURN_IF_ERROR(model.normalization.Validate().WithContext("normalization"));
  if (model.normalization.num_features() != kNumDerivedFeatures) {
    return InvalidArgumentError("normalization has " +
                                std::to_string(model.normalization.num_features()) +
                                " features, expected " + std::to_string(kNumDerivedFeatures));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(model.clusters.Validate().WithContext("pose clusters"));
  const int num_clusters = model.clusters.num_clusters();
  if (num_clusters > kMaxClusters) return InvalidArgumentError("too many pose clusters");
  if (static_cast<int>(model.cluster_models.size()) != num_clusters) {
    return InvalidArgumentError(std::to_string(model.cluster_models.size()) +
                                " cluster models for " + std::to_string(num_clusters) +
                                " pose clusters");
  }
  for (int c = 0; c < num_clusters; ++c) {
    CIRCUMPLEX_RETURN_IF_ERROR(
        ValidateClusterModel(model.cluster_models[c]).WithContext("cluster " + std::to_string(c)));
  }
  if (model.global.uses_global) {
    return InvalidArgumentError("global model: cannot defer to itself");
  }
  CIRCUMPLEX_RETURN_IF_ERROR(ValidateClusterModel(model.global).WithContext("global model"));

  if (!model.cue_ridge.empty()) {
    CIRCUMPLEX_RETURN_IF_ERROR(model.cue_ridge.Validate().WithContext("cue ridge"));
  } else if (model.options.predictor == Predictor::kCueRidge) {
    return InvalidArgumentError("the predictor is the cue ridge, but the model has none");
  }

  if (model.emotions.empty() || model.emotions.size() > static_cast<size_t>(kMaxEmotions)) {
    return InvalidArgumentError("model has " + std::to_string(model.emotions.size()) +
                                " emotion centres");
  }
  std::set<std::string> labels;
  for (const EmotionCentre& e : model.emotions) {
    const std::string where = "emotion '" + e.label + "'";
    if (e.label.empty() || !labels.insert(e.label).second) {
      return InvalidArgumentError(where + ": empty or repeated label");
    }
    if (!InDisk(e.point)) return InvalidArgumentError(where + ": point outside the unit disk");
    if (e.num_clips < 0) return InvalidArgumentError(where + ": negative clip count");
    if (e.mean_raw_features.size() != kNumDerivedFeatures ||
        e.mean_normalized_features.size() != kNumDerivedFeatures ||
        e.cluster_mean_normalized.rows() != num_clusters ||
        e.cluster_mean_normalized.cols() != kNumDerivedFeatures ||
        e.cluster_windows.size() != static_cast<size_t>(num_clusters)) {
      return InvalidArgumentError(where + ": feature means of the wrong size");
    }
    if (!e.mean_raw_features.allFinite() || !e.mean_normalized_features.allFinite() ||
        !e.cluster_mean_normalized.allFinite()) {
      return InvalidArgumentError(where + ": feature means not finite");
    }
    for (const int n : e.cluster_windows) {
      if (n < 0) return InvalidArgumentError(where + ": negative window count");
    }
  }
  CIRCUMPLEX_RETURN_IF_ERROR(model.options.Validate().WithContext("training options"));
  if (model.options.clustering.num_clusters != num_clusters) {
    return InvalidArgumentError("training options name " +
                                std::to_string(model.options.clustering.num_clusters) +
                                " clusters, the model has " + std::to_string(num_clusters));
  }
  if (model.evaluation) {
    const Evaluation& ev = *model.evaluation;
    CIRCUMPLEX_RETURN_IF_ERROR(ValidateFigures(ev.overall));
    CIRCUMPLEX_RETURN_IF_ERROR(ValidateFigures(ev.baseline_overall));
    for (const auto& f : ev.labels) CIRCUMPLEX_RETURN_IF_ERROR(ValidateFigures(f));
    for (const auto& f : ev.baseline_labels) CIRCUMPLEX_RETURN_IF_ERROR(ValidateFigures(f));
    for (const auto& c : ev.clips) {
      if (!Finite(c.predicted.valence) || !Finite(c.predicted.arousal)) {
        return InvalidArgumentError("evaluation prediction is not finite");
      }
    }
  }
  return Status::Ok();
}

}  // namespace circumplex
