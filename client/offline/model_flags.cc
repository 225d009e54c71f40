#include "client/offline/model_flags.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "client/common/exit_codes.h"
#include "client/offline/commands.h"

namespace circumplex::offline {

void AddTrainingFlags(CLI::App* cmd, TrainingFlags* flags) {
  TrainingOptions& o = flags->options;
  cmd->add_option("--clusters", o.clustering.num_clusters, "Pose clusters")->capture_default_str();
  cmd->add_option("--window-stride", o.window_stride, "30 Hz frames between training windows")
      ->capture_default_str();
  cmd->add_option("--pose-stride", o.pose_stride, "30 Hz frames between clustered poses")
      ->capture_default_str();
  cmd->add_option("--max-cluster-poses", o.clustering.max_poses,
                  "Cap on clustered poses (evenly thinned beyond)")
      ->capture_default_str();
  cmd->add_option("--min-cluster-clips", o.min_cluster_clips,
                  "Clusters with fewer training clips use the global model")
      ->capture_default_str();
  cmd->add_option("--effective-threshold", o.selection.effective_threshold,
                  "Effective: std over emotions >= this (normalised units)")
      ->capture_default_str();
  cmd->add_option("--effective-fraction", o.selection.effective_fraction,
                  "... for at least this fraction of groups")
      ->capture_default_str();
  cmd->add_option("--consistent-threshold", o.selection.consistent_threshold,
                  "Consistent: std over groups <= this")
      ->capture_default_str();
  cmd->add_option("--consistent-fraction", o.selection.consistent_fraction,
                  "... for at least this fraction of emotions")
      ->capture_default_str();
  cmd->add_option("--min-features", o.selection.min_features,
                  "Fewer selected features: top-k fallback up to this many")
      ->capture_default_str();
  cmd->add_flag("--pca", flags->pca, "Reduce the selected features by PCA (default off)");
  cmd->add_flag("--no-pca", flags->no_pca, "Use the selected features directly (default)");
  cmd->add_option("--pca-variance", o.pca.variance_fraction, "Fraction of variance PCA keeps")
      ->capture_default_str();
  cmd->add_option("--ridge", o.regression.ridge, "Ridge on the regression weights")
      ->capture_default_str();
  flags->fit = FitTargetName(o.fit_target);
  cmd->add_option("--fit", flags->fit, "Regression rows: windows or clip-means")
      ->capture_default_str();
  flags->predictor = PredictorName(o.predictor);
  cmd->add_option("--predictor", flags->predictor,
                  "Analysis predictor: cue-ridge (cues, ridge), exemplars (soft nearest) "
                  "or rbf (paper Eq. 1)")
      ->capture_default_str();
  cmd->add_option("--cue-ridge", o.cue.ridge, "Ridge of the cue-ridge predictor")
      ->capture_default_str();
  cmd->add_option("--exemplar-bandwidth", o.exemplar_bandwidth_scale,
                  "Exemplar kernel width / mean nearest-exemplar distance (0: hard nearest)")
      ->capture_default_str();
  flags->standardize = o.exemplar_standardize ? "on" : "off";
  cmd->add_option("--exemplar-standardize", flags->standardize,
                  "Divide exemplar coordinates by their std: on or off")
      ->capture_default_str();
  cmd->add_option("--threads", o.num_threads, "Threads (0: all cores)")->capture_default_str();
}

const char* FitTargetName(FitTarget target) {
  return target == FitTarget::kClipMeans ? "clip-means" : "windows";
}

const char* PredictorName(Predictor predictor) {
  switch (predictor) {
    case Predictor::kRbf: return "rbf";
    case Predictor::kExemplars: return "exemplars";
    case Predictor::kCueRidge: return "cue-ridge";
  }
  return "unknown";
}

Status FinishTrainingFlags(TrainingFlags* flags) {
  if (flags->predictor == "cue-ridge") {
    flags->options.predictor = Predictor::kCueRidge;
  } else if (flags->predictor == "exemplars") {
    flags->options.predictor = Predictor::kExemplars;
  } else if (flags->predictor == "rbf") {
    flags->options.predictor = Predictor::kRbf;
  } else {
    return InvalidArgumentError("--predictor must be 'cue-ridge', 'exemplars' or 'rbf', got '" +
                                flags->predictor + "'");
  }
  if (flags->fit == "windows") {
    flags->options.fit_target = FitTarget::kWindows;
  } else if (flags->fit == "clip-means") {
    flags->options.fit_target = FitTarget::kClipMeans;
  } else {
    return InvalidArgumentError("--fit must be 'windows' or 'clip-means', got '" + flags->fit +
                                "'");
  }
  if (flags->standardize == "on") {
    flags->options.exemplar_standardize = true;
  } else if (flags->standardize == "off") {
    flags->options.exemplar_standardize = false;
  } else {
    return InvalidArgumentError("--exemplar-standardize must be on or off");
  }
  if (flags->pca && flags->no_pca) return InvalidArgumentError("--pca and --no-pca conflict");
  if (flags->pca) flags->options.pca.enabled = true;
  if (flags->no_pca) flags->options.pca.enabled = false;
  if (flags->no_evaluate) flags->options.evaluate = false;
  return flags->options.Validate();
}

std::vector<BundleCandidate> DefaultBundleCandidates() {
  std::vector<BundleCandidate> candidates;
#ifdef CIRCUMPLEX_SOURCE_BUNDLE
  candidates.push_back({CIRCUMPLEX_SOURCE_BUNDLE, "the source checkout"});
#endif
#ifdef CIRCUMPLEX_INSTALLED_BUNDLE
  candidates.push_back({CIRCUMPLEX_INSTALLED_BUNDLE, "the install"});
#endif
  return candidates;
}

Result<BundleChoice> ChooseBundle(const std::string& given, const std::string& flag,
                                  const char* env_value,
                                  const std::vector<BundleCandidate>& candidates) {
  if (!given.empty()) return BundleChoice{given, flag};
  if (env_value != nullptr && env_value[0] != '\0') {
    return BundleChoice{env_value, "CIRCUMPLEX_BUNDLE"};
  }
  std::string looked = flag + " not given, CIRCUMPLEX_BUNDLE not set";
  for (const BundleCandidate& c : candidates) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(c.path, ec)) return BundleChoice{c.path, c.origin};
    looked += ", no " + c.path + " (" + c.origin + ")";
  }
  return NotFoundError("no model bundle: " + looked + "; give " + flag +
                       " BUNDLE or set CIRCUMPLEX_BUNDLE");
}

Result<BundleChoice> ResolveBundle(const std::string& given, const std::string& flag) {
  return ChooseBundle(given, flag, std::getenv("CIRCUMPLEX_BUNDLE"), DefaultBundleCandidates());
}

void AnnounceBundle(const BundleChoice& choice) {
  std::fprintf(stderr, "using bundle %s (from %s)\n", choice.path.c_str(), choice.origin.c_str());
}

std::string ModelFlagHelp() {
  std::string help = "Model bundle (circumplex-offline train); default: $CIRCUMPLEX_BUNDLE";
  for (const BundleCandidate& c : DefaultBundleCandidates()) help += ", else " + c.path;
  return help;
}

Result<HumanoidOverrides> LoadOverridesFile(const std::string& path) {
  if (path.empty()) return HumanoidOverrides{};
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": cannot read humanoid map file");
  std::stringstream text;
  text << in.rdbuf();
  return ParseHumanoidOverrides(text.str(), path);
}

void ReportError(const Status& status) {
  std::fprintf(stderr, "error: %s\n", status.message().c_str());
  SetExitCode(client::kExitFailure);
}

}  // namespace circumplex::offline
