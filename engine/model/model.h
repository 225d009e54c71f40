// Model: the engine-side form of a trained bundle (proto/circumplex/v1/
// bundle.proto), and the options that produced it.
//
// Training (trainer.h) fills one; bundle.h converts it to and from the file;
// analysis (analyzer.h) and later synthesis read it. It is a plain struct of
// the learning-maths types so each piece can be stored field by field, and it
// is shared read-only (std::shared_ptr<const Model>) once built. ValidateModel
// checks every cross-size and value, so code holding a validated Model may
// index its arrays without further checks.
#ifndef CIRCUMPLEX_ENGINE_MODEL_MODEL_H_
#define CIRCUMPLEX_ENGINE_MODEL_MODEL_H_

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/common/status.h"
#include "engine/model/cue_ridge.h"
#include "engine/model/emotion_space.h"
#include "engine/model/evaluation_types.h"
#include "engine/model/feature_selection.h"
#include "engine/model/normalization.h"
#include "engine/model/pca.h"
#include "engine/model/pose_clusters.h"
#include "engine/model/rbf_regression.h"

namespace circumplex {

// What the regression is fitted on (both use each cluster's windows).
enum class FitTarget : int {
  kWindows = 0,    // every training window is a row
  kClipMeans = 1,  // one row per (clip, cluster): the mean of its windows
};

// What analysis predicts with, per cluster. Both are always fitted and
// stored; the option picks one.
enum class Predictor : int {
  // The paper's Eq. 1: linear terms plus Gaussian RBFs at the emotion
  // centres, fitted by ridge least squares.
  kRbf = 0,
  // Soft nearest exemplar: the labelled points of the training rows nearest
  // to the input in the cluster's PCA space, weighted by
  // exp(-(d^2 - d_min^2) / (2 h^2)). Across unseen motion contents this
  // generalises much better than the global fit (see models/README.md):
  // the nearest exemplar is usually the same emotion in a similar content.
  kExemplars = 1,
  // Ridge regression over standardised kinematic and posture cues
  // (cue_ridge.h), on the clip's mean features: continuous, and it transfers
  // to other performers and captures (models/README.md). The default.
  kCueRidge = 2,
};

// The predictor defaults to the cue ridge, chosen on held-out data (another
// dataset, tempo-graded inputs; models/README.md), not on leave-one-group-out.
// The per-cluster settings serve the other predictors and the stylizer's
// feature selection; they are the ones that did best under
// leave-one-group-out on the Bandai-Namco manifest: the top-16 features by
// effectiveness / inconsistency (the paper's thresholds select none when the
// groups are different motions, so the fallback decides), no PCA, per-clip
// means, and a narrow exemplar kernel.
struct TrainingOptions {
  TrainingOptions() {
    selection.min_features = 16;
    pca.enabled = false;
  }

  int window_stride = 5;              // 30 Hz frames between training windows, >= 1
  int pose_stride = 5;                // 30 Hz frames between clustered poses, >= 1
  PoseClusterOptions clustering;      // num_clusters 5, max_poses 3000
  int min_cluster_clips = 20;         // fewer clips in a cluster: use the global model
  FeatureSelectionOptions selection;  // thresholds 0.21 / 0.2, fractions 0.75 / 0.8
  PcaOptions pca;                     // off; variance_fraction 0.95 when on
  RbfRegressionOptions regression;    // ridge 1e-3
  FitTarget fit_target = FitTarget::kClipMeans;
  Predictor predictor = Predictor::kCueRidge;
  CueRidgeOptions cue;  // ridge 100, log offset 0.05 of the median
  // Exemplar kernel width h as a multiple of the mean distance from each
  // exemplar to its nearest other exemplar; 0 means the hard nearest one.
  double exemplar_bandwidth_scale = 0.15;
  // Divide each exemplar coordinate by its standard deviation over the
  // training rows (z-scores without PCA, whitening with it), so no feature
  // dominates the distance by its range alone.
  bool exemplar_standardize = false;
  bool evaluate = true;  // run leave-one-group-out and store the figures
  int num_threads = 0;   // 0: hardware concurrency (never changes results)

  // Ranges of every field; the message names the option.
  Status Validate() const;
};

// The analysis model of one pose cluster, or the global model.
struct ClusterModel {
  int training_windows = 0;
  int training_clips = 0;
  bool uses_global = false;    // too little data: use Model::global instead
  FeatureSelection selection;  // selected columns, fallback flag, why-table
  Pca pca;                     // over the selected columns
  RbfRegression regression;    // over the PCA projection
  // The regression's training rows, projected (E x k), and their labelled
  // points (E x 2), for Predictor::kExemplars.
  // Exemplars are stored already multiplied by exemplar_scale (k entries,
  // > 0; all ones without standardisation); queries are scaled the same.
  Eigen::MatrixXd exemplars;
  Eigen::MatrixXd exemplar_points;
  Eigen::VectorXd exemplar_scale;
  double exemplar_bandwidth = 0.0;  // h, projected units; 0: hard nearest

  // Normalised features (121) -> selected -> projected -> point in the disk.
  AffectPoint Predict(const Eigen::VectorXd& normalized_features, Predictor predictor) const;
  // The exemplar predictor on an already projected row.
  AffectPoint PredictFromExemplars(const Eigen::VectorXd& projected) const;
};

struct EmotionCentre {
  std::string label;
  AffectPoint point;
  int num_clips = 0;
  Eigen::VectorXd mean_raw_features;         // 121, mean over groups
  Eigen::VectorXd mean_normalized_features;  // 121, [0, 1]
  Eigen::MatrixXd cluster_mean_normalized;   // clusters x 121
  std::vector<int> cluster_windows;          // per cluster
};

struct TrainingDataInfo {
  std::string manifest_hash;  // FormatHash of the manifest text
  std::string clips_hash;     // FormatHash over the clips' bytes
  int num_clips = 0;
  int num_windows = 0;
  std::vector<std::string> groups;
  std::vector<std::string> labels;
};

struct Model {
  int feature_schema_version = 0;
  std::vector<std::string> feature_names;  // 121, schema order
  double analysis_rate_hz = 30.0;
  int window_frames = 35;
  FeatureNormalization normalization;
  PoseClusters clusters;
  std::vector<ClusterModel> cluster_models;  // one per cluster
  ClusterModel global;
  // Fitted on every training clip's mean features whatever the predictor
  // (novelty scores come from it); empty in bundles made before it existed.
  CueRidge cue_ridge;
  std::vector<EmotionCentre> emotions;
  TrainingOptions options;
  TrainingDataInfo training_data;
  std::optional<Evaluation> evaluation;

  // The model that analyses windows of `cluster` (its own or the global).
  const ClusterModel& ModelForCluster(int cluster) const {
    const ClusterModel& m = cluster_models[cluster];
    return m.uses_global ? global : m;
  }
};

// Every size and value: schema version and names equal the engine's, the
// normalisation, clusters, each cluster model (selection indices in range
// and increasing, PCA input = selection size, regression input = PCA
// output), emotion centres, options. Messages name the offending part
// ("cluster 2: pca: ...").
Status ValidateModel(const Model& model);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_MODEL_H_
