#include "engine/model/analyzer.h"

namespace circumplex {

Status AnalyzeOptions::Validate(const OptionNamer& name) const {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckIn(NameOption(name, "AnalyzeOptions", "window_stride"),
                                     window_stride, kWindowStrideLimits));
  return CheckIn(NameOption(name, "AnalyzeOptions", "explain_features"), explain_features,
                 kExplainFeaturesLimits);
}

Result<AnalysisReport> AnalyzeClip(const Model& model, const Clip& clip,
                                   const AnalyzeOptions& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  ClipExtractionOptions extraction;
  extraction.window_stride = options.window_stride;
  // The rows are predicted a span at a time, never held whole, unless an
  // explanation reads every row (a model other than the cue ridge).
  const bool explain = options.explain_features > 0;
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      PredictedFeatures predicted,
      ExtractAndPredict(model, clip, extraction,
                        /*keep_rows=*/explain && model.options.predictor != Predictor::kCueRidge));
  const ClipFeatures& features = predicted.features;
  ClipPrediction& prediction = predicted.prediction;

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
  if (explain) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(const FeatureProbe probe,
                                FeatureProbe::Create(model, features, predicted.clip_mean));
    CIRCUMPLEX_ASSIGN_OR_RETURN(report.attribution,
                                AttributeClip(model, probe, options.explain_features));
  }
  return report;
}

}  // namespace circumplex
