// `circumplex-offline analyze [--model BUNDLE] FILE.bvh... [--json] [--explain]`: per
// clip, the point (valence, arousal), its quadrant, the nearest emotion word,
// the share of its windows in each pose cluster, and a per-window timeline of
// points. Text output samples the timeline every --timeline-step seconds;
// JSON carries every window, each clip as `circumplex analyze --json` prints
// it (circumplex.v1.AnalyzeEmotionResponse) plus its "file". Any source works
// (Bandai-Namco, CMU, ...).
// Without --model the bundle defaults as model_flags.h's ResolveBundle says;
// the one used is named (stderr for text, "bundle" in JSON).
// A clip that fails is reported on stderr after the previous clip's text
// (stdout is flushed per clip) and the others are still analysed; a last
// line counts the failures and the exit code is then 1. A file "-" is read
// from stdin (once; it is named "<stdin>").
// --explain adds which features put the clip where it is, relative to the
// training data (engine/model/feature_attribution.h; ExplainHelp says
// what is printed): a text table before the timeline, and in JSON an
// "explanation" object beside the clip's AnalyzeEmotionResponse fields
// (no RPC carries it).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "circumplex/v1/stylizer.pb.h"
#include "client/common/bvh_stdio.h"
#include "client/common/proto_json.h"
#include "client/offline/commands.h"
#include "client/offline/model_flags.h"
#include "engine/model/analyzer.h"
#include "engine/model/bundle.h"
#include "engine/model/clip_analysis.h"
#include "engine/model/feature_attribution.h"
#include "engine/motion/bvh.h"
#include "wire/clip_codec.h"

