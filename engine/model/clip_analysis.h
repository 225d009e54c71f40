// The analysis pipeline shared by training and analysis, written once so the
// two cannot drift apart.
//
//   clip -> MapHumanoid -> ResampleClip(30 Hz) -> ComputeWorldPositions
//        -> MeasureBody -> ComputeWindowFeatures (raw, 121 per window)
//        -> pose descriptor of each window's centre frame
//
// ExtractClipFeatures does that part (ExtractClipFeatureSpans hands the
// window rows over a span at a time instead of as one matrix, the way
// analysis runs: ExtractAndPredict; for a clip longer than one span it
// holds neither the world positions nor the body track whole, see
// clip_span_analysis.h); it needs no model (analysis passes
// the model's clusters so that each centre pose is assigned at once rather
// than kept). PredictClip then normalises each window, assigns its centre
// pose to the nearest medoid (unless that is done), and runs that cluster's
// model (selected features -> PCA -> RBF), or the global model for a
// cluster with too little training data.
//
// With the cue ridge (the default predictor) the clip's point is the cue
// ridge of the clip's mean raw features and each window's point that of the
// window's own; clusters are still assigned (occupancy, synthesis).
// Otherwise the clip's point combines the per-cluster predictions by the
// clip's cluster occupancy (ALGORITHM.md section 5). How depends on what the
// regression was fitted on: for window-fitted models it is the mean of the
// per-window predictions (each cluster's mean prediction weighted by its
// share of windows); for clip-mean-fitted models each cluster predicts from
// the mean of its windows' features, weighted by occupancy, so analysis asks
// the model the same kind of question it was trained on.
#ifndef CIRCUMPLEX_ENGINE_MODEL_CLIP_ANALYSIS_H_
#define CIRCUMPLEX_ENGINE_MODEL_CLIP_ANALYSIS_H_

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "engine/common/status.h"
#include "engine/features/features.h"
#include "engine/model/emotion_space.h"
#include "engine/model/model.h"
#include "engine/model/pose_clusters.h"
#include "engine/model/pose_descriptor.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"

namespace circumplex {

struct ClipExtractionOptions {
  int window_stride = 1;  // 30 Hz frames between windows, >= 1
  // Also collect the pose of every pose_stride-th frame (training's
  // clustering input); 0 collects none.
  int pose_stride = 0;
  // When set, each window's centre pose goes to its nearest cluster of
  // these (AssignCluster) as soon as it is made, and only the cluster is
  // kept (window_clusters), not the pose: all that prediction reads of the
  // poses, at 4 bytes a window instead of a descriptor's ~360 (a third of
  // the decoded clip for 6-channel joints). Must be the clusters of the
  // model the features are then predicted with, and outlive the features.
  const PoseClusters* assign_clusters = nullptr;
  // Windows per span when the rows go to a sink (ExtractClipFeatureSpans),
  // >= 1. 2048 windows (68 s at stride 1) is a 2 MB span: a clip up to
  // that long is one span, and a longer one never holds more.
  int span_windows = 2048;
};

struct ClipFeatures {
  double source_rate_hz = 0.0;
  int source_frames = 0;
  int analysed_frames = 0;  // at kAnalysisRateHz
  HumanoidMap map;
  BodyMetrics body;
  WindowFeatures windows;  // raw features
  // Centre pose per window; empty when assign_clusters was set.
  std::vector<PoseDescriptor> window_poses;
  // With assign_clusters: each window's cluster of `assigned_by`, the
  // clusters that assigned them; else empty and null.
  std::vector<int> window_clusters;
  const PoseClusters* assigned_by = nullptr;
  std::vector<PoseDescriptor> sampled_poses;  // every pose_stride-th frame

