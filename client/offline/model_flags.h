// Flags and helpers shared by the emotion-analysis subcommands (train,
// evaluate, analyze, model-info), so each option is spelled, defaulted and
// checked once.
#ifndef CIRCUMPLEX_CLIENT_OFFLINE_MODEL_FLAGS_H_
#define CIRCUMPLEX_CLIENT_OFFLINE_MODEL_FLAGS_H_

#include <string>

#include <CLI/CLI.hpp>

#include "engine/common/status.h"
#include "engine/model/model.h"
#include "engine/motion/humanoid.h"

namespace circumplex::offline {

// Training options as flags, defaults from TrainingOptions. The strings are
// parsed by FinishTrainingFlags.
struct TrainingFlags {
  TrainingOptions options;
  std::string fit;        // "windows" or "clip-means"; empty: the default
  std::string predictor;  // "exemplars" or "rbf"; empty: the default
  bool pca = false;
  bool no_pca = false;
  bool no_evaluate = false;
  std::string standardize;  // "on" / "off"; empty: the default
};
void AddTrainingFlags(CLI::App* cmd, TrainingFlags* flags);
// Applies the string and negative flags, then validates the options.
Status FinishTrainingFlags(TrainingFlags* flags);

// "windows" / "clip-means".
const char* FitTargetName(FitTarget target);
// "rbf" / "exemplars".
const char* PredictorName(Predictor predictor);

// Reads a humanoid override file ("left_hand = JointName" lines); an empty
// path gives no overrides.
Result<HumanoidOverrides> LoadOverridesFile(const std::string& path);

// Prints "error: <message>" to stderr and sets the exit code: 2 for
// internal errors, 1 for everything else (usage, missing or bad data).
void ReportError(const Status& status);

}  // namespace circumplex::offline

#endif  // CIRCUMPLEX_CLIENT_OFFLINE_MODEL_FLAGS_H_
