// Leave-one-group-out cross validation (ALGORITHM.md section 5).
//
// For each group g, a model is fitted (FitModel) on the clips of every other
// group, with the same options, and each clip of g is predicted with
// PredictClip, as `analyze` would. The baseline predicts, for every held-out
// clip, the mean labelled point of that fold's training clips: a model that
// learned nothing from motion scores exactly this, so the model must beat
// it. Figures are per label and overall; see evaluation_types.h for how
// neutral labels are counted.
#ifndef CIRCUMPLEX_ENGINE_MODEL_EVALUATION_H_
#define CIRCUMPLEX_ENGINE_MODEL_EVALUATION_H_

#include <vector>

#include "engine/common/status.h"
#include "engine/model/evaluation_types.h"
#include "engine/model/trainer.h"

namespace circumplex {

struct FoldResult {
  int group = 0;                       // held out
  std::vector<int> clips;              // held-out indices into set.clips
  std::vector<AffectPoint> predicted;  // per held-out clip
  AffectPoint baseline;                // training folds' mean point
};

// Fits without group `group` and predicts its clips.
Result<FoldResult> RunFold(const TrainingSet& set, int group, const TrainingOptions& options);

// Per-label and overall figures of the folds' predictions (one fold per
// group, any order).
Evaluation SummarizeFolds(const TrainingSet& set, const std::vector<FoldResult>& folds);

// Every fold, in parallel over TrainingThreads(options) threads.
Result<Evaluation> EvaluateLeaveOneGroupOut(const TrainingSet& set, const TrainingOptions& options);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_EVALUATION_H_
