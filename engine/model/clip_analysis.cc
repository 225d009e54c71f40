#include "engine/model/clip_analysis.h"

#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "engine/features/body_track.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/resample.h"

namespace circumplex {

Result<ClipFeatures> ExtractClipFeatures(const Clip& clip, const ClipExtractionOptions& options) {
  if (options.window_stride < 1 || options.pose_stride < 0) {
    return InvalidArgumentError("window stride must be >= 1 and pose stride >= 0");
  }
  ClipFeatures out;
  out.source_rate_hz = clip.frame_rate_hz();
  out.source_frames = clip.num_frames();
  CIRCUMPLEX_ASSIGN_OR_RETURN(out.map, MapHumanoid(clip.skeleton()));

  // Bandai-Namco clips already run at 30 Hz (their "Frame Time 0.0333333"
  // is 30.00003 Hz): analyse them in place rather than through a copy that
  // would drop the last frame to rounding.
  std::optional<Clip> resampled;
  const Clip* analysed = &clip;
  if (std::fabs(clip.frame_rate_hz() - kAnalysisRateHz) > 1e-3 * kAnalysisRateHz) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(resampled, ResampleClip(clip, kAnalysisRateHz));
    analysed = &*resampled;
  }
  out.analysed_frames = analysed->num_frames();
  if (out.analysed_frames < kMinFeatureFrames) {
    return InvalidArgumentError("clip has " + std::to_string(out.analysed_frames) +
                                " frames at 30 Hz, at least " + std::to_string(kMinFeatureFrames) +
                                " needed");
  }

  // What needs the world positions (the body, its track, the poses) takes
  // them first. They and the track (each about half the decoded clip) are
  // allocated one after the other and released together once the per-frame
  // series are made, just before the window matrix (about the decoded
  // size), which then reuses their memory rather than adding to the peak.
  // The centre frames come first, so nothing small lies between the two.
  FeatureOptions feature_options;
  feature_options.window_stride = options.window_stride;
  const std::vector<int> centers = WindowCenterFrames(out.analysed_frames, feature_options);
  if (centers.empty()) return InternalError("feature extraction gave no windows");
  std::vector<Eigen::Vector3d> world = WorldPositions(*analysed);
  CIRCUMPLEX_ASSIGN_OR_RETURN(out.body, MeasureBody(*analysed, out.map, world));
  CIRCUMPLEX_ASSIGN_OR_RETURN(BodyTrack track, BuildBodyTrack(*analysed, out.map, out.body,
                                                              Span<const Eigen::Vector3d>(world)));

  const int num_joints = analysed->num_joints();
  const Span<const Eigen::Vector3d> all(world);
  // Assigned, a window keeps its cluster only.
  if (options.assign_clusters != nullptr) {
    out.assigned_by = options.assign_clusters;
    out.window_clusters.reserve(centers.size());
  } else {
    out.window_poses.reserve(centers.size());
  }
  for (const int frame : centers) {
    if (frame < 0 || frame >= out.analysed_frames) {
      return InternalError("window centre frame " + std::to_string(frame) + " out of range");
    }
    CIRCUMPLEX_ASSIGN_OR_RETURN(
        PoseDescriptor pose,
        ComputePoseDescriptor(all.subspan(static_cast<size_t>(frame) * num_joints, num_joints),
                              out.map, out.body));
    if (out.assigned_by != nullptr) {
      out.window_clusters.push_back(AssignCluster(*out.assigned_by, pose));
    } else {
      out.window_poses.push_back(pose);
    }
  }
  if (options.pose_stride > 0) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(
        out.sampled_poses,
        ComputePoseDescriptors(all, num_joints, out.map, out.body, options.pose_stride));
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      out.windows, ComputeWindowFeatures(std::move(track), feature_options,
                                         [&world] { world = std::vector<Eigen::Vector3d>(); }));
  if (out.windows.center_frames != centers) {
    return InternalError("window centre frames differ from the poses'");
  }
  return out;
}

int ClipFeatures::ClusterOf(const PoseClusters& clusters, int w) const {
  if (assigned_by == &clusters) return window_clusters[w];
  return AssignCluster(clusters, window_poses[w]);
}

ClipPrediction PredictClip(const Model& model, const ClipFeatures& features) {
  const int num_clusters = model.clusters.num_clusters();
  const int num_windows = features.windows.num_windows();

  ClipPrediction out;
  out.occupancy.assign(num_clusters, 0.0);
  out.windows.resize(num_windows);
  std::vector<Eigen::VectorXd> cluster_sums(num_clusters,
                                            Eigen::VectorXd::Zero(features.windows.values.cols()));
  std::vector<int> cluster_counts(num_clusters, 0);
  double sum_v = 0.0, sum_a = 0.0;
  const bool cue_ridge = model.options.predictor == Predictor::kCueRidge;
  for (int w = 0; w < num_windows; ++w) {
    const int c = features.ClusterOf(model.clusters, w);
    // Row by row rather than one normalised copy of the whole matrix: a big
    // temporary per call costs page faults that dwarf the arithmetic.
    const Eigen::VectorXd row =
        model.normalization.ApplyRow(features.windows.values.row(w).transpose());
    WindowPrediction& wp = out.windows[w];
    wp.time_s = features.windows.center_frames[w] / kAnalysisRateHz;
    wp.cluster = c;
    wp.point = cue_ridge ? model.cue_ridge.Predict(features.windows.values.row(w).transpose())
                         : model.ModelForCluster(c).Predict(row, model.options.predictor);
    sum_v += wp.point.valence;
    sum_a += wp.point.arousal;
    cluster_sums[c] += row;
    ++cluster_counts[c];
  }
  for (int c = 0; c < num_clusters; ++c) {
    out.occupancy[c] = static_cast<double>(cluster_counts[c]) / num_windows;
  }

  if (!model.cue_ridge.empty()) {
    const Eigen::VectorXd clip_mean = features.windows.values.colwise().mean().transpose();
    out.novelty = model.cue_ridge.Novelty(clip_mean);
    out.confidence = ConfidenceFromNovelty(out.novelty);
    if (cue_ridge) {
      out.point = model.cue_ridge.Predict(clip_mean);
      return out;
    }
  } else {
    out.novelty = std::numeric_limits<double>::quiet_NaN();
  }
  if (model.options.fit_target == FitTarget::kClipMeans) {
    AffectPoint p;
    for (int c = 0; c < num_clusters; ++c) {
      if (cluster_counts[c] == 0) continue;
      const AffectPoint pc = model.ModelForCluster(c).Predict(cluster_sums[c] / cluster_counts[c],
                                                              model.options.predictor);
      p.valence += out.occupancy[c] * pc.valence;
      p.arousal += out.occupancy[c] * pc.arousal;
    }
    out.point = ClampToDisk(p);
  } else {
    out.point = ClampToDisk(AffectPoint{sum_v / num_windows, sum_a / num_windows});
  }
  return out;
}

}  // namespace circumplex
