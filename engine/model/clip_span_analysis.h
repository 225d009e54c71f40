// Internal: the analysis of a clip longer than one span of windows, which
// never holds the whole clip's world positions or body track.
//
// ExtractClipFeatureSpans of a short clip computes the world positions once
// and takes the body, the poses and the track from them. For a long clip
// those two buffers would be the analysis' peak (each about half the
// decoded clip), so it goes through the clip's frames by forward
// kinematics three times instead: once for the body (MeasureBody without
// positions), once for the window centres' poses and every frame's side
// axis (the track's only state that depends on all earlier frames), and
// once a span at a time for that span's track (BuildBodyTrackSpan). What
// it holds for the whole clip is the side axes (16 bytes a frame) and a
// cluster or pose per window. Every value is the short path's to the bit.
#ifndef CIRCUMPLEX_ENGINE_MODEL_CLIP_SPAN_ANALYSIS_H_
#define CIRCUMPLEX_ENGINE_MODEL_CLIP_SPAN_ANALYSIS_H_

#include <vector>

#include "engine/common/status.h"
#include "engine/features/features.h"
#include "engine/model/clip_analysis.h"
#include "engine/motion/clip.h"

namespace circumplex::clip_analysis_internal {

// The body, poses (or clusters) and rows of `analysed` (the clip at
// kAnalysisRateHz) into *out, whose map and frame counts are set; `centers`
// are its windows' centre frames (WindowCenterFrames of feature_options).
// The rows go to `sink` a span of options.span_windows at a time.
Status AnalyseSpanBySpan(const Clip& analysed, const ClipExtractionOptions& options,
                         const FeatureOptions& feature_options, const std::vector<int>& centers,
                         const ClipRowsSink& sink, ClipFeatures* out);

}  // namespace circumplex::clip_analysis_internal

#endif  // CIRCUMPLEX_ENGINE_MODEL_CLIP_SPAN_ANALYSIS_H_
