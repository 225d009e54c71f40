// `circumplex-offline evaluate --manifest M [options] [--dev DIR [--sweep
// PATH]...] [--json]`: leave-one-group-out cross validation with the
// training options given (or those stored in --model BUNDLE), printing per
// label the mean predicted point, the mean distance to the labelled point and
// the quadrant accuracy, the overall figures, and the same for the baseline
// that always predicts the training folds' mean point. Writes nothing.
//
// Leave-one-group-out stays inside one capture session, so with --dev it
// also trains the final model on the whole manifest (same options) and runs
// the cross-dataset checks of engine/model/generalization.h on it: the
// ordinal style checks, the arousal / root-speed rank correlation and
// timeline snapping on the dev folder, the tempo sweep and perturbations on
// --sweep (default: the dev files). The dev clips are only ever analysed,
// never trained on.
//
// `evaluate --bundle B --dev DIR` skips training and cross validation and
// runs the same cross-dataset checks on an existing bundle (checking a
// shipped model takes seconds rather than minutes).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "client/offline/commands.h"
#include "client/offline/model_flags.h"
#include "client/offline/model_report.h"
#include "engine/model/bundle.h"
#include "engine/model/evaluation.h"
#include "engine/model/generalization.h"
#include "engine/model/manifest.h"
#include "engine/model/trainer.h"

