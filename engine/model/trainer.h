// Training: manifest -> Model (ALGORITHM.md sections 2-5).
//
// 1. Extraction (ExtractTrainingSet): every clip goes through the shared
//    pipeline (clip_analysis.h) with the training window stride, collecting
//    raw window features, each window's centre pose and every
//    pose_stride-th pose. Clips are independent, so they are spread over
//    num_threads threads; each clip's result goes to its own slot and the
//    slots are read in manifest order, so the result never depends on
//    scheduling.
// 2. Fitting (FitModel), on any subset of the clips (all of them, or a
//    leave-one-group-out fold):
//    - normalisation ranges from the subset's windows;
//    - pose clusters from the collected poses; every window then belongs to
//      the nearest medoid of its centre pose (exactly what analysis does);
//    - per cluster (and once globally, over all windows): a clip's value is
//      the mean of its windows in the cluster, f(p, e) the mean of those
//      over the clips of group p and emotion e, and an emotion's centre the
//      mean of f(p, e) over groups (so a group with two clips per emotion
//      does not count double). Selection (feature_selection.h) runs on the
//      f(p, e) table; PCA and the RBF regression are fitted on the selected
//      columns of the cluster's windows (or per-clip means, FitTarget), with
//      the emotion centres as RBF centres. A cluster with fewer than
//      min_cluster_clips clips, or with fewer than two emotions, defers to
//      the global model.
// 3. Evaluation (evaluation.h) refits on each fold; the folds and the final
//    fit run in parallel, each into its own slot.
//
// Nothing depends on time, thread count or absolute paths, so the same
// manifest and options give the same Model and byte-identical bundles.
#ifndef CIRCUMPLEX_ENGINE_MODEL_TRAINER_H_
#define CIRCUMPLEX_ENGINE_MODEL_TRAINER_H_

#include <string>
#include <vector>

#include "engine/common/status.h"
#include "engine/model/clip_analysis.h"
#include "engine/model/manifest.h"
#include "engine/model/model.h"

namespace circumplex {

struct TrainingClip {
  int entry = 0;  // index into Manifest::entries
  int group = 0;  // index into Manifest::groups
  int label = 0;  // index into Manifest::labels
  AffectPoint target;
  ClipFeatures features;  // at the training window stride
};

struct TrainingSet {
  Manifest manifest;
  std::vector<TrainingClip> clips;  // manifest order
  std::string clips_hash;           // FormatHash over the clips' bytes
};

// Reads and extracts every clip of the manifest, each given `overrides` (the
// humanoid map fixes for the whole set). Errors name the clip:
// "<path>: <reason>" (BVH errors already carry the path and line).
Result<TrainingSet> ExtractTrainingSet(const Manifest& manifest, const TrainingOptions& options,
                                       const HumanoidOverrides& overrides = {});

// Fits a model on the clips at `clip_indices` (into set.clips, any order;
// they are used in increasing order). No evaluation.
Result<Model> FitModel(const TrainingSet& set, const std::vector<int>& clip_indices,
                       const TrainingOptions& options);

// Fits on every clip and, when options.evaluate, runs leave-one-group-out
// and stores its figures.
Result<Model> TrainModel(const TrainingSet& set, const TrainingOptions& options);

// ExtractTrainingSet followed by TrainModel.
Result<Model> TrainModel(const Manifest& manifest, const TrainingOptions& options);

// Threads to use for `options` (hardware concurrency when 0, at least 1).
int TrainingThreads(const TrainingOptions& options);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_TRAINER_H_
