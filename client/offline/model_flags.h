// Flags and helpers shared by the emotion-analysis subcommands (train,
// evaluate, analyze, model-info, stylize), so each option is spelled,
// defaulted and checked once.
#ifndef CIRCUMPLEX_CLIENT_OFFLINE_MODEL_FLAGS_H_
#define CIRCUMPLEX_CLIENT_OFFLINE_MODEL_FLAGS_H_

#include <string>
#include <vector>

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

// The model bundle a command uses, and where that choice came from.
struct BundleChoice {
  std::string path;
  std::string origin;  // "--model", "CIRCUMPLEX_BUNDLE", "the source checkout", "the install"
};

// A default place to look for a bundle when none is named.
struct BundleCandidate {
  std::string path;
  std::string origin;
};

// The compiled-in defaults, in order: models/default.bundle of the source
// checkout this binary was built from, then
// <install prefix>/share/circumplex/default.bundle.
std::vector<BundleCandidate> DefaultBundleCandidates();

// The bundle to use: `given` (the flag's value, `flag` names it) when not
// empty; else `env_value` (CIRCUMPLEX_BUNDLE, as the server reads it) when
// not null or empty; else the first candidate that is an existing file. With
// none, a NotFound error naming every place looked at. A named path is taken
// as is: loading it reports a missing or bad file.
Result<BundleChoice> ChooseBundle(const std::string& given, const std::string& flag,
                                  const char* env_value,
                                  const std::vector<BundleCandidate>& candidates);

// ChooseBundle with getenv("CIRCUMPLEX_BUNDLE") and DefaultBundleCandidates.
Result<BundleChoice> ResolveBundle(const std::string& given, const std::string& flag = "--model");

// Prints "using bundle <path> (from <origin>)" on stderr, for text output (JSON
// output carries a "bundle" key instead).
void AnnounceBundle(const BundleChoice& choice);

// The help text of a --model option that defaults as ResolveBundle does.
std::string ModelFlagHelp();

// Reads a humanoid override file ("left_hand = JointName" lines); an empty
// path gives no overrides.
Result<HumanoidOverrides> LoadOverridesFile(const std::string& path);

// Prints "error: <message>" to stderr and sets the exit code 1 (exit 2 is
// for command lines CLI11 cannot parse; client/common/exit_codes.h).
void ReportError(const Status& status);

}  // namespace circumplex::offline

#endif  // CIRCUMPLEX_CLIENT_OFFLINE_MODEL_FLAGS_H_
