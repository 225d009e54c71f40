#include "engine/model/clip_span_analysis.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <utility>

#include "engine/features/body_track.h"
#include "engine/motion/humanoid.h"

namespace circumplex::clip_analysis_internal {
namespace {

// The second pass: by forward kinematics frame by frame, the pose of each
// window centre (or its cluster) and of every pose_stride-th frame, as the
// short path takes them from the world positions, and every frame's side
// axis. Returns the side axes.
Result<std::vector<Eigen::Vector2d>> PosesAndSideAxes(const Clip& analysed,
                                                      const ClipExtractionOptions& options,
                                                      const std::vector<int>& centers,
                                                      ClipFeatures* out) {
  const int n = analysed.num_frames();
  if (options.assign_clusters != nullptr) {
    out->assigned_by = options.assign_clusters;
    out->window_clusters.reserve(centers.size());
  } else {
    out->window_poses.reserve(centers.size());
  }
  const int stride = options.pose_stride;
  if (stride > 0) out->sampled_poses.reserve((static_cast<size_t>(n) + stride - 1) / stride);

  SideAxesBuilder axes(n);
  // The short path makes every centre's pose before any sampled one, so a
  // sampled pose's error waits for the centres, which report theirs first.
  Status sampled_error;
  size_t next_center = 0;
  CIRCUMPLEX_RETURN_IF_ERROR(ForEachTrackFrame(
      analysed, out->map, out->body,
      [&](int f, Span<const Eigen::Vector3d> frame, const Eigen::Vector3d* parts) -> Status {
        axes.Add(parts);
        for (; next_center < centers.size() && centers[next_center] == f; ++next_center) {
          CIRCUMPLEX_ASSIGN_OR_RETURN(PoseDescriptor pose,
                                      ComputePoseDescriptor(frame, out->map, out->body));
          if (out->assigned_by != nullptr) {
            out->window_clusters.push_back(AssignCluster(*out->assigned_by, pose));
          } else {
            out->window_poses.push_back(pose);
          }
        }
        if (stride > 0 && f % stride == 0 && sampled_error.ok()) {
          Result<PoseDescriptor> pose = ComputePoseDescriptor(frame, out->map, out->body);
          if (pose.ok()) {
            out->sampled_poses.push_back(std::move(pose).value());
          } else {
            sampled_error = pose.status().WithContext("frame " + std::to_string(f));
          }
        }
        return Status::Ok();
      }));
  if (next_center != centers.size()) return InternalError("window centre frames out of order");
  CIRCUMPLEX_RETURN_IF_ERROR(sampled_error);
  return axes.Finish();
}

}  // namespace

Status AnalyseSpanBySpan(const Clip& analysed, const ClipExtractionOptions& options,
                         const FeatureOptions& feature_options, const std::vector<int>& centers,
                         const ClipRowsSink& sink, ClipFeatures* out) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(out->body, MeasureBody(analysed, out->map));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::vector<Eigen::Vector2d> side_axes,
                              PosesAndSideAxes(analysed, options, centers, out));
  out->windows.center_frames = centers;
  BodyTrack span_track;
  return ComputeWindowFeatureSpans(
      analysed.num_frames(), analysed.frame_time_s(), feature_options, options.span_windows,
      [&](int first, int count) -> Result<const BodyTrack*> {
        span_track = BodyTrack();  // the previous span's goes first
        CIRCUMPLEX_ASSIGN_OR_RETURN(
            span_track, BuildBodyTrackSpan(analysed, out->map, out->body,
                                           Span<const Eigen::Vector2d>(side_axes), first, count));
        return &span_track;
      },
      [&](int first, const Eigen::MatrixXd& rows) { return sink(*out, first, rows); });
}

}  // namespace circumplex::clip_analysis_internal
