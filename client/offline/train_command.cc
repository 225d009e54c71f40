// `circumplex-offline train --manifest M -o OUT.bundle [options]`: extracts
// the manifest's clips, fits the analysis model (pose clusters, selection,
// PCA, RBF regression), runs leave-one-group-out unless --no-evaluate, and
// writes the bundle. Prints, for a person: the clusters, the feature
// selection table (why each feature was kept or dropped; the top-k fallback
// is announced), the evaluation, and the time taken.
//
// The default model is made with exactly (one line, from the repository
// root):
//   circumplex-offline train --manifest ../shared/data/bandai-namco-1/emotions.csv
//   -o models/default.bundle
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "client/offline/commands.h"
#include "client/offline/model_flags.h"
#include "client/offline/model_report.h"
#include "engine/model/bundle.h"
#include "engine/model/manifest.h"
#include "engine/model/trainer.h"

namespace circumplex::offline {
namespace {

struct TrainArgs {
  std::string manifest;
  std::string output;
  std::string map_file;
  std::string table = "all";
  bool json = false;
  TrainingFlags flags;
};

Status RunTrain(TrainArgs& args) {
  CIRCUMPLEX_RETURN_IF_ERROR(FinishTrainingFlags(&args.flags));
  SelectionTableMode mode = SelectionTableMode::kAll;
  if (args.table == "kept") {
    mode = SelectionTableMode::kKept;
  } else if (args.table == "none") {
    mode = SelectionTableMode::kNone;
  } else if (args.table != "all") {
    return InvalidArgumentError("--selection-table must be all, kept or none");
  }
  const TrainingOptions& options = args.flags.options;
  CIRCUMPLEX_ASSIGN_OR_RETURN(const HumanoidOverrides overrides, LoadOverridesFile(args.map_file));
  const auto start = std::chrono::steady_clock::now();
  CIRCUMPLEX_ASSIGN_OR_RETURN(const Manifest manifest, LoadManifest(args.manifest));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const TrainingSet set,
                              ExtractTrainingSet(manifest, options, overrides));
  const auto extracted = std::chrono::steady_clock::now();
  CIRCUMPLEX_ASSIGN_OR_RETURN(const Model model, TrainModel(set, options));
  CIRCUMPLEX_RETURN_IF_ERROR(SaveBundle(model, args.output));
  const auto end = std::chrono::steady_clock::now();
  const double extract_s = std::chrono::duration<double>(extracted - start).count();
  const double total_s = std::chrono::duration<double>(end - start).count();

  if (args.json) {
    nlohmann::ordered_json j;
    j["output"] = args.output;
    j["clips"] = model.training_data.num_clips;
    j["windows"] = model.training_data.num_windows;
    j["manifest_hash"] = model.training_data.manifest_hash;
    j["clusters"] = model.clusters.num_clusters();
    j["selection"] = SelectionToJson(model);
    if (model.evaluation) j["evaluation"] = EvaluationToJson(*model.evaluation);
    j["threads"] = TrainingThreads(options);
    j["extraction_s"] = extract_s;
    j["total_s"] = total_s;
    std::cout << j.dump(2) << "\n";
    return Status::Ok();
  }
  std::FILE* out = stdout;
  std::fprintf(out, "manifest   %s (%s)\n", args.manifest.c_str(),
               model.training_data.manifest_hash.c_str());
  std::fprintf(out, "clips      %d in %zu groups, %zu labels; %d training windows (stride %d)\n",
               model.training_data.num_clips, manifest.groups.size(), manifest.labels.size(),
               model.training_data.num_windows, options.window_stride);
  char pca_text[32] = "off";
  if (options.pca.enabled) {
    std::snprintf(pca_text, sizeof(pca_text), "%g%% variance", 100 * options.pca.variance_fraction);
  }
  std::fprintf(out,
               "options    %d clusters, top-%d fallback, fit on %s, PCA %s, ridge %g, "
               "predictor %s (bandwidth %g)\n",
               options.clustering.num_clusters, options.selection.min_features,
               FitTargetName(options.fit_target), pca_text, options.regression.ridge,
               PredictorName(options.predictor), options.exemplar_bandwidth_scale);
  std::fprintf(out, "\n");
  PrintClusterSummary(model, out);
  PrintSelectionTables(model, mode, out);
  if (model.evaluation) {
    std::fprintf(out, "\n");
    PrintEvaluation(*model.evaluation, out);
  } else {
    std::fprintf(out, "\n(evaluation skipped: --no-evaluate)\n");
  }
  std::fprintf(out, "\nwrote %s; extraction %.1f s, total %.1f s on %d thread(s)\n",
               args.output.c_str(), extract_s, total_s, TrainingThreads(options));
  return Status::Ok();
}

}  // namespace

void AddTrainCommand(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand(
      "train", "Train the emotion-analysis model from a manifest and write a bundle");
  cmd->add_option("--manifest", args->manifest, "CSV: file,group,label,valence,arousal")
      ->required();
  cmd->add_option("-o,--output", args->output, "Bundle to write")->required();
  cmd->add_option("--map", args->map_file,
                  "Humanoid map overrides for every clip: lines 'left_hand = JointName'");
  cmd->add_option("--selection-table", args->table, "Feature selection table: all, kept or none")
      ->capture_default_str();
  cmd->add_flag("--no-evaluate", args->flags.no_evaluate,
                "Skip leave-one-group-out (the bundle then has no figures)");
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  AddTrainingFlags(cmd, &args->flags);
  SetCommandHelpFooter(cmd,
                       "train --manifest ../shared/data/bandai-namco-1/emotions.csv -o my.bundle");
  cmd->callback([args]() {
    const Status status = RunTrain(*args);
    if (!status.ok()) ReportError(status);
  });
}

}  // namespace circumplex::offline