namespace circumplex::offline {
namespace {

// Failing tempo-sweep files printed in text; JSON lists them all.
constexpr size_t kMaxListedFailures = 8;

struct EvaluateArgs {
  std::string manifest;
  std::string model;
  std::string map_file;
  std::string dev;                 // folder of BVH files, validation only
  std::vector<std::string> sweep;  // files or folders; default: the dev files
  std::string bundle;              // evaluate this bundle on --dev, no training
  bool json = false;
  TrainingFlags flags;
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string FileName(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

// Which flags go together: --bundle replaces training, so it needs --dev
// and excludes what only training reads.
Status CheckModeFlags(const EvaluateArgs& args) {
  if (!args.bundle.empty()) {
    if (args.dev.empty()) return InvalidArgumentError("--bundle needs --dev DIR to evaluate on");
    if (!args.manifest.empty() || !args.model.empty()) {
      return InvalidArgumentError(
          "--bundle evaluates an existing model without training: drop --manifest and --model");
    }
    return Status::Ok();
  }
  if (args.manifest.empty()) {
    return InvalidArgumentError("--manifest is required (or --bundle with --dev)");
  }
  if (!args.sweep.empty() && args.dev.empty()) {
    return InvalidArgumentError("--sweep needs --dev DIR");
  }
  return Status::Ok();
}

// The dev folder's files and the sweep files (every --sweep path in order,
// or the dev files).
struct CrossDatasetInputs {
  std::vector<std::string> dev_files;
  std::vector<std::string> sweep_files;
};

Result<CrossDatasetInputs> ListCrossDatasetInputs(const EvaluateArgs& args) {
  CrossDatasetInputs in;
  if (!std::filesystem::is_directory(args.dev)) {
    return InvalidArgumentError("--dev " + args.dev + ": not a folder");
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(in.dev_files, ListBvhFiles(args.dev));
  for (const std::string& path : args.sweep) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(const std::vector<std::string> files, ListBvhFiles(path));
    in.sweep_files.insert(in.sweep_files.end(), files.begin(), files.end());
  }
  if (args.sweep.empty()) in.sweep_files = in.dev_files;
  return in;
}

Result<GeneralizationReport> RunCrossDataset(const Model& model, const CrossDatasetInputs& in,
                                             const HumanoidOverrides& overrides, int threads,
                                             GeneralizationOptions* options) {
  options->overrides = overrides;
  options->num_threads = threads;
  return EvaluateGeneralization(model, in.dev_files, in.sweep_files, *options);
}

// --- JSON --------------------------------------------------------------------

// NaN (no pairs, no rank order) as null rather than a number.
nlohmann::ordered_json NumberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json SkippedToJson(const std::vector<SkippedClip>& skipped) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const SkippedClip& s : skipped) j.push_back({{"file", s.file}, {"reason", s.reason}});
  return j;
}

nlohmann::ordered_json AccuracyToJson(const AxisAccuracy& a) {
  return {
      {"pairs", a.num_pairs}, {"correct", a.num_correct}, {"accuracy", NumberOrNull(a.accuracy())}};
}

nlohmann::ordered_json ChecksToJson(const DevSetReport& dev) {
  nlohmann::ordered_json checks = nlohmann::ordered_json::array();
  for (const OrdinalCheckResult& c : dev.checks) {
    nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
    for (const OrdinalPair& p : c.pairs) {
      pairs.push_back({{"motion", p.motion},
                       {"take", p.take},
                       {"higher_file", dev.clips[p.higher_clip].file},
                       {"lower_file", dev.clips[p.lower_clip].file},
                       {"higher_value", p.higher_value},
                       {"lower_value", p.lower_value},
                       {"correct", p.correct}});
    }
    checks.push_back({{"axis", AffectAxisName(c.spec.axis)},
                      {"higher_style", c.spec.higher_style},
                      {"lower_style", c.spec.lower_style},
                      {"pairs", c.pairs.size()},
                      {"correct", c.num_correct},
                      {"details", pairs}});
  }
  return checks;
}

nlohmann::ordered_json DevClipsToJson(const DevSetReport& dev) {
  nlohmann::ordered_json clips = nlohmann::ordered_json::array();
  for (const DevClipResult& c : dev.clips) {
    nlohmann::ordered_json j;
    j["file"] = c.file;
    if (c.name) {
      j["motion"] = c.name->motion;
      j["style"] = c.name->style;
      j["take"] = c.name->take;
    }
    j["valence"] = c.point.valence;
    j["arousal"] = c.point.arousal;
    j["mean_root_speed"] = c.mean_root_speed;
    j["windows"] = c.num_windows;
    j["snapped_windows"] = c.snapped_windows;
    clips.push_back(j);
  }
  return clips;
}

nlohmann::ordered_json TempoToJson(const TempoSweepReport& t) {
  nlohmann::ordered_json clips = nlohmann::ordered_json::array();
  for (const TempoSweepClip& c : t.clips) {
    nlohmann::ordered_json valence = nlohmann::ordered_json::array();
    nlohmann::ordered_json arousal = nlohmann::ordered_json::array();
    for (const AffectPoint& p : c.points) {
      valence.push_back(p.valence);
      arousal.push_back(p.arousal);
    }
    clips.push_back({{"file", c.file},
                     {"valence", valence},
                     {"arousal", arousal},
                     {"strictly_increasing", c.strictly_increasing}});
  }
  nlohmann::ordered_json j;
  j["speeds"] = t.speeds;
  j["clips"] = t.clips.size();
  j["strictly_increasing"] = t.num_strictly_increasing;
  j["failing"] = t.failing;
  j["skipped"] = SkippedToJson(t.skipped);
  j["per_clip"] = clips;
  return j;
}

nlohmann::ordered_json DisplacementToJson(const DisplacementFigures& f) {
  return {{"clips", f.displacements.size()},
          {"median_displacement", f.median},
          {"max_displacement", f.max},
          {"displacements", f.displacements}};
}

nlohmann::ordered_json CrossDatasetToJson(const GeneralizationReport& r,
                                          const GeneralizationOptions& options,
                                          const std::string& dev_dir) {
  const DevSetReport& dev = r.dev;
  nlohmann::ordered_json j;
  j["dev"] = dev_dir;
  j["clips"] = dev.clips.size();
  j["skipped"] = SkippedToJson(dev.skipped);
  j["unnamed"] = dev.unnamed;
  j["arousal"] = AccuracyToJson(dev.arousal);
  j["valence"] = AccuracyToJson(dev.valence);
  j["checks"] = ChecksToJson(dev);
  nlohmann::ordered_json styles = nlohmann::ordered_json::array();
  for (const StyleMean& s : dev.styles) {
    styles.push_back({{"style", s.style},
                      {"clips", s.num_clips},
                      {"mean_valence", s.mean_point.valence},
                      {"mean_arousal", s.mean_point.arousal}});
  }
  j["styles"] = styles;
  j["root_speed_spearman"] = NumberOrNull(dev.root_speed_spearman);
  j["snapping"] = {{"tolerance", options.snap_tolerance},
                   {"windows", dev.timeline_windows},
                   {"snapped", dev.snapped_windows},
                   {"fraction", dev.snapped_fraction()}};
  j["tempo_sweep"] = TempoToJson(r.tempo);
  nlohmann::ordered_json noise = DisplacementToJson(r.perturbation.noise);
  noise["std_mm"] = options.noise_std_mm;
  j["noise"] = noise;
  nlohmann::ordered_json trim = DisplacementToJson(r.perturbation.trim);
  trim["frames"] = options.trim_frames;
  j["trim"] = trim;
  j["perturbation_files"] = r.perturbation.files;
  j["perturbation_skipped"] = SkippedToJson(r.perturbation.skipped);
  j["per_clip"] = DevClipsToJson(dev);
  return j;
}

// --- Text --------------------------------------------------------------------

std::string Ratio(const AxisAccuracy& a) {
  char buf[64];
  if (a.num_pairs == 0) return "0/0 (no pairs)";
  std::snprintf(buf, sizeof(buf), "%d/%d (%.0f%%)", a.num_correct, a.num_pairs, 100 * a.accuracy());
  return buf;
}

void PrintAxisChecks(const DevSetReport& dev, AffectAxis axis, const AxisAccuracy& pooled,
                     std::FILE* out) {
  std::fprintf(out, "  %-9s %s:", AffectAxisName(axis), Ratio(pooled).c_str());
  const char* separator = "";
  for (const OrdinalCheckResult& c : dev.checks) {
    if (c.spec.axis != axis) continue;
    std::fprintf(out, "%s %s > %s %d/%zu", separator, c.spec.higher_style, c.spec.lower_style,
                 c.num_correct, c.pairs.size());
    separator = ",";
  }
  std::fprintf(out, "\n");
}

void PrintFileList(const char* what, const std::vector<std::string>& files, std::FILE* out) {
  if (files.empty()) return;
  std::fprintf(out, "    %s:", what);
  for (size_t i = 0; i < files.size() && i < kMaxListedFailures; ++i) {
    std::fprintf(out, " %s", FileName(files[i]).c_str());
  }
  if (files.size() > kMaxListedFailures) {
    std::fprintf(out, " ... and %zu more (--json lists all)", files.size() - kMaxListedFailures);
  }
  std::fprintf(out, "\n");
}

void PrintSkipped(const std::vector<SkippedClip>& skipped, std::FILE* out) {
  for (const SkippedClip& s : skipped) {
    std::fprintf(out, "    skipped %s: %s\n", s.file.c_str(), s.reason.c_str());
  }
}

void PrintCrossDataset(const GeneralizationReport& r, const GeneralizationOptions& options,
                       const std::string& dev_dir, std::FILE* out) {
  const DevSetReport& dev = r.dev;
  std::fprintf(out, "cross-dataset (%s): %zu clips analysed, %zu skipped, %zu unnamed\n",
               dev_dir.c_str(), dev.clips.size(), dev.skipped.size(), dev.unnamed.size());
  PrintSkipped(dev.skipped, out);
  PrintFileList("unnamed (no ordinal checks)", dev.unnamed, out);
  PrintAxisChecks(dev, AffectAxis::kArousal, dev.arousal, out);
  PrintAxisChecks(dev, AffectAxis::kValence, dev.valence, out);
  std::fprintf(out, "  spearman  arousal vs mean root speed %+.3f over %zu clips\n",
               dev.root_speed_spearman, dev.clips.size());

  const TempoSweepReport& t = r.tempo;
  std::fprintf(out, "  tempo     sweep %d/%zu strictly increasing at speeds",
               t.num_strictly_increasing, t.clips.size());
  for (const double s : t.speeds) std::fprintf(out, " %g", s);
  std::fprintf(out, " (%zu skipped)\n", t.skipped.size());
  PrintFileList("not increasing", t.failing, out);
  PrintSkipped(t.skipped, out);

  const PerturbationReport& p = r.perturbation;
  std::fprintf(out, "  noise     %g mm: displacement median %.4f, max %.4f over %zu clips\n",
               options.noise_std_mm, p.noise.median, p.noise.max, p.files.size());
  std::fprintf(out, "  trim      %d frame%s: displacement median %.4f, max %.4f over %zu clips\n",
               options.trim_frames, options.trim_frames == 1 ? "" : "s", p.trim.median, p.trim.max,
               p.files.size());
  PrintSkipped(p.skipped, out);
  std::fprintf(out, "  snapping  %.1f%% of windows (%d/%d) within %g of a training label point\n",
               100 * dev.snapped_fraction(), dev.snapped_windows, dev.timeline_windows,
               options.snap_tolerance);
  for (const StyleMean& s : dev.styles) {
    std::fprintf(out, "  style     %-12s mean valence %+.3f, arousal %+.3f (%d clips)\n",
                 s.style.c_str(), s.mean_point.valence, s.mean_point.arousal, s.num_clips);
  }
}

// --- The two modes -----------------------------------------------------------

// --bundle B --dev DIR: the cross-dataset checks of an existing model.
Status RunBundleOnDev(const EvaluateArgs& args) {
  const int threads = TrainingThreads(args.flags.options);
  CIRCUMPLEX_ASSIGN_OR_RETURN(const CrossDatasetInputs inputs, ListCrossDatasetInputs(args));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::shared_ptr<const Model> model, LoadBundle(args.bundle));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const HumanoidOverrides overrides, LoadOverridesFile(args.map_file));
  const auto start = std::chrono::steady_clock::now();
  GeneralizationOptions options;
  CIRCUMPLEX_ASSIGN_OR_RETURN(const GeneralizationReport report,
                              RunCrossDataset(*model, inputs, overrides, threads, &options));
  const double total_s = Seconds(start);
  if (args.json) {
    nlohmann::ordered_json j;
    j["bundle"] = args.bundle;
    j["cross_dataset"] = CrossDatasetToJson(report, options, args.dev);
    j["total_s"] = total_s;
    std::cout << j.dump(2) << "\n";
    return Status::Ok();
  }
  std::printf("bundle %s: trained on %d clips (%s)\n", args.bundle.c_str(),
              model->training_data.num_clips, model->training_data.manifest_hash.c_str());
  PrintCrossDataset(report, options, args.dev, stdout);
  std::printf("took %.1f s on %d thread(s)\n", total_s, threads);
  return Status::Ok();
}

