// `circumplex-offline features FILE.bvh... [--speed S] [--window-stride N]`:
// what the analyser sees. Prints CSV, one row per analysis window: the file,
// the playback speed, the window's centre time and the 121 raw derived
// features (ALGORITHM.md section 2, before the model's normalisation), in
// schema order. For studying a model outside the engine and for checking
// that a pipeline's clips measure like the training data.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "client/offline/commands.h"
#include "client/offline/model_flags.h"
#include "engine/features/features.h"
#include "engine/model/clip_analysis.h"
#include "engine/motion/bvh.h"
#include "engine/motion/resample.h"

namespace circumplex::offline {
namespace {

struct FeaturesArgs {
  std::vector<std::string> files;
  std::string map_file;
  std::vector<double> speeds{1.0};
  int window_stride = 5;
};

Status PrintClipFeatures(const std::string& file, const Clip& clip, double speed,
                         const ClipExtractionOptions& extraction) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const Clip played, PlayedAtSpeed(clip, speed));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const ClipFeatures f, ExtractClipFeatures(played, extraction));
  const Eigen::MatrixXd& v = f.windows.values;
  for (int w = 0; w < f.windows.num_windows(); ++w) {
    std::printf("%s,%.4g,%.4f", file.c_str(), speed, f.windows.center_frames[w] / kAnalysisRateHz);
    for (Eigen::Index k = 0; k < v.cols(); ++k) std::printf(",%.9g", v(w, k));
    std::printf("\n");
  }
  std::fflush(stdout);
  return Status::Ok();
}

Status RunFeatures(const FeaturesArgs& args) {
  ClipExtractionOptions extraction;
  extraction.window_stride = args.window_stride;
  CIRCUMPLEX_ASSIGN_OR_RETURN(const HumanoidOverrides overrides, LoadOverridesFile(args.map_file));
  std::printf("file,speed,time_s");
  for (const FeatureInfo& info : FeatureSchema()) std::printf(",%s", info.name);
  std::printf("\n");
  for (const std::string& file : args.files) {
    auto clip = LoadBvhClip(file);
    if (!clip.ok()) {
      const std::string& m = clip.status().message();
      ReportError(m.rfind(file, 0) == 0 ? clip.status() : clip.status().WithContext(file));
      continue;
    }
    clip->set_humanoid_overrides(overrides);
    for (const double speed : args.speeds) {
      const Status s = PrintClipFeatures(file, *clip, speed, extraction);
      if (!s.ok()) ReportError(s.WithContext(file));
    }
  }
  return Status::Ok();
}

}  // namespace

void AddFeaturesCommand(CLI::App& app) {
  auto args = std::make_shared<FeaturesArgs>();
  CLI::App* cmd = app.add_subcommand(
      "features", "The raw window features the analyser sees, as CSV (one row per window)");
  cmd->add_option("files", args->files, "BVH files")->required();
  cmd->add_option("--map", args->map_file, "Humanoid map overrides: lines 'left_hand = JointName'");
  cmd->add_option("--speed", args->speeds,
                  "Play each clip this many times as fast first (repeat for several)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--window-stride", args->window_stride, "30 Hz frames between windows")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  SetCommandHelpFooter(cmd, "features walk.bvh --speed 1 --speed 1.25 > features.csv");
  cmd->callback([args]() {
    const Status status = RunFeatures(*args);
    if (!status.ok()) ReportError(status);
  });
}

}  // namespace circumplex::offline
