#include "engine/synthesis/rule_tracks.h"

#include <algorithm>
#include <string>
#include <utility>

#include "engine/common/span.h"
#include "engine/features/window_evaluator.h"

namespace circumplex {

Result<RuleTracks> RuleTracks::Create(const Clip& clip30, const HumanoidMap& map,
                                      const BodyMetrics& body, std::vector<int> window_begins,
                                      int window_frames, int span_keyframes) {
  const int n = clip30.num_frames();
  for (size_t k = 0; k < window_begins.size(); ++k) {
    const int begin = window_begins[k];
    if (begin < 0 || begin + window_frames > n || window_frames < 1 ||
        (k > 0 && begin < window_begins[k - 1])) {
      return InvalidArgumentError("rule tracks: keyframe " + std::to_string(k) +
                                  "'s window starts at frame " + std::to_string(begin) + " of a " +
                                  std::to_string(n) + "-frame clip");
    }
  }
  if (span_keyframes < 1) {
    return InvalidArgumentError("rule tracks: a span must hold at least one keyframe");
  }
  RuleTracks out;
  out.clip30_ = &clip30;
  out.map_ = map;
  out.body_ = body;
  out.window_frames_ = window_frames;
  out.span_keyframes_ = span_keyframes;
  if (window_begins.size() <= 2 * static_cast<size_t>(span_keyframes)) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(out.track_, BuildBodyTrack(clip30, map, body));
    CIRCUMPLEX_ASSIGN_OR_RETURN(out.rule_body_, MeasureRuleBody(clip30, map, body, out.track_));
    out.window_begins_ = std::move(window_begins);
    return out;
  }
  // One pass for what depends on every frame: the side axes and the body.
  SideAxesBuilder axes(n);
  RuleBodyMeter meter;
  CIRCUMPLEX_RETURN_IF_ERROR(ForEachTrackFrame(
      clip30, map, body, [&](int, Span<const Eigen::Vector3d>, const Eigen::Vector3d* parts) {
        axes.Add(parts);
        meter.Add(parts);
        return Status::Ok();
      }));
  out.side_axes_ = axes.Finish();
  CIRCUMPLEX_ASSIGN_OR_RETURN(out.rule_body_, meter.Finish(clip30, map, body));
  const std::vector<int> all = AllFeatureColumns();
  out.context_frames_ = WindowContextFrames(Span<const int>(all), clip30.frame_time_s());
  out.window_begins_ = std::move(window_begins);
  out.whole_ = false;
  return out;
}

Result<const BodyTrack*> RuleTracks::ForKeyframe(int k) {
  const int keyframes = static_cast<int>(window_begins_.size());
  if (k < 0 || k >= keyframes) {
    return InvalidArgumentError("rule tracks: no keyframe " + std::to_string(k) + " of " +
                                std::to_string(keyframes));
  }
  if (whole()) return &track_;
  const int span = k / span_keyframes_;
  if (span != span_) {
    const int first_keyframe = span * span_keyframes_;
    const int last_keyframe = std::min(keyframes, first_keyframe + span_keyframes_) - 1;
    const int n = clip30_->num_frames();
    const int first = std::max(0, window_begins_[first_keyframe] - context_frames_);
    const int end = std::min(n, window_begins_[last_keyframe] + window_frames_ + context_frames_);
    track_ = BodyTrack();  // the previous span's goes first
    CIRCUMPLEX_ASSIGN_OR_RETURN(
        track_, BuildBodyTrackSpan(*clip30_, map_, body_, Span<const Eigen::Vector2d>(side_axes_),
                                   first, end - first));
    span_ = span;
  }
  return &track_;
}

}  // namespace circumplex