// --manifest M [--dev DIR]: leave-one-group-out, then (with --dev) the
// final model's cross-dataset checks.
Status RunManifest(EvaluateArgs& args) {
  CIRCUMPLEX_RETURN_IF_ERROR(FinishTrainingFlags(&args.flags));
  TrainingOptions options = args.flags.options;
  if (!args.model.empty()) {
    // Not defaulted: without --model the option flags are the options.
    CIRCUMPLEX_ASSIGN_OR_RETURN(const std::shared_ptr<const Model> model, LoadBundle(args.model));
    const int threads = options.num_threads;
    options = model->options;
    options.num_threads = threads;
    if (!args.json) AnnounceBundle({args.model, "--model, for its training options"});
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(const HumanoidOverrides overrides, LoadOverridesFile(args.map_file));
  // Listed first so a mistyped --dev or --sweep fails before minutes of
  // training rather than after.
  CrossDatasetInputs inputs;
  if (!args.dev.empty()) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(inputs, ListCrossDatasetInputs(args));
  }
  const auto start = std::chrono::steady_clock::now();
  CIRCUMPLEX_ASSIGN_OR_RETURN(const Manifest manifest, LoadManifest(args.manifest));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const TrainingSet set,
                              ExtractTrainingSet(manifest, options, overrides));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const Evaluation ev, EvaluateLeaveOneGroupOut(set, options));

  std::optional<GeneralizationReport> cross;
  GeneralizationOptions cross_options;
  if (!args.dev.empty()) {
    // The final model, as `train` would fit it; its own cross validation
    // just ran above.
    TrainingOptions final_options = options;
    final_options.evaluate = false;
    CIRCUMPLEX_ASSIGN_OR_RETURN(const Model model, TrainModel(set, final_options));
    CIRCUMPLEX_ASSIGN_OR_RETURN(
        cross, RunCrossDataset(model, inputs, overrides, TrainingThreads(options), &cross_options));
  }
  const double total_s = Seconds(start);
  if (args.json) {
    nlohmann::ordered_json j = EvaluationToJson(ev);
    j["manifest"] = args.manifest;
    if (!args.model.empty()) j["bundle"] = args.model;
    if (cross) j["cross_dataset"] = CrossDatasetToJson(*cross, cross_options, args.dev);
    j["total_s"] = total_s;
    std::cout << j.dump(2) << "\n";
    return Status::Ok();
  }
  std::printf("manifest %s: %zu clips, %zu groups, %zu labels\n", args.manifest.c_str(),
              manifest.entries.size(), manifest.groups.size(), manifest.labels.size());
  PrintEvaluation(ev, stdout);
  if (cross) {
    std::printf("\n");
    PrintCrossDataset(*cross, cross_options, args.dev, stdout);
  }
  std::printf("took %.1f s on %d thread(s)\n", total_s, TrainingThreads(options));
  return Status::Ok();
}

