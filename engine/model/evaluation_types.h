// Leave-one-group-out figures, as stored in the bundle and printed by
// `circumplex-offline evaluate`.
//
// Separate from evaluation.h (which runs the cross validation) so model.h
// can hold the figures without depending on the trainer.
//
// "Neutral" labels (radius < kNeutralRadius, e.g. "normal" at the origin)
// have no meaningful quadrant or sign, so the overall quadrant and sign
// accuracies count only clips of non-neutral labels; the overall distance
// counts every clip.
#ifndef CIRCUMPLEX_ENGINE_MODEL_EVALUATION_TYPES_H_
#define CIRCUMPLEX_ENGINE_MODEL_EVALUATION_TYPES_H_

#include <string>
#include <vector>

#include "engine/model/emotion_space.h"

namespace circumplex {

struct EvaluationFigures {
  std::string label;  // empty for the overall row
  AffectPoint point;  // the labelled point (overall: zero)
  int num_clips = 0;
  AffectPoint mean_predicted;
  double mean_distance = 0.0;          // Euclidean, RCM units, [0, 2]
  double quadrant_accuracy = 0.0;      // [0, 1]
  double arousal_sign_accuracy = 0.0;  // [0, 1]
  double valence_sign_accuracy = 0.0;  // [0, 1]
  bool neutral = false;
};

struct EvaluationClip {
  std::string file;  // file name only
  std::string group;
  std::string label;
  AffectPoint predicted;
};

struct Evaluation {
  int num_folds = 0;
  std::vector<EvaluationFigures> labels;  // manifest label order
  EvaluationFigures overall;
  std::vector<EvaluationFigures> baseline_labels;  // predicts the training mean
  EvaluationFigures baseline_overall;
  std::vector<EvaluationClip> clips;  // manifest order
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_EVALUATION_TYPES_H_
