// `circumplex-offline evaluate --manifest M [options] [--json]`:
// leave-one-group-out cross validation with the training options given (or
// those stored in --model BUNDLE), printing per label the mean predicted
// point, the mean distance to the labelled point and the quadrant accuracy,
// the overall figures, and the same for the baseline that always predicts
// the training folds' mean point. Writes nothing.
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
#include "engine/model/evaluation.h"
#include "engine/model/manifest.h"
#include "engine/model/trainer.h"

namespace circumplex::offline {
namespace {

struct EvaluateArgs {
  std::string manifest;
  std::string model;
  std::string map_file;
  bool json = false;
  TrainingFlags flags;
};

Status RunEvaluate(EvaluateArgs& args) {
  CIRCUMPLEX_RETURN_IF_ERROR(FinishTrainingFlags(&args.flags));
  TrainingOptions options = args.flags.options;
  if (!args.model.empty()) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(const std::shared_ptr<const Model> model,
                                LoadBundle(args.model));
    const int threads = options.num_threads;
    options = model->options;
    options.num_threads = threads;
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(const HumanoidOverrides overrides,
                              LoadOverridesFile(args.map_file));
  const auto start = std::chrono::steady_clock::now();
  CIRCUMPLEX_ASSIGN_OR_RETURN(const Manifest manifest, LoadManifest(args.manifest));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const TrainingSet set,
                              ExtractTrainingSet(manifest, options, overrides));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const Evaluation ev, EvaluateLeaveOneGroupOut(set, options));
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (args.json) {
    nlohmann::ordered_json j = EvaluationToJson(ev);
    j["manifest"] = args.manifest;
    j["total_s"] = total_s;
    std::cout << j.dump(2) << "\n";
    return Status::Ok();
  }
  std::printf("manifest %s: %zu clips, %zu groups, %zu labels\n", args.manifest.c_str(),
              manifest.entries.size(), manifest.groups.size(), manifest.labels.size());
  PrintEvaluation(ev, stdout);
  std::printf("took %.1f s on %d thread(s)\n", total_s, TrainingThreads(options));
  return Status::Ok();
}

}  // namespace

void AddEvaluateCommand(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate", "Leave-one-group-out cross validation of training on a manifest");
  cmd->add_option("--manifest", args->manifest, "CSV: file,group,label,valence,arousal")
      ->required();
  cmd->add_option("--model", args->model,
                  "Use the training options stored in this bundle (other option flags "
                  "except --threads are then ignored)");
  cmd->add_option("--map", args->map_file,
                  "Humanoid map overrides for every clip: lines 'left_hand = JointName'");
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  AddTrainingFlags(cmd, &args->flags);
  cmd->callback([args]() {
    const Status status = RunEvaluate(*args);
    if (!status.ok()) ReportError(status);
  });
}

}  // namespace circumplex::offline
