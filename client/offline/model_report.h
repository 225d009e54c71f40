// Text tables and JSON for the emotion-analysis subcommands: evaluation
// figures (train, evaluate, model-info) and the feature-selection table
// (train). Text is for people (aligned columns); JSON mirrors the same
// figures with snake_case keys.
#ifndef CIRCUMPLEX_CLIENT_OFFLINE_MODEL_REPORT_H_
#define CIRCUMPLEX_CLIENT_OFFLINE_MODEL_REPORT_H_

#include <cstdio>

#include <nlohmann/json.hpp>

#include "engine/model/evaluation_types.h"
#include "engine/model/model.h"

namespace circumplex::offline {

// The accuracy goals of issue 3, checked against an evaluation.
struct AccuracyGoals {
  double quadrant_accuracy = 0.75;      // over non-neutral labels
  double arousal_sign_accuracy = 0.90;  // over non-neutral labels
  double distance_reduction = 0.40;     // mean distance below the baseline's
};

// Per-label table (model and baseline side by side), overall rows, and the
// goals with "met"/"missed".
void PrintEvaluation(const Evaluation& evaluation, std::FILE* out);
nlohmann::ordered_json EvaluationToJson(const Evaluation& evaluation);

enum class SelectionTableMode { kAll, kKept, kNone };
// Per cluster (global first): counts, whether the top-k fallback was used
// (said in so many words), and one row per feature (or per kept feature):
// effective groups, consistent emotions, their mean stds, and the verdict.
void PrintSelectionTables(const Model& model, SelectionTableMode mode, std::FILE* out);
nlohmann::ordered_json SelectionToJson(const Model& model);

// One line per cluster: windows, clips, own model or global, features, PCA
// dimension, fallback.
void PrintClusterSummary(const Model& model, std::FILE* out);

}  // namespace circumplex::offline

#endif  // CIRCUMPLEX_CLIENT_OFFLINE_MODEL_REPORT_H_
