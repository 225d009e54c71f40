#include "engine/synthesis/motion_cues.h"

#include <cmath>
#include <cstdio>

namespace circumplex {
namespace {

double ColumnOf(const Eigen::VectorXd& mean_features, const char* name) {
  const int c = FindFeature(name);
  return c < 0 || c >= mean_features.size() ? 0.0 : mean_features[c];
}

// Whether `after` moved against `direction` (+1: must not fall, -1: must
// not rise) by more than the relative tolerance.
bool MovedAgainst(double before, double after, int direction, double tolerance) {
  const double slack = tolerance * std::fabs(before) + 1e-9;
  return (direction > 0 && after < before - slack) || (direction < 0 && after > before + slack);
}

std::string Describe(const char* cue, double before, double after, const char* unit,
                     const char* edit) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%s %.4f -> %.4f %s on a %s edit", cue, before, after, unit,
                edit);
  return buf;
}

}  // namespace

MotionCues MeasureMotionCues(const WindowFeatures& windows) {
  if (windows.values.rows() == 0) return MotionCues{};
  return MotionCuesOfMean(windows.values.colwise().mean().transpose());
}

MotionCues MotionCuesOfMean(const Eigen::VectorXd& mean_features) {
  MotionCues cues;
  cues.hand_speed = 0.5 * (ColumnOf(mean_features, "hand_speed_left.mean") +
                           ColumnOf(mean_features, "hand_speed_right.mean"));
  cues.root_speed = ColumnOf(mean_features, "pelvis_speed.mean");
  cues.torso_height = ColumnOf(mean_features, "torso_height.mean");
  return cues;
}

CueRequest RequestedCues(const AffectPoint& from, const AffectPoint& to, double dead_zone) {
  auto sign = [dead_zone](double d) { return d > dead_zone ? 1 : (d < -dead_zone ? -1 : 0); };
  return CueRequest{sign(to.arousal - from.arousal), sign(to.valence - from.valence)};
}

std::string ReversedCue(const MotionCues& before, const MotionCues& after,
                        const CueRequest& request, double tolerance) {
  const char* arousal_edit = request.arousal > 0 ? "higher-arousal" : "lower-arousal";
  if (MovedAgainst(before.hand_speed, after.hand_speed, request.arousal, tolerance)) {
    return Describe("hand speed", before.hand_speed, after.hand_speed, "body heights/s",
                    arousal_edit);
  }
  if (MovedAgainst(before.root_speed, after.root_speed, request.arousal, tolerance)) {
    return Describe("root speed", before.root_speed, after.root_speed, "body heights/s",
                    arousal_edit);
  }
  if (MovedAgainst(before.torso_height, after.torso_height, request.valence, tolerance)) {
    return Describe("torso height", before.torso_height, after.torso_height, "body heights",
                    request.valence > 0 ? "positive-valence" : "negative-valence");
  }
  return {};
}

}  // namespace circumplex
