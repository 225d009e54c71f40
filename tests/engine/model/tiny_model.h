// A small, hand-built, valid Model for tests that need one without training
// (bundle round trips, refusal of damaged bundles, the fuzz seed corpus).
// Two pose clusters: cluster 0 has its own model over 3 features, cluster 1
// defers to the global model over 2 features.
#ifndef CIRCUMPLEX_TESTS_ENGINE_MODEL_TINY_MODEL_H_
#define CIRCUMPLEX_TESTS_ENGINE_MODEL_TINY_MODEL_H_

#include <tuple>
#include <vector>

#include "engine/features/features.h"
#include "engine/model/model.h"

namespace circumplex::testing {

inline ClusterModel TinyClusterModel(std::vector<int> selected) {
  const int d = static_cast<int>(selected.size());
  ClusterModel m;
  m.training_windows = 40;
  m.training_clips = 4;
  m.selection.selected = selected;
  m.selection.used_fallback = true;
  m.selection.rows.resize(kNumDerivedFeatures);
  for (const int f : selected) {
    m.selection.rows[f].kept = true;
    m.selection.rows[f].reason = SelectionReason::kFallback;
  }
  m.pca.mean = Eigen::VectorXd::Constant(d, 0.5);
  m.pca.components = Eigen::MatrixXd::Identity(d, d);
  m.pca.variances = Eigen::VectorXd::Constant(d, 0.01);
  m.pca.total_variance = 0.01 * d;
  m.regression.centers = Eigen::MatrixXd::Zero(2, d);
  m.regression.centers(0, 0) = 0.2;
  m.regression.centers(1, 0) = -0.2;
  m.regression.sigma = 0.4;
  m.regression.bias = Eigen::Vector2d(0.1, -0.05);
  m.regression.linear = Eigen::MatrixXd::Constant(d, 2, 0.25);
  m.regression.rbf = Eigen::MatrixXd::Identity(2, 2) * 0.3;
  m.exemplars = Eigen::MatrixXd::Zero(2, d);
  m.exemplars(0, 0) = 0.3;
  m.exemplars(1, 0) = -0.3;
  m.exemplar_points.resize(2, 2);
  m.exemplar_points << 0.9, 0.1,  // happy
      -0.8, -0.4;                 // sad
  m.exemplar_bandwidth = 0.1;
  m.exemplar_scale = Eigen::VectorXd::Ones(d);
  return m;
}

inline Model TinyModel() {
  Model model;
  model.feature_schema_version = kFeatureSchemaVersion;
  for (const FeatureInfo& info : FeatureSchema()) model.feature_names.push_back(info.name);
  model.analysis_rate_hz = kAnalysisRateHz;
  model.window_frames = kWindowFrames;
  model.normalization.min = Eigen::VectorXd::Zero(kNumDerivedFeatures);
  model.normalization.max = Eigen::VectorXd::Ones(kNumDerivedFeatures);
  PoseDescriptor standing, crouching;
  standing.height = 0.55;
  crouching.height = 0.3;
  crouching.bones[7] = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY()));
  model.clusters.medoids = {standing, crouching};
  model.clusters.sizes = {30, 10};
  model.cluster_models = {TinyClusterModel({0, 5, 7}), ClusterModel{}};
  model.cluster_models[1].uses_global = true;
  model.cluster_models[1].training_windows = 3;
  model.cluster_models[1].training_clips = 1;
  model.global = TinyClusterModel({5, 9});
  for (const auto& [label, v, a] :
       {std::make_tuple("happy", 0.9, 0.1), std::make_tuple("sad", -0.8, -0.4)}) {
    EmotionCentre e;
    e.label = label;
    e.point = AffectPoint{v, a};
    e.num_clips = 2;
    e.mean_raw_features = Eigen::VectorXd::Constant(kNumDerivedFeatures, 0.25);
    e.mean_normalized_features = Eigen::VectorXd::Constant(kNumDerivedFeatures, 0.5);
    e.cluster_mean_normalized = Eigen::MatrixXd::Constant(2, kNumDerivedFeatures, 0.5);
    e.cluster_windows = {18, 2};
    model.emotions.push_back(e);
  }
  // A cue ridge fitted on four made-up clips, so the round trips carry it.
  Eigen::MatrixXd rows(4, kNumDerivedFeatures);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < kNumDerivedFeatures; ++c) rows(r, c) = 0.1 + 0.05 * r + 0.001 * c * (r % 2);
  }
  Eigen::MatrixXd targets(4, 2);
  targets << 0.9, 0.1, -0.8, -0.4, 0.5, 0.6, -0.1, -0.9;
  model.cue_ridge = FitCueRidge(rows, targets).value();
  model.options.clustering.num_clusters = 2;
  model.training_data.manifest_hash = "fnv1a64:0123456789abcdef";
  model.training_data.clips_hash = "fnv1a64:fedcba9876543210";
  model.training_data.num_clips = 4;
  model.training_data.num_windows = 43;
  model.training_data.groups = {"walk", "bow"};
  model.training_data.labels = {"happy", "sad"};
  Evaluation ev;
  ev.num_folds = 2;
  EvaluationFigures f;
  f.label = "happy";
  f.point = AffectPoint{0.9, 0.1};
  f.num_clips = 2;
  f.mean_predicted = AffectPoint{0.5, 0.2};
  f.mean_distance = 0.41;
  f.quadrant_accuracy = 1.0;
  f.arousal_sign_accuracy = 1.0;
  f.valence_sign_accuracy = 1.0;
  ev.labels = {f};
  ev.baseline_labels = {f};
  ev.overall = f;
  ev.overall.label.clear();
  ev.baseline_overall = ev.overall;
  ev.clips = {EvaluationClip{"a.bvh", "walk", "happy", AffectPoint{0.5, 0.2}}};
  model.evaluation = ev;
  return model;
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_ENGINE_MODEL_TINY_MODEL_H_
