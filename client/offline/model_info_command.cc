// `circumplex-offline model-info [BUNDLE] [--json]`: what a bundle holds —
// versions, training data and options, pose clusters with their models and
// selected features, emotion centres, and the stored evaluation. --json
// prints the whole bundle in Protobuf's JSON mapping. The bundle is checked
// exactly as analysis would load it, so a bad file is refused here too.
// Without BUNDLE it is the one analyze and stylize default to (model_flags.h's
// ResolveBundle); the text names it on its first line, --json (the bundle's
// own mapping, no room for more keys) on stderr, when it was not given.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "client/offline/commands.h"
#include "client/offline/model_flags.h"
#include "client/offline/model_report.h"
#include "engine/features/features.h"
#include "engine/model/bundle.h"

namespace circumplex::offline {
namespace {

struct ModelInfoArgs {
  std::string bundle;
  bool json = false;
};

Status RunModelInfo(const ModelInfoArgs& args) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const BundleChoice bundle, ResolveBundle(args.bundle, "BUNDLE"));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::string bytes, ReadBundleBytes(bundle.path));
  if (args.json) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(const std::string json, BundleToJson(bytes, bundle.path));
    if (args.bundle.empty()) AnnounceBundle(bundle);
    std::cout << json << "\n";
    return Status::Ok();
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::shared_ptr<const Model> model,
                              ParseBundle(bytes, bundle.path));
  const Model& m = *model;
  const TrainingDataInfo& d = m.training_data;
  const TrainingOptions& o = m.options;
  std::printf("bundle          %s (%zu bytes%s)\n", bundle.path.c_str(), bytes.size(),
              args.bundle.empty() ? (", from " + bundle.origin).c_str() : "");
  std::printf("format          version %d, feature schema version %d (%zu features)\n",
              kBundleFormatVersion, m.feature_schema_version, m.feature_names.size());
  std::printf("analysis        %d-frame windows at %g Hz\n", m.window_frames, m.analysis_rate_hz);
  std::printf("training data   %d clips, %d windows; manifest %s, clips %s\n", d.num_clips,
              d.num_windows, d.manifest_hash.c_str(), d.clips_hash.c_str());
  std::printf("groups          ");
  for (const std::string& g : d.groups) std::printf("%s ", g.c_str());
  std::printf(
      "\noptions         clusters %d, window stride %d, pose stride %d, max poses %d,\n"
      "                min cluster clips %d, effective >= %g for %g of groups,\n"
      "                consistent <= %g for %g of emotions, min features %d,\n"
      "                PCA %s (%g), ridge %g, fit on %s, predictor %s (bandwidth %g)\n",
      o.clustering.num_clusters, o.window_stride, o.pose_stride, o.clustering.max_poses,
      o.min_cluster_clips, o.selection.effective_threshold, o.selection.effective_fraction,
      o.selection.consistent_threshold, o.selection.consistent_fraction, o.selection.min_features,
      o.pca.enabled ? "on" : "off", o.pca.variance_fraction, o.regression.ridge,
      FitTargetName(o.fit_target), PredictorName(o.predictor), o.exemplar_bandwidth_scale);
  std::printf("\n");
  PrintClusterSummary(m, stdout);
  const auto& schema = FeatureSchema();
  auto print_features = [&](const char* name, const ClusterModel& cm) {
    if (cm.uses_global) return;
    std::printf("  %s:", name);
    for (const int f : cm.selection.selected) std::printf(" %s", schema[f].name);
    std::printf("\n");
  };
  std::printf("\nselected features\n");
  print_features("global", m.global);
  for (size_t c = 0; c < m.cluster_models.size(); ++c) {
    print_features(("cluster " + std::to_string(c)).c_str(), m.cluster_models[c]);
  }
  std::printf("\nemotion centres\n  %-16s %8s %8s %6s  windows per cluster\n", "label", "valence",
              "arousal", "clips");
  for (const EmotionCentre& e : m.emotions) {
    std::printf("  %-16s %+8.3f %+8.3f %6d ", e.label.c_str(), e.point.valence, e.point.arousal,
                e.num_clips);
    for (const int n : e.cluster_windows) std::printf(" %d", n);
    std::printf("\n");
  }
  std::printf("\n");
  if (m.evaluation) {
    PrintEvaluation(*m.evaluation, stdout);
  } else {
    std::printf("no evaluation stored (trained with --no-evaluate)\n");
  }
  return Status::Ok();
}

}  // namespace

void AddModelInfoCommand(CLI::App& app) {
  auto args = std::make_shared<ModelInfoArgs>();
  CLI::App* cmd = app.add_subcommand("model-info", "Print what a model bundle holds");
  cmd->add_option("bundle", args->bundle, ModelFlagHelp());
  cmd->add_flag("--json", args->json, "The whole bundle in Protobuf's JSON mapping");
  SetCommandHelpFooter(cmd, "model-info models/default.bundle --json");
  cmd->callback([args]() {
    const Status status = RunModelInfo(*args);
    if (!status.ok()) ReportError(status);
  });
}

}  // namespace circumplex::offline