Status RunEvaluate(EvaluateArgs& args) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckModeFlags(args));
  if (!args.bundle.empty()) {
    CIRCUMPLEX_RETURN_IF_ERROR(FinishTrainingFlags(&args.flags));  // --threads
    return RunBundleOnDev(args);
  }
  return RunManifest(args);
}

}  // namespace

void AddEvaluateCommand(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate",
      "Leave-one-group-out cross validation of training on a manifest, and checks on a "
      "held-out dataset");
  cmd->add_option("--manifest", args->manifest,
                  "CSV: file,group,label,valence,arousal (required unless --bundle)");
  cmd->add_option("--model", args->model,
                  "Use the training options stored in this bundle (other option flags "
                  "except --threads are then ignored)");
  cmd->add_option("--map", args->map_file,
                  "Humanoid map overrides for every clip: lines 'left_hand = JointName'");
  cmd->add_option("--dev", args->dev,
                  "Held-out folder of BVH files (dataset-2_{motion}_{style}_{take}.bvh) to "
                  "validate the final model on; never trained on");
  cmd->add_option("--sweep", args->sweep,
                  "BVH file or folder for the tempo sweep and perturbation checks "
                  "(repeatable; default: the --dev files)");
  cmd->add_option("--bundle", args->bundle,
                  "Skip training and cross validation: run the --dev checks on this bundle");
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  AddTrainingFlags(cmd, &args->flags);
  SetCommandHelpFooter(
      cmd, "evaluate --bundle models/default.bundle --dev ../shared/data/bandai-namco-2-dev/bvh");
  cmd->callback([args]() {
    const Status status = RunEvaluate(*args);
    if (!status.ok()) ReportError(status);
  });
}

}  // namespace circumplex::offline
