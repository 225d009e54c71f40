#include "engine/model/evaluation.h"

#include <cmath>
#include <filesystem>
#include <optional>

#include "engine/model/emotion_space.h"
#include "engine/model/parallel_for.h"

namespace circumplex {
namespace {

// Accumulates the figures of a set of (prediction, label) pairs.
struct FigureAccumulator {
  int n = 0;
  int sign_n = 0;  // pairs counted for quadrant and sign accuracy
  double sum_v = 0.0, sum_a = 0.0, sum_distance = 0.0;
  int quadrant_hits = 0, arousal_hits = 0, valence_hits = 0;

  void Add(const AffectPoint& predicted, const AffectPoint& label, bool count_signs) {
    ++n;
    sum_v += predicted.valence;
    sum_a += predicted.arousal;
    sum_distance += Distance(predicted, label);
    if (!count_signs) return;
    ++sign_n;
    quadrant_hits += QuadrantOf(predicted) == QuadrantOf(label);
    arousal_hits += (predicted.arousal >= 0.0) == (label.arousal >= 0.0);
    valence_hits += (predicted.valence >= 0.0) == (label.valence >= 0.0);
  }

  void Fill(EvaluationFigures* f) const {
    f->num_clips = n;
    if (n > 0) {
      f->mean_predicted = AffectPoint{sum_v / n, sum_a / n};
      f->mean_distance = sum_distance / n;
    }
    if (sign_n > 0) {
      f->quadrant_accuracy = static_cast<double>(quadrant_hits) / sign_n;
      f->arousal_sign_accuracy = static_cast<double>(arousal_hits) / sign_n;
      f->valence_sign_accuracy = static_cast<double>(valence_hits) / sign_n;
    }
  }
};

}  // namespace

Result<FoldResult> RunFold(const TrainingSet& set, int group, const TrainingOptions& options) {
  FoldResult fold;
  fold.group = group;
  std::vector<int> training;
  for (size_t i = 0; i < set.clips.size(); ++i) {
    (set.clips[i].group == group ? fold.clips : training).push_back(static_cast<int>(i));
  }
  if (training.empty() || fold.clips.empty()) {
    return InvalidArgumentError("fold '" + set.manifest.groups.at(group) +
                                "' leaves no training or no test clips");
  }
  auto model = FitModel(set, training, options);
  if (!model.ok()) {
    return model.status().WithContext("fold without '" + set.manifest.groups[group] + "'");
  }
  for (const int i : training) {
    fold.baseline.valence += set.clips[i].target.valence;
    fold.baseline.arousal += set.clips[i].target.arousal;
  }
  fold.baseline.valence /= training.size();
  fold.baseline.arousal /= training.size();
  for (const int i : fold.clips) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(const ClipPrediction prediction,
                                PredictClip(*model, set.clips[i].features));
    fold.predicted.push_back(prediction.point);
  }
  return fold;
}

Evaluation SummarizeFolds(const TrainingSet& set, const std::vector<FoldResult>& folds) {
  const Manifest& manifest = set.manifest;
  const int num_labels = static_cast<int>(manifest.labels.size());
  std::vector<FigureAccumulator> model_labels(num_labels), base_labels(num_labels);
  FigureAccumulator model_all, base_all;
  std::vector<std::optional<AffectPoint>> predictions(set.clips.size());

  std::vector<AffectPoint> label_points(num_labels);
  for (const TrainingClip& clip : set.clips) label_points[clip.label] = clip.target;
  auto is_neutral = [](const AffectPoint& p) { return Radius(p) < kNeutralRadius; };

  for (const FoldResult& fold : folds) {
    for (size_t k = 0; k < fold.clips.size(); ++k) {
      const TrainingClip& clip = set.clips[fold.clips[k]];
      const bool signs = !is_neutral(clip.target);
      model_labels[clip.label].Add(fold.predicted[k], clip.target, true);
      base_labels[clip.label].Add(fold.baseline, clip.target, true);
      model_all.Add(fold.predicted[k], clip.target, signs);
      base_all.Add(fold.baseline, clip.target, signs);
      predictions[fold.clips[k]] = fold.predicted[k];
    }
  }

  Evaluation ev;
  ev.num_folds = static_cast<int>(folds.size());
  for (int e = 0; e < num_labels; ++e) {
    for (auto* list : {&ev.labels, &ev.baseline_labels}) {
      EvaluationFigures f;
      f.label = manifest.labels[e];
      f.point = label_points[e];
      f.neutral = is_neutral(f.point);
      (list == &ev.labels ? model_labels : base_labels)[e].Fill(&f);
      list->push_back(f);
    }
  }
  model_all.Fill(&ev.overall);
  base_all.Fill(&ev.baseline_overall);
  for (size_t i = 0; i < set.clips.size(); ++i) {
    if (!predictions[i]) continue;
    const TrainingClip& clip = set.clips[i];
    const ManifestEntry& entry = manifest.entries[clip.entry];
    ev.clips.push_back(EvaluationClip{std::filesystem::path(entry.file).filename().string(),
                                      entry.group, entry.label, *predictions[i]});
  }
  return ev;
}

Result<Evaluation> EvaluateLeaveOneGroupOut(const TrainingSet& set,
                                            const TrainingOptions& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  const int num_folds = static_cast<int>(set.manifest.groups.size());
  std::vector<std::optional<Result<FoldResult>>> slots(num_folds);
  ParallelFor(num_folds, TrainingThreads(options),
              [&](int g) { slots[g].emplace(RunFold(set, g, options)); });
  std::vector<FoldResult> folds;
  for (auto& s : slots) {
    if (!s->ok()) return s->status();
    folds.push_back(std::move(*s).value());
  }
  return SummarizeFolds(set, folds);
}

}  // namespace circumplex