  // Window w's cluster of `clusters`: the assigned one when these assigned
  // it, else the nearest to its centre pose; -1 when neither is here (other
  // clusters assigned them and the poses were not kept, or no window w).
  int ClusterOf(const PoseClusters& clusters, int w) const;
};

Result<ClipFeatures> ExtractClipFeatures(const Clip& clip,
                                         const ClipExtractionOptions& options = {});

// The same features without the whole window matrix: its rows go to `sink`
// a span of options.span_windows at a time, in window order
// (ComputeWindowFeatureSpans), with the features made so far (all but
// windows.values, which stays empty; the centre frames, clusters and poses
// are all there). Each row equals ExtractClipFeatures' to the bit. The
// returned features have no windows.values.
using ClipRowsSink = std::function<Status(const ClipFeatures& features, int first_window,
                                          const Eigen::MatrixXd& rows)>;
Result<ClipFeatures> ExtractClipFeatureSpans(const Clip& clip, const ClipExtractionOptions& options,
                                             const ClipRowsSink& sink);

struct WindowPrediction {
  double time_s = 0.0;  // centre of the window, seconds from the clip start
  AffectPoint point;
  int cluster = 0;
};

struct ClipPrediction {
  AffectPoint point;  // the clip's emotion, in the unit disk
  // How far the clip's cues lie from every training clip's
  // (CueRidge::Novelty; about 1 inside the training data), and the
  // confidence it gives (ConfidenceFromNovelty). NaN and 0 for a model
  // without a cue ridge.
  double novelty = 0.0;
  double confidence = 0.0;
  std::vector<double> occupancy;  // share of windows per cluster, sums to 1
  std::vector<WindowPrediction> windows;
};

// `model` must be valid (ValidateModel) and `features` from
// ExtractClipFeatures; a clip always has at least one window. Errors:
// features with neither every window's pose nor clusters the model's
// assigned (ClipExtractionOptions::assign_clusters), or no window matrix.
Result<ClipPrediction> PredictClip(const Model& model, const ClipFeatures& features);

// PredictClip's arithmetic folded over the window rows a span at a time
// (ExtractClipFeatureSpans' sink), and what else analysis reads of every
// row: the clip's mean raw features and each cluster's sum of normalised
// rows. Spans must come in window order. One span of every window gives
// PredictClip's prediction to the bit; more spans give the same per-window
// points and clusters, and a clip mean that sums the spans' column sums
// (differing from one span's by rounding only). One builder per clip.
class ClipPredictionBuilder {
 public:
  // `model` as PredictClip's; it must outlive the builder.
  explicit ClipPredictionBuilder(const Model& model);

  // Windows [first_window, first_window + rows.rows()) of `features`, the
  // next in order. Errors: rows out of order, past the windows or not of
  // kNumDerivedFeatures columns, and a window without a cluster of the
  // model (ClipFeatures::ClusterOf), as PredictClip's.
  Status Add(const ClipFeatures& features, int first_window, const Eigen::MatrixXd& rows);
  // Once every window has been added. Errors: windows missing.
  Result<ClipPrediction> Finish(const ClipFeatures& features);

  // Valid after Finish: the mean raw features of the windows, and per
  // cluster the sum of its windows' normalised rows and their count.
  const Eigen::VectorXd& clip_mean() const { return clip_mean_; }
  const std::vector<Eigen::VectorXd>& cluster_sums() const { return cluster_sums_; }
  const std::vector<int>& cluster_counts() const { return cluster_counts_; }

 private:
  const Model* model_;
  ClipPrediction out_;
  std::vector<Eigen::VectorXd> cluster_sums_;
  std::vector<int> cluster_counts_;
  Eigen::VectorXd column_sums_;  // raw, over the windows added
  Eigen::VectorXd clip_mean_;
  double sum_v_ = 0.0, sum_a_ = 0.0;
  int added_ = 0;
};

// A clip's features and their prediction, with what ClipPredictionBuilder
// gives beside it.
struct PredictedFeatures {
  ClipFeatures features;  // clusters assigned; windows.values empty unless kept
  ClipPrediction prediction;
  Eigen::VectorXd clip_mean;                  // raw, over the windows
  std::vector<Eigen::VectorXd> cluster_sums;  // normalised rows, per cluster
  std::vector<int> cluster_counts;
};

// ExtractClipFeatureSpans and the prediction in one, as analysis runs them:
// the model's clusters are assigned as the poses are made
// (options.assign_clusters is set here), each span of rows goes to the
// prediction and then to `also` (when set). With `keep_rows` the whole
// matrix is made instead (ExtractClipFeatures, one span), and kept in
// features.windows.values for what reads every row (FeatureProbe of a
// model other than the cue ridge). Errors: the extraction's, the
// prediction's and `also`'s.
Result<PredictedFeatures> ExtractAndPredict(const Model& model, const Clip& clip,
                                            ClipExtractionOptions options, bool keep_rows,
                                            const ClipRowsSink& also = nullptr);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_CLIP_ANALYSIS_H_
