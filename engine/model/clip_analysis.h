// The analysis pipeline shared by training and analysis, written once so the
// two cannot drift apart.
//
//   clip -> MapHumanoid -> ResampleClip(30 Hz) -> ComputeWorldPositions
//        -> MeasureBody -> ComputeWindowFeatures (raw, 121 per window)
//        -> pose descriptor of each window's centre frame
//
// ExtractClipFeatures does that part; it needs no model (analysis passes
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
  // it, else the nearest to its centre pose (the features must then hold
  // the poses).
  int ClusterOf(const PoseClusters& clusters, int w) const;
};

Result<ClipFeatures> ExtractClipFeatures(const Clip& clip,
                                         const ClipExtractionOptions& options = {});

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
// ExtractClipFeatures, with either every window's pose or clusters the
// model's assigned (ClipExtractionOptions::assign_clusters); a clip always
// has at least one window.
ClipPrediction PredictClip(const Model& model, const ClipFeatures& features);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_CLIP_ANALYSIS_H_
