#include "engine/model/clip_analysis.h"

#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "engine/features/body_track.h"
#include "engine/model/clip_span_analysis.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/resample.h"

namespace circumplex {

namespace {

// ExtractClipFeatures with the window matrix whole (sink null, into
// out.windows.values) or a span at a time to `sink`.
Result<ClipFeatures> Extract(const Clip& clip, const ClipExtractionOptions& options,
                             const ClipRowsSink* sink) {
  if (options.window_stride < 1 || options.pose_stride < 0 || options.span_windows < 1) {
    return InvalidArgumentError(
        "window stride must be >= 1, pose stride >= 0 and span windows >= 1");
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

  FeatureOptions feature_options;
  feature_options.window_stride = options.window_stride;
  const std::vector<int> centers = WindowCenterFrames(out.analysed_frames, feature_options);
  if (centers.empty()) return InternalError("feature extraction gave no windows");
  for (const int frame : centers) {
    if (frame < 0 || frame >= out.analysed_frames) {
      return InternalError("window centre frame " + std::to_string(frame) + " out of range");
    }
  }
  // A clip longer than one span holds neither its world positions nor its
  // track whole (each about half the decoded clip): it is gone through by
  // forward kinematics three times (clip_span_analysis.h), the same
  // arithmetic, so the same values.
  if (sink != nullptr && centers.size() > static_cast<size_t>(options.span_windows)) {
    CIRCUMPLEX_RETURN_IF_ERROR(clip_analysis_internal::AnalyseSpanBySpan(
        *analysed, options, feature_options, centers, *sink, &out));
    return out;
  }

  // A clip of one span takes the body, its track and the poses from the
  // world positions, one pass of forward kinematics. They and the track
  // (each about half the decoded clip) are allocated one after the other.
  // For a whole matrix (about the decoded size) both are released together
  // once the per-frame series are made, just before the matrix, which then
  // reuses their memory rather than adding to the peak. The centre frames
  // come first, so nothing small lies between the two.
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
  const auto release = [&world] { world = std::vector<Eigen::Vector3d>(); };
  if (sink == nullptr) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(out.windows,
                                ComputeWindowFeatures(std::move(track), feature_options, release));
    if (out.windows.center_frames != centers) {
      return InternalError("window centre frames differ from the poses'");
    }
    return out;
  }
  out.windows.center_frames = centers;
  release();
  CIRCUMPLEX_RETURN_IF_ERROR(ComputeWindowFeatureSpans(
      std::move(track), feature_options, options.span_windows,
      [&](int first, const Eigen::MatrixXd& rows) { return (*sink)(out, first, rows); }));
  return out;
}

}  // namespace

Result<ClipFeatures> ExtractClipFeatures(const Clip& clip, const ClipExtractionOptions& options) {
  return Extract(clip, options, nullptr);
}

Result<ClipFeatures> ExtractClipFeatureSpans(const Clip& clip, const ClipExtractionOptions& options,
                                             const ClipRowsSink& sink) {
  return Extract(clip, options, &sink);
}

int ClipFeatures::ClusterOf(const PoseClusters& clusters, int w) const {
  if (w < 0) return -1;
  const size_t i = static_cast<size_t>(w);
  if (assigned_by == &clusters) return i < window_clusters.size() ? window_clusters[i] : -1;
  return i < window_poses.size() ? AssignCluster(clusters, window_poses[i]) : -1;
}

ClipPredictionBuilder::ClipPredictionBuilder(const Model& model) : model_(&model) {
  const int num_clusters = model.clusters.num_clusters();
  out_.occupancy.assign(num_clusters, 0.0);
  cluster_sums_.assign(num_clusters, Eigen::VectorXd::Zero(kNumDerivedFeatures));
  cluster_counts_.assign(num_clusters, 0);
}

Status ClipPredictionBuilder::Add(const ClipFeatures& features, int first_window,
                                  const Eigen::MatrixXd& rows) {
  const Model& model = *model_;
  const bool cue_ridge = model.options.predictor == Predictor::kCueRidge;
  const int num_windows = features.windows.num_windows();
  if (first_window != added_ || rows.rows() > num_windows - first_window ||
      rows.cols() != kNumDerivedFeatures) {
    return InvalidArgumentError(
        "clip prediction: rows for windows " + std::to_string(first_window) + " to " +
        std::to_string(first_window + rows.rows() - 1) + " (" + std::to_string(rows.cols()) +
        " features) after " + std::to_string(added_) + " of " + std::to_string(num_windows) +
        " windows");
  }
  out_.windows.resize(num_windows);
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    const int w = first_window + static_cast<int>(r);
    const int c = features.ClusterOf(model.clusters, w);
    if (c < 0) {
      return InvalidArgumentError(
          "clip prediction: window " + std::to_string(w) +
          " has no cluster of this model (another model's clusters assigned them, and the "
          "poses were not kept)");
    }
    // Row by row rather than one normalised copy of the whole matrix: a big
    // temporary per call costs page faults that dwarf the arithmetic.
    const Eigen::VectorXd row = model.normalization.ApplyRow(rows.row(r).transpose());
    WindowPrediction& wp = out_.windows[w];
    wp.time_s = features.windows.center_frames[w] / kAnalysisRateHz;
    wp.cluster = c;
    wp.point = cue_ridge ? model.cue_ridge.Predict(rows.row(r).transpose())
                         : model.ModelForCluster(c).Predict(row, model.options.predictor);
    sum_v_ += wp.point.valence;
    sum_a_ += wp.point.arousal;
    cluster_sums_[c] += row;
    ++cluster_counts_[c];
  }
  // The first span's sums are taken as they are, so that one span of every
  // window gives colwise().mean()'s values exactly.
  if (added_ == 0) {
    column_sums_ = rows.colwise().sum().transpose();
  } else {
    column_sums_ += rows.colwise().sum().transpose();
  }
  added_ += static_cast<int>(rows.rows());
  return Status::Ok();
}

