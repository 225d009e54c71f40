#include "engine/model/analyzer.h"

namespace circumplex {

Status AnalyzeOptions::Validate(const OptionNamer& name) const {
  return CheckIn(NameOption(name, "AnalyzeOptions", "window_stride"), window_stride,
                 kWindowStrideLimits);
}

Result<AnalysisReport> AnalyzeClip(const Model& model, const Clip& clip,
                                   const AnalyzeOptions& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  ClipExtractionOptions extraction;
  extraction.window_stride = options.window_stride;
  extraction.assign_clusters = &model.clusters;
  // The rows are predicted a span at a time, never held whole.
  ClipPredictionBuilder builder(model);
  CIRCUMPLEX_ASSIGN_OR_RETURN(const ClipFeatures features,
                              ExtractClipFeatureSpans(clip, extraction,
                                                      [&builder](const ClipFeatures& f, int first,
                                                                 const Eigen::MatrixXd& rows) {
                                                        return builder.Add(f, first, rows);
                                                      }));
  CIRCUMPLEX_ASSIGN_OR_RETURN(ClipPrediction prediction, builder.Finish(features));

  AnalysisReport report;
  report.point = prediction.point;
  report.quadrant = QuadrantOf(prediction.point);
  report.nearest_word = DescribeAffect(prediction.point);
  report.novelty = prediction.novelty;
  report.confidence = prediction.confidence;
  report.cluster_occupancy = std::move(prediction.occupancy);
  report.timeline = std::move(prediction.windows);
  report.source_rate_hz = features.source_rate_hz;
  report.source_frames = features.source_frames;
  report.analysed_frames = features.analysed_frames;
  report.duration_s = clip.duration_s();
  report.body = features.body;
  return report;
}

}  // namespace circumplex
