// Offline analysis of one clip: where its motion sits in the circumplex.
//
// AnalyzeClip runs the shared pipeline (clip_analysis.h) with a window at
// every frame (window_stride 1 by default, so the timeline is as fine as
// the 30 Hz analysis rate) and describes the result: the clip's point, its
// quadrant, the nearest of Russell's emotion words (built into the engine,
// emotion_space.h; "neutral" near the origin), how the clip's windows spread
// over the model's pose clusters, and the per-window timeline. Any source
// works: the clip is mapped, resampled to 30 Hz and measured in body
// heights first, so skeleton, rate and units do not matter.
#ifndef CIRCUMPLEX_ENGINE_MODEL_ANALYZER_H_
#define CIRCUMPLEX_ENGINE_MODEL_ANALYZER_H_

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/common/interval.h"
#include "engine/common/status.h"
#include "engine/model/clip_analysis.h"
#include "engine/model/emotion_space.h"
#include "engine/model/feature_attribution.h"
#include "engine/model/model.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"

namespace circumplex {

// The limit of AnalyzeOptions::window_stride, defined once (the server and
// the CLIs name their own field or flag in the error).
inline constexpr Interval<int> kWindowStrideLimits{1, 1000};
// And of AnalyzeOptions::explain_features.
inline constexpr Interval<int> kExplainFeaturesLimits{0, kNumDerivedFeatures};

struct AnalyzeOptions {
  int window_stride = 1;  // 30 Hz frames between timeline windows
  // > 0: also say which features put the clip where it is, this many of
  // those that move its point most (AttributeClip), from the same windows
  // as the point (AnalysisReport::attribution).
  int explain_features = 0;

  // An error names the option as `name` maps its field ("window_stride");
  // by default "AnalyzeOptions.window_stride".
  Status Validate(const OptionNamer& name = {}) const;
};

struct AnalysisReport {
  AffectPoint point;  // in the unit disk
  Quadrant quadrant = Quadrant::kIntensePleasant;
  std::string nearest_word;  // DescribeAffect: a Russell word or "neutral"
  // How unlike the training clips the input is (about 1 inside the
  // training data; ClipPrediction::novelty) and the confidence it gives,
  // (0, 1]. NaN and 0 for a bundle without a cue ridge.
  double novelty = 0.0;
  double confidence = 0.0;
  std::vector<double> cluster_occupancy;   // per model cluster, sums to 1
  std::vector<WindowPrediction> timeline;  // one per window, in time order
  // About the input.
  double source_rate_hz = 0.0;
  int source_frames = 0;
  int analysed_frames = 0;  // at 30 Hz
  double duration_s = 0.0;
  BodyMetrics body;  // detected unit, up axis, height
  // With AnalyzeOptions::explain_features; its point is `point`.
  std::optional<ClipAttribution> attribution;
};

// `model` must come from LoadBundle or FitModel (validated).
Result<AnalysisReport> AnalyzeClip(const Model& model, const Clip& clip,
                                   const AnalyzeOptions& options = {});

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_ANALYZER_H_