Result<ClipPrediction> ClipPredictionBuilder::Finish(const ClipFeatures& features) {
  const Model& model = *model_;
  const int num_clusters = model.clusters.num_clusters();
  const int num_windows = features.windows.num_windows();
  if (num_windows < 1 || added_ != num_windows) {
    return InvalidArgumentError("clip prediction: " + std::to_string(added_) + " of " +
                                std::to_string(num_windows) + " windows given");
  }
  ClipPrediction out = std::move(out_);
  out_ = ClipPrediction();
  for (int c = 0; c < num_clusters; ++c) {
    out.occupancy[c] = static_cast<double>(cluster_counts_[c]) / num_windows;
  }
  clip_mean_ = column_sums_ / static_cast<double>(num_windows);

  if (!model.cue_ridge.empty()) {
    out.novelty = model.cue_ridge.Novelty(clip_mean_);
    out.confidence = ConfidenceFromNovelty(out.novelty);
    if (model.options.predictor == Predictor::kCueRidge) {
      out.point = model.cue_ridge.Predict(clip_mean_);
      return out;
    }
  } else {
    out.novelty = std::numeric_limits<double>::quiet_NaN();
  }
  if (model.options.fit_target == FitTarget::kClipMeans) {
    AffectPoint p;
    for (int c = 0; c < num_clusters; ++c) {
      if (cluster_counts_[c] == 0) continue;
      const AffectPoint pc = model.ModelForCluster(c).Predict(cluster_sums_[c] / cluster_counts_[c],
                                                              model.options.predictor);
      p.valence += out.occupancy[c] * pc.valence;
      p.arousal += out.occupancy[c] * pc.arousal;
    }
    out.point = ClampToDisk(p);
  } else {
    out.point = ClampToDisk(AffectPoint{sum_v_ / num_windows, sum_a_ / num_windows});
  }
  return out;
}

Result<PredictedFeatures> ExtractAndPredict(const Model& model, const Clip& clip,
                                            ClipExtractionOptions options, bool keep_rows,
                                            const ClipRowsSink& also) {
  options.assign_clusters = &model.clusters;
  ClipPredictionBuilder builder(model);
  const auto take = [&](const ClipFeatures& f, int first, const Eigen::MatrixXd& rows) {
    CIRCUMPLEX_RETURN_IF_ERROR(builder.Add(f, first, rows));
    return also ? also(f, first, rows) : Status::Ok();
  };
  PredictedFeatures out;
  if (keep_rows) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(out.features, ExtractClipFeatures(clip, options));
    CIRCUMPLEX_RETURN_IF_ERROR(take(out.features, 0, out.features.windows.values));
  } else {
    CIRCUMPLEX_ASSIGN_OR_RETURN(out.features, ExtractClipFeatureSpans(clip, options, take));
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(out.prediction, builder.Finish(out.features));
  out.clip_mean = builder.clip_mean();
  out.cluster_sums = builder.cluster_sums();
  out.cluster_counts = builder.cluster_counts();
  return out;
}

Result<ClipPrediction> PredictClip(const Model& model, const ClipFeatures& features) {
  ClipPredictionBuilder builder(model);
  CIRCUMPLEX_RETURN_IF_ERROR(builder.Add(features, 0, features.windows.values));
  return builder.Finish(features);
}

}  // namespace circumplex
