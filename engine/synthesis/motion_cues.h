// Kinematic cues of emotion that an edit must move the requested way,
// whatever the emotion model says (ALGORITHM.md section 9; Wallbott 1998,
// Roether et al. 2009): higher arousal is faster movement of the hands and
// the body, lower arousal slower; positive valence is a more upright torso
// (head and chest raised), negative valence a lower one.
//
// The stylizer's closed loop optimises the analyser; if the analyser is
// wrong on a clip it has never seen, the loop follows it the wrong way. The
// cue check is the independent guard: a pass whose output moves a cue
// against the request is rejected (stylize.h), and the tests judge edits by
// it too.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_MOTION_CUES_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_MOTION_CUES_H_

#include <string>

#include "engine/features/features.h"
#include "engine/model/emotion_space.h"

namespace circumplex {

// Means over a clip's analysis windows of raw features (body heights,
// seconds): what the cue check compares.
struct MotionCues {
  double hand_speed = 0.0;    // mean of both hands' mean speeds, body heights / s
  double root_speed = 0.0;    // pelvis mean speed, body heights / s
  double torso_height = 0.0;  // pelvis-to-head distance, body heights
};

MotionCues MeasureMotionCues(const WindowFeatures& windows);
// The same from the windows' mean raw features (kNumDerivedFeatures
// values, ClipPredictionBuilder::clip_mean), the values MeasureMotionCues
// averages.
MotionCues MotionCuesOfMean(const Eigen::VectorXd& mean_features);

// Which way an edit from `from` towards `to` asks each axis to go: +1, -1,
// or 0 when the two differ by less than `dead_zone` on that axis.
struct CueRequest {
  int arousal = 0;
  int valence = 0;
};
CueRequest RequestedCues(const AffectPoint& from, const AffectPoint& to, double dead_zone = 0.05);

// Relative slack before a cue counts as moved the wrong way (numerical
// noise and incidental changes well under what a viewer sees).
constexpr double kCueTolerance = 0.01;

// Empty when `after` moves no cue against `request` relative to `before`;
// otherwise names the first cue that went the wrong way, with its values
// ("hand speed 0.412 -> 0.436 body heights/s on a lower-arousal edit").
// Arousal: hand and root speeds; valence: torso height.
std::string ReversedCue(const MotionCues& before, const MotionCues& after,
                        const CueRequest& request, double tolerance = kCueTolerance);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_MOTION_CUES_H_
