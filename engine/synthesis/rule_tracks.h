// The body track the rules read: a short clip's whole, a long clip's a few
// keyframes at a time.
//
// The spatial rules read each keyframe's window of the pass's 30 Hz clip,
// the tempo rule the same window with a few frames of context
// (WindowContextFrames), and MeasureGoalMoves the keyframe's frame, all in
// keyframe order. A whole clip's track is about 0.45x its decoded values,
// and it is alive while the pass's input and its analysis are: the rules
// are a long edit's peak. So a clip of more than two spans of keyframes
// (kRuleSpanKeyframes each) holds one span's track at a time, made by
// forward kinematics of the frames its keyframes' windows read
// (BuildBodyTrackSpan) whenever a keyframe outside it is asked for. The
// side axes (which carry from frame to frame) and the rule body come from
// one pass over the clip first. Every value the rules read is the whole
// track's to the bit; what it costs is three more passes of forward
// kinematics (the spatial rules, the tempo and the goal moves each sweep
// the spans once), which a short clip does not pay.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_RULE_TRACKS_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_RULE_TRACKS_H_

#include <Eigen/Core>
#include <vector>

#include "engine/common/status.h"
#include "engine/features/body_track.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"
#include "engine/synthesis/rules.h"

namespace circumplex {

// Keyframes per span of a long clip's rule track (about 2,560 frames at
// the default stride, 1.2 MB of track).
inline constexpr int kRuleSpanKeyframes = 512;

class RuleTracks final {
 public:
  // The tracks of `clip30` (the clip the features saw) for keyframes whose
  // windows start at `window_begins` (in keyframe order, non-decreasing)
  // and last `window_frames` frames, and its rule body (MeasureRuleBody).
  // Errors as BuildBodyTrack's and MeasureRuleBody's, and for windows
  // outside the clip.
  static Result<RuleTracks> Create(const Clip& clip30, const HumanoidMap& map,
                                   const BodyMetrics& body, std::vector<int> window_begins,
                                   int window_frames, int span_keyframes = kRuleSpanKeyframes);

  RuleTracks(RuleTracks&&) = default;
  RuleTracks& operator=(RuleTracks&&) = default;

  const RuleBody& rule_body() const { return rule_body_; }
  // Whether the whole clip's track is held (a clip of up to two spans).
  bool whole() const { return whole_; }
  // A track holding keyframe k's window and its context frames: the whole
  // one, or the span's of k, made when k lies outside the span held.
  Result<const BodyTrack*> ForKeyframe(int k);
  // ForKeyframe for SolveTempoRule.
  RuleTrackSource Source() {
    return [this](int k) { return ForKeyframe(k); };
  }

 private:
  RuleTracks() = default;

  const Clip* clip30_ = nullptr;
  HumanoidMap map_;
  BodyMetrics body_;
  std::vector<int> window_begins_;
  int window_frames_ = 0;
  int span_keyframes_ = 0;
  int context_frames_ = 0;                  // the most any feature column reads
  std::vector<Eigen::Vector2d> side_axes_;  // a long clip's, every frame's
  RuleBody rule_body_;
  bool whole_ = true;
  BodyTrack track_;  // the whole track, or span span_'s
  int span_ = -1;    // -1: none held yet
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_RULE_TRACKS_H_