namespace circumplex::offline {
namespace {

namespace pb = ::circumplex::v1;

struct AnalyzeArgs {
  std::string model;
  std::vector<std::string> files;
  std::string map_file;
  int window_stride = 1;
  double timeline_step_s = 0.5;
  bool json = false;
  bool explain = false;
};

// What --explain prints, for --help (lines broken: CLI11 indents them).
std::string ExplainHelp() {
  return "Also say which features put each clip where it is, relative to the\n"
         "training data: the " +
         std::to_string(kDefaultAttributions) +
         " features the model reads whose distance from the\n"
         "training mean moves the point most. Per feature: the clip's mean and\n"
         "the training mean, normalized (the training range is [0, 1]: 1.3 lies\n"
         "past its maximum); the contribution, the point minus the point with\n"
         "only that feature at the training mean (valence, arousal); the word of\n"
         "its direction ('none' below " +
         MessageNumber(kNegligiblePush) +
         "). Also the point with every read feature\n"
         "at the training mean. JSON, per clip: \"explanation\": {\"reference\":\n"
         "{valence, arousal}, \"features_read\": N, \"features\": [{\"feature\",\n"
         "\"value\", \"training_mean\", \"contribution\": {valence, arousal},\n"
         "\"towards\"}]}";
}

nlohmann::ordered_json PointJson(const AffectPoint& p) {
  nlohmann::ordered_json j;
  j["valence"] = p.valence;
  j["arousal"] = p.arousal;
  return j;
}

// The --explain object (ExplainHelp), features named as the model names them.
nlohmann::ordered_json AttributionToJson(const ClipAttribution& a, const Model& model) {
  nlohmann::ordered_json j;
  j["reference"] = PointJson(a.reference);
  j["features_read"] = a.features_read;
  nlohmann::ordered_json features = nlohmann::ordered_json::array();
  for (const FeatureAttribution& f : a.features) {
    nlohmann::ordered_json e;
    e["feature"] = model.feature_names[f.feature];
    e["value"] = f.value;
    e["training_mean"] = f.training_mean;
    e["contribution"] = PointJson(f.contribution);
    e["towards"] = f.towards;
    features.push_back(std::move(e));
  }
  j["features"] = std::move(features);
  return j;
}

// The clip's entry in --json: the AnalyzeEmotionResponse `circumplex analyze --json`
// prints, filled by the conversion the server uses (wire/clip_codec.h) and
// printed the same way, so one script reads both; then "file", the path as
// given ("<stdin>"). The clip id is the file's name, as the client sends it.
// With --explain, "explanation" last.
nlohmann::ordered_json ReportToJson(const std::string& file, const AnalysisReport& report,
                                    const Model& model) {
  pb::AnalyzeEmotionResponse message;
  server::ReportToProto(report, file.substr(file.find_last_of('/') + 1), &message);
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(client::ToJson(message));
  j["file"] = file;
  if (report.attribution) j["explanation"] = AttributionToJson(*report.attribution, model);
  return j;
}

void PrintAttribution(const ClipAttribution& a, const Model& model) {
  std::printf("  explain    %zu of the %d features the model reads, by what their distance from\n",
              a.features.size(), a.features_read);
  std::printf("             the training mean adds to the point (clip and train normalized: the\n");
  std::printf(
      "             training range is [0, 1]); all of them at the training mean, the point\n");
  std::printf("             would be valence %+.3f, arousal %+.3f\n", a.reference.valence,
              a.reference.arousal);
  std::printf("    %-32s %7s %7s %8s %8s  %s\n", "feature", "clip", "train", "valence", "arousal",
              "towards");
  for (const FeatureAttribution& f : a.features) {
    std::printf("    %-32s %7.3f %7.3f %+8.3f %+8.3f  %s\n", model.feature_names[f.feature].c_str(),
                f.value, f.training_mean, f.contribution.valence, f.contribution.arousal,
                f.towards.c_str());
  }
}

void PrintReport(const std::string& file, const AnalysisReport& report, const Model& model,
                 double step_s) {
  const AnalysisReport& r = report;
  std::printf("%s\n", file.c_str());
  std::printf("  source     %d frames at %.3f Hz (%.2f s), %s units, body %.2f m\n",
              r.source_frames, r.source_rate_hz, r.duration_s, r.body.unit_name.c_str(),
              r.body.height_m);
  std::printf("  emotion    valence %+.3f, arousal %+.3f: Q%d %s, nearest word '%s'\n",
              r.point.valence, r.point.arousal, static_cast<int>(r.quadrant),
              QuadrantName(r.quadrant), r.nearest_word.c_str());
  if (std::isfinite(r.novelty)) {
    std::printf("  confidence %.2f (novelty %.2f: distance to the nearest training clip, %s)\n",
                r.confidence, r.novelty,
                r.novelty <= 1.5 ? "like the training data" : "unlike the training data");
  }
  std::printf("  clusters  ");
  for (size_t c = 0; c < r.cluster_occupancy.size(); ++c) {
    std::printf(" %zu:%.0f%%", c, 100 * r.cluster_occupancy[c]);
  }
  std::printf("\n");
  if (report.attribution) PrintAttribution(*report.attribution, model);
  std::printf("  timeline   %zu windows%s\n", r.timeline.size(), step_s > 0 ? " (sampled)" : "");
  std::printf("  %9s %8s %8s %7s\n", "time_s", "valence", "arousal", "cluster");
  double next_s = -1e300;
  for (const WindowPrediction& w : r.timeline) {
    if (step_s > 0 && w.time_s < next_s - 1e-9) continue;
    next_s = w.time_s + step_s;
    std::printf("  %9.2f %+8.3f %+8.3f %7d\n", w.time_s, w.point.valence, w.point.arousal,
                w.cluster);
  }
}

Status RunAnalyze(const AnalyzeArgs& args) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const BundleChoice bundle, ResolveBundle(args.model));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::shared_ptr<const Model> model, LoadBundle(bundle.path));
  AnalyzeOptions options;
  options.window_stride = args.window_stride;
  CIRCUMPLEX_ASSIGN_OR_RETURN(const HumanoidOverrides overrides, LoadOverridesFile(args.map_file));
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  if (!args.json) AnnounceBundle(bundle);
  nlohmann::ordered_json clips = nlohmann::ordered_json::array();
  int failed = 0;
  int exit_code = 0;
  for (const std::string& path : args.files) {
    const std::string file = client::InputName(path);
    Result<AnalysisReport> report = [&]() -> Result<AnalysisReport> {
      Result<RawBvh> raw = client::ReadBvhInput(path);
      Result<Clip> clip = raw.ok() ? BuildClip(*raw) : Result<Clip>(raw.status());
      if (!clip.ok()) {
        // Parse errors ("<file>:<line>: ...") and open errors ("cannot open
        // <file>") already name the file; others get it.
        const std::string& m = clip.status().message();
        const bool named = m.rfind(file, 0) == 0 || m.rfind("cannot open " + file, 0) == 0;
        return named ? clip.status() : clip.status().WithContext(file);
      }
      clip->set_humanoid_overrides(overrides);
      AnalyzeOptions explained = options;
      if (args.explain) explained.explain_features = kDefaultAttributions;
      Result<AnalysisReport> r = AnalyzeClip(*model, *clip, explained);
      if (!r.ok()) return r.status().WithContext(file);
      return r;
    }();
    if (!report.ok()) {
      // stdout holds nothing unwritten here (flushed after each clip), so
      // the line lands after the previous clip's text.
      ReportError(report.status());
      exit_code = std::max(exit_code, ExitCode());
      ++failed;
      continue;
    }
    if (args.json) {
      clips.push_back(ReportToJson(file, *report, *model));
    } else {
      PrintReport(file, *report, *model, args.timeline_step_s);
      std::fflush(stdout);
    }
  }
  if (args.json) {
    nlohmann::ordered_json j;
    j["bundle"] = bundle.path;
    j["model"] = bundle.path;  // the older name of "bundle"
    j["clips"] = clips;
    std::cout << j.dump(2) << std::endl;
  }
  if (failed > 0) {
    std::fprintf(stderr, "error: %d of %zu files failed\n", failed, args.files.size());
    SetExitCode(std::max(exit_code, 1));
  }
  return Status::Ok();
}

}  // namespace

void AddAnalyzeCommand(CLI::App& app) {
  auto args = std::make_shared<AnalyzeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "analyze", "Where each clip's motion sits in the circumplex, with a timeline");
  cmd->add_option("--model", args->model, ModelFlagHelp());
  cmd->add_option("files", args->files, "BVH files ('-': read one from stdin)")->required();
  cmd->add_option("--map", args->map_file, "Humanoid map overrides: lines 'left_hand = JointName'");
  cmd->add_option("--window-stride", args->window_stride, "30 Hz frames between timeline windows")
      ->capture_default_str();
  cmd->add_option("--timeline-step", args->timeline_step_s,
                  "Text output: seconds between printed timeline rows (0: every window)")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  cmd->add_flag("--explain", args->explain, ExplainHelp());
  SetCommandHelpFooter(cmd, "analyze walk.bvh run.bvh --timeline-step 1 --explain");
  cmd->callback([args]() {
    // stdin holds one clip: a usage error (exit 2), before any work.
    if (std::count_if(args->files.begin(), args->files.end(), client::IsStdio) > 1) {
      throw CLI::ValidationError("files", "'-' (stdin) can be given only once");
    }
    const Status status = RunAnalyze(*args);
    if (!status.ok()) ReportError(status);
  });
}

}  // namespace circumplex::offline
