// `circumplex-offline preview [--model BUNDLE] IN.bvh OUT.bvh -o PAGE.html`:
// one self-contained HTML page that plays a clip and its edit side by side
// (or overlaid) in sync, with the circumplex disk showing both clips'
// per-window timelines and a cursor at each clip's current time. Both clips
// are analysed with the engine, as `analyze` does; the page carries both BVH
// texts and the timelines as JSON, and three.js (client/preview/README.md),
// so it needs no network. This file reads and analyses the clips; the page
// itself is client/preview/preview_writer.h's, which `circumplex stylize
// --preview` writes too. Time sync, the controls and the URL fragment:
// client/preview/preview.js.
//
// The clips must have the same skeleton (joint names, in order): OUT is an
// edit of IN. `-o -` writes the page to stdout (the summary then goes to
// stderr); one of IN and OUT may be "-" (stdin).
//
// A binary built without npm and node has no page: the command is there but
// says so and exits 1 (client/CMakeLists.txt), before reading anything.
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "circumplex/build_info.h"
#include "client/common/bvh_stdio.h"
#include "client/offline/commands.h"
#include "client/offline/model_flags.h"
#include "client/preview/preview_writer.h"
#include "engine/model/analyzer.h"
#include "engine/model/bundle.h"
#include "engine/motion/bvh.h"

namespace circumplex::offline {
namespace {

struct PreviewArgs {
  std::string model;
  std::string input;
  std::string output;
  std::string page;
  std::string map_file;
  int window_stride = 1;
};

struct LoadedClip {
  std::string file;           // as messages name it
  std::string text;           // the BVH as read
  std::optional<RawBvh> raw;  // RawBvh has no empty state
  AnalysisReport report;
};

// Reads the BVH text and parses it, errors naming the file.
Status ReadClip(const std::string& path, LoadedClip* clip) {
  clip->file = client::InputName(path);
  const BvhLimits limits;
  if (client::IsStdio(path)) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(clip->text,
                                client::ReadBoundedFd(0, limits.max_bytes, client::kStdinName));
    CIRCUMPLEX_ASSIGN_OR_RETURN(clip->raw, ParseBvh(clip->text, client::kStdinName, limits));
    return Status::Ok();
  }
  // The engine's reader for its checks and messages, then the text itself.
  CIRCUMPLEX_ASSIGN_OR_RETURN(clip->raw, ReadBvhFile(path, limits));
  std::ifstream in(path, std::ios::binary);
  clip->text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) return DataLossError("cannot read " + path);
  return Status::Ok();
}

// OUT must be an edit of IN: the same joints, by name, in order.
Status CheckSameSkeleton(const LoadedClip& in, const LoadedClip& out) {
  const Skeleton& a = in.raw->skeleton;
  const Skeleton& b = out.raw->skeleton;
  const std::string prefix = in.file + " and " + out.file + " have different skeletons";
  if (a.num_joints() != b.num_joints()) {
    return InvalidArgumentError(prefix + ": " + std::to_string(a.num_joints()) +
                                " joints against " + std::to_string(b.num_joints()) +
                                " (preview shows a clip and its edit)");
  }
  for (int j = 0; j < a.num_joints(); ++j) {
    if (a.name(j) != b.name(j)) {
      return InvalidArgumentError(prefix + ": joint " + std::to_string(j) + " is '" + a.name(j) +
                                  "' in " + in.file + " but '" + b.name(j) + "' in " + out.file +
                                  " (preview shows a clip and its edit)");
    }
  }
  return Status::Ok();
}

// The page's clip: the text as read and the engine's analysis.
preview::PreviewClip PageClip(const LoadedClip& c) {
  const AnalysisReport& r = c.report;
  preview::PreviewClip out;
  out.file = c.file;
  out.bvh_text = c.text;
  out.duration_s = r.duration_s;
  out.point = r.point;
  out.word = r.nearest_word;
  out.up_axis = r.body.up_axis;
  out.up_sign = r.body.up_sign;
  out.timeline.reserve(r.timeline.size());
  for (const WindowPrediction& w : r.timeline) out.timeline.push_back({w.time_s, w.point});
  return out;
}

Status RunPreview(const PreviewArgs& args) {
  if (!preview::PageBuiltIn()) return preview::PageUnavailable("this circumplex-offline");
  CIRCUMPLEX_ASSIGN_OR_RETURN(const BundleChoice bundle, ResolveBundle(args.model));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::shared_ptr<const Model> model, LoadBundle(bundle.path));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const HumanoidOverrides overrides, LoadOverridesFile(args.map_file));
  AnalyzeOptions options;
  options.window_stride = args.window_stride;
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  AnnounceBundle(bundle);
  LoadedClip clips[2];
  const std::string* paths[2] = {&args.input, &args.output};
  for (int i = 0; i < 2; ++i) {
    CIRCUMPLEX_RETURN_IF_ERROR(ReadClip(*paths[i], &clips[i]));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(CheckSameSkeleton(clips[0], clips[1]));
  for (LoadedClip& c : clips) {
    Result<Clip> clip = BuildClip(*c.raw);
    if (!clip.ok()) return clip.status().WithContext(c.file);
    clip->set_humanoid_overrides(overrides);
    Result<AnalysisReport> report = AnalyzeClip(*model, *clip, options);
    if (!report.ok()) return report.status().WithContext(c.file);
    c.report = std::move(report).value();
  }
  preview::PreviewData data;
  data.generator = std::string("circumplex-offline ") + CIRCUMPLEX_VERSION_STRING;
  data.source = {{"bundle", bundle.path}};
  data.input = PageClip(clips[0]);
  data.output = PageClip(clips[1]);
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::string page, preview::RenderPreviewPage(data));
  CIRCUMPLEX_RETURN_IF_ERROR(preview::WritePreviewPage(args.page, page));
  // The summary on stdout, unless the page went there.
  FILE* say = client::IsStdio(args.page) ? stderr : stdout;
  std::fprintf(say, "wrote %s (%.1f MB, %s)\n", client::OutputName(args.page).c_str(),
               page.size() / 1e6, preview::PageThreeVersion());
  for (const LoadedClip& c : clips) {
    const AnalysisReport& r = c.report;
    std::fprintf(say, "  %-6s %s: %.2f s, valence %+.3f, arousal %+.3f ('%s'), %zu windows\n",
                 &c == &clips[0] ? "input" : "output", c.file.c_str(), r.duration_s,
                 r.point.valence, r.point.arousal, r.nearest_word.c_str(), r.timeline.size());
  }
  return Status::Ok();
}

}  // namespace

void AddPreviewCommand(CLI::App& app) {
  auto args = std::make_shared<PreviewArgs>();
  CLI::App* cmd = app.add_subcommand(
      "preview", "An HTML page playing a clip and its edit in sync, with both on the circumplex");
  cmd->add_option("--model", args->model, ModelFlagHelp());
  cmd->add_option("input", args->input, "The clip before the edit (BVH; '-': stdin)")->required();
  cmd->add_option("output", args->output, "The edited clip, same skeleton (BVH; '-': stdin)")
      ->required();
  cmd->add_option("-o,--output", args->page, "The HTML page to write ('-': stdout)")->required();
  cmd->add_option("--map", args->map_file, "Humanoid map overrides: lines 'left_hand = JointName'");
  cmd->add_option("--window-stride", args->window_stride, "30 Hz frames between timeline windows")
      ->capture_default_str();
  SetCommandHelpFooter(cmd, "preview walk.bvh walk_sad.bvh -o walk_sad.html");
  cmd->callback([args]() {
    if (client::IsStdio(args->input) && client::IsStdio(args->output)) {
      throw CLI::ValidationError("input", "'-' (stdin) can be given only once");
    }
    const Status status = RunPreview(*args);
    if (!status.ok()) ReportError(status);
  });
}

}  // namespace circumplex::offline
