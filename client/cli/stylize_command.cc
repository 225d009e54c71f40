// `circumplex stylize FILE.bvh (--to WORD | --valence V --arousal A | --curve
//  ...) -o OUT.bvh [--strength S] [--plot FILE.svg] [--preview PAGE.html]
//  [--json]`: streams the clip to Stylize, shows the server's progress while
// it works, writes the edited clip (the input's skeleton and channel layout)
// and prints the input, target and achieved points. --plot and --preview
// also analyse the input (one AnalyzeEmotion call, before the edit) for its
// timeline; the output's timeline and a curve's keys come with the Stylize
// summary (client/cli/plots.h, client/cli/stylize_preview.h).
//
// FILE "-" reads the clip from stdin and `-o -` writes the edited clip to
// stdout; stdout then carries the BVH alone (the summary and the progress
// bar go to stderr), and --json, which would print there too, is refused as
// a usage error rather than mixed into the clip.
//
// Many files or a folder (or --out-dir) make a batch: client/cli/batch.h.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "client/cli/batch.h"
#include "client/cli/clip_upload.h"
#include "client/cli/commands.h"
#include "client/cli/plots.h"
#include "client/cli/progress_bar.h"
#include "client/cli/rpc_calls.h"
#include "client/cli/stylize_preview.h"
#include "client/common/bvh_stdio.h"
#include "client/common/coefficient_range_flags.h"
#include "client/common/curve_flags.h"
#include "client/common/edit_region_flags.h"
#include "client/common/explanation_text.h"
#include "client/preview/preview_writer.h"

namespace circumplex::cli {
namespace {

// Stylisation runs seconds to minutes (the server's own default is 10 min).
constexpr double kDefaultDeadlineS = 600.0;
constexpr double kAnalyzeDeadlineS = 120.0;

struct StylizeArgs {
  std::vector<std::string> files;  // one file, or a batch
  std::string file;
  std::string output;
  std::string word;
  double valence = NAN;
  double arousal = NAN;
  double strength = 1.0;
  int keyframe_stride = 0;      // 0: the server's default
  int max_iterations = 0;       // 0: the server's default
  int passes = 0;               // 0: the server's default
  double pass_tolerance = NAN;  // NaN: the server's default
  bool keep_tempo = false;
  bool no_guidance = false;
  bool no_cue_guard = false;
  client::CoefficientRangeFlags ranges;
  client::EditRegionFlags region;
  client::CurveFlags curve;
  bool no_pin_feet = false;
  bool no_progress = false;
  std::string plot;
  std::string preview;
  UploadFlags upload;
  BatchFlags batch;
};

const char* StageName(pb::Stage stage) {
  switch (stage) {
    case pb::STAGE_ANALYSIS: return "analysis";
    case pb::STAGE_RULES: return "rules";
    case pb::STAGE_IK: return "ik";
    case pb::STAGE_INTERPOLATION: return "interpolation";
    case pb::STAGE_VALIDATION: return "validation";
    default: return "working";
  }
}

Result<pb::StylizeHeader> BuildOptions(const StylizeArgs& args) {
  pb::StylizeHeader h;
  const bool has_point = !std::isnan(args.valence) || !std::isnan(args.arousal);
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::vector<client::CurveKeyFlag> curve,
                              client::CurveKeysFromFlags(args.curve));
  if (!curve.empty()) {
    if (!args.word.empty() || has_point) {
      return InvalidArgumentError(
          "give the target as --to, --valence/--arousal or a curve, not several");
    }
    // The server checks the keys and names them (header.target_curve.keys[i]).
    for (const client::CurveKeyFlag& k : curve) {
      pb::EmotionCurveKey* key = h.mutable_target_curve()->add_keys();
      key->set_time_s(k.time_s);
      if (k.point) {
        key->mutable_point()->set_valence(k.point->valence);
        key->mutable_point()->set_arousal(k.point->arousal);
      } else {
        key->set_word(k.word);
      }
    }
  } else if (args.word.empty() == !has_point) {
    return InvalidArgumentError("give the target as --to WORD or as --valence V --arousal A");
  } else if (has_point) {
    if (std::isnan(args.valence) || std::isnan(args.arousal)) {
      return InvalidArgumentError("--valence and --arousal go together");
    }
    h.mutable_target_point()->set_valence(args.valence);
    h.mutable_target_point()->set_arousal(args.arousal);
  } else {
    h.set_target_word(args.word);
  }
  h.set_strength(args.strength);
  if (args.keyframe_stride > 0) h.set_keyframe_stride(args.keyframe_stride);
  if (args.max_iterations > 0) h.set_max_solver_iterations(args.max_iterations);
  if (args.no_pin_feet) h.set_pin_feet(false);
  if (args.passes > 0) h.set_max_passes(args.passes);
  if (!std::isnan(args.pass_tolerance)) h.set_pass_tolerance(args.pass_tolerance);
  if (args.keep_tempo) h.set_edit_tempo(false);
  if (args.no_guidance) h.set_exemplar_guidance(false);
  if (args.no_cue_guard) h.set_cue_guard(false);
  // The server checks the values and names the field.
  auto range = [](const std::vector<double>& r, pb::CoefficientRange* out) {
    if (r.size() != 2) return;
    out->set_min(r[0]);
    out->set_max(r[1]);
  };
  range(args.ranges.pelvis, h.mutable_pelvis_range());
  range(args.ranges.torso, h.mutable_torso_range());
  range(args.ranges.hand, h.mutable_hand_range());
  range(args.ranges.tempo, h.mutable_tempo_range());
  CIRCUMPLEX_ASSIGN_OR_RETURN(const EditRegion region, client::EditRegionFromFlags(args.region));
  if (!region.IsWhole()) {
    pb::EditRegion* r = h.mutable_region();
    r->set_start_s(region.start_s);
    r->set_end_s(region.end_s);
    r->set_blend_in_s(region.blend_in_s);
    r->set_blend_out_s(region.blend_out_s);
    for (int i = 0; i < kNumBodyRegions; ++i) {
      if (region.Has(static_cast<BodyRegion>(i)))
        r->add_body_parts(static_cast<pb::BodyRegion>(i + 1));
    }
  }
  return h;
}

// To `out`: stdout, or stderr when stdout carries the BVH.
void PrintSummary(std::FILE* out, const pb::StylizeSummary& s, const std::string& output,
                  int frames) {
  auto point = [out](const char* name, const pb::AffectPoint& p, const std::string& word) {
    std::fprintf(out, "  %-10s valence %+.3f, arousal %+.3f  '%s'\n", name, p.valence(),
                 p.arousal(), word.c_str());
  };
  std::fprintf(out, "%s -> %s\n", s.clip_id().c_str(), s.target_word().c_str());
  point("before", s.input(), s.input_word());
  point("target", s.target(), s.target_word());
  point("achieved", s.achieved(), s.achieved_word());
  const double before = std::hypot(s.target().valence() - s.input().valence(),
                                   s.target().arousal() - s.input().arousal());
  const double after = std::hypot(s.target().valence() - s.achieved().valence(),
                                  s.target().arousal() - s.achieved().arousal());
  std::fprintf(out, "  distance   to target %.3f -> %.3f\n", before, after);
  std::fprintf(out, "  duration   %.2f s -> %.2f s (tempo %.2f%s%s, %d pass%s)\n",
               s.input_duration_s(), s.output_duration_s(), s.tempo(),
               s.tempo_held().empty() ? "" : ", held: ", s.tempo_held().c_str(), s.passes(),
               s.passes() == 1 ? "" : "es");
  std::fputs(client::ExplanationText(s, "  ").c_str(), out);
  const pb::StageSeconds& t = s.seconds();
  std::fprintf(out,
               "  seconds    analysis %.2f, rules %.2f, ik %.2f, interpolation %.2f, "
               "validation %.2f, total %.2f (queued %.2f)\n",
               t.analysis_s(), t.rules_s(), t.ik_s(), t.interpolation_s(), t.validation_s(),
               t.total_s(), s.queue_s());
  std::fprintf(out, "  wrote      %s (%d frames)\n", output.c_str(), frames);
}

// AnalyzeEmotion of an upload, for the input's timeline.
grpc::Status Analyze(pb::StylizerService::Stub& stub, const ClipUpload& upload,
                     const ConnectionFlags& connection, pb::AnalyzeEmotionResponse* report) {
  grpc::ClientContext context;
  SetDeadline(&context, DeadlineSeconds(connection, kAnalyzeDeadlineS));
  return CallAnalyze(stub, &context, AnalyzeRequests(upload, 1), report);
}

int RunStylize(const StylizeArgs& args, const ConnectionFlags& connection) {
  Result<pb::StylizeHeader> options = BuildOptions(args);
  if (!options.ok()) return ReportLocalError(options.status());
  // Before anything is read or sent: the page cannot be written.
  if (!args.preview.empty() && !preview::PageBuiltIn()) {
    return ReportLocalError(preview::PageUnavailable("this circumplex"));
  }
  Result<ClipUpload> upload = LoadClipUpload(args.file, args.upload);
  if (!upload.ok()) return ReportLocalError(upload.status());

  auto channel = MakeChannel(connection);
  auto stub = pb::StylizerService::NewStub(channel);
  pb::AnalyzeEmotionResponse input_report;
  if (!args.plot.empty() || !args.preview.empty()) {
    const grpc::Status s = Analyze(*stub, *upload, connection, &input_report);
    if (!s.ok()) {
      return ReportRpcError("AnalyzeEmotion", s, channel.get(), connection,
                            DeadlineSeconds(connection, kAnalyzeDeadlineS));
    }
  }

  grpc::ClientContext context;
  const double deadline_s = DeadlineSeconds(connection, kDefaultDeadlineS);
  SetDeadline(&context, deadline_s);
  StylizeOutcome outcome;
  grpc::Status status;
  {
    ProgressBar bar(!args.no_progress && !connection.json);
    status = CallStylize(
        *stub, &context, StylizeRequests(*upload, *options),
        [&bar](const pb::Progress& p) { bar.Update(StageName(p.stage()), p.fraction()); },
        &outcome);
  }
  if (!status.ok()) return ReportRpcError("Stylize", status, channel.get(), connection, deadline_s);

  const int frames = outcome.output->num_frames;
  const std::string output_name = client::OutputName(args.output);
  // The result first: a plot that fails afterwards must not lose it.
  const Status wrote = client::WriteBvhOutput(args.output, *outcome.output);
  if (!wrote.ok()) return ReportLocalError(wrote);
  if (!args.plot.empty()) {
    const std::string title =
        upload->header.clip_id() + " \u2192 " +
        (outcome.summary.asked_curve_size() > 0 ? "an emotion curve"
                                                : outcome.summary.target_word());
    const Status written = plot::WriteSvgFile(
        args.plot, plot::RenderCircumplexSvg(StylizePlot(outcome.summary, &input_report, title)));
    if (!written.ok()) {
      std::fprintf(stderr, "note: %s was written; only the plot failed\n", output_name.c_str());
      return ReportLocalError(written);
    }
  }
  size_t page_bytes = 0;
  if (!args.preview.empty()) {
    const Result<size_t> page = WriteStylizePreview(
        args.preview, {&*upload, client::InputName(args.file), &input_report, &*outcome.output,
                       output_name, &outcome.summary, connection.server});
    if (!page.ok()) {
      std::fprintf(stderr, "note: %s was written; only the preview failed\n", output_name.c_str());
      return ReportLocalError(page.status());
    }
    page_bytes = *page;
  }

  if (connection.json) {
    std::printf("%s\n", ToJson(outcome.summary).c_str());
  } else {
    std::FILE* out = client::IsStdio(args.output) ? stderr : stdout;
    PrintSummary(out, outcome.summary, output_name, frames);
    if (!args.plot.empty()) std::fprintf(out, "  plot       %s\n", args.plot.c_str());
    if (!args.preview.empty()) {
      std::fprintf(out, "  preview    %s (%.1f MB)\n", args.preview.c_str(), page_bytes / 1e6);
    }
  }
  return kExitOk;
}

int RunStylizeBatch(const StylizeArgs& args, const ConnectionFlags& connection) {
  Result<pb::StylizeHeader> options = BuildOptions(args);
  if (!options.ok()) return ReportLocalError(options.status());
  BatchCall call;
  call.kind = BatchKind::kStylize;
  call.stylize = *options;
  call.upload = args.upload;
  call.deadline_s = DeadlineSeconds(connection, kDefaultDeadlineS);
  call.progress = !args.no_progress;
  return RunBatch(args.files, call, args.batch, connection);
}

}  // namespace

void AddStylizeCommand(CLI::App& app, const ConnectionFlags& connection) {
  auto args = std::make_shared<StylizeArgs>();
  CLI::App* cmd =
      app.add_subcommand("stylize", "Re-perform a clip towards another emotion (Stylize)");
  cmd->add_option("file", args->files,
                  "BVH file ('-': read stdin), or several files or folders: a batch")
      ->required();
  cmd->add_option("-o,--output", args->output,
                  "Where to write the edited BVH ('-': stdout; the summary then goes to stderr); "
                  "required for one file");
  cmd->add_option("--to", args->word, "Target emotion word (happy, sad, calm, ...; see info)");
  cmd->add_option("--valence", args->valence, "Target valence, -1 (unpleasant) .. +1 (pleasant)");
  cmd->add_option("--arousal", args->arousal, "Target arousal, -1 (mild) .. +1 (intense)");
  cmd->add_option("--strength", args->strength,
                  "How far to go: 0 nothing, 1 the target, up to 2 overshoots")
      ->capture_default_str();
  cmd->add_option("--keyframe-stride", args->keyframe_stride,
                  "30 Hz frames between optimised keyframes, 1..30 (0: server default)");
  cmd->add_option("--max-iterations", args->max_iterations,
                  "Solver iterations per rule per keyframe, 1..200 (0: server default)");
  cmd->add_option("--passes", args->passes,
                  "Passes at most, 1..10: repeat the edit from the output until it analyses "
                  "within --pass-tolerance of the target (0: server default, 2)");
  cmd->add_option("--pass-tolerance", args->pass_tolerance,
                  "Distance to the target that ends the passes, 0..2 (server default 0.1)");
  cmd->add_flag("--keep-tempo", args->keep_tempo, "Do not change the tempo (keep the duration)");
  cmd->add_flag("--no-guidance", args->no_guidance,
                "When the passes miss, do not rerun them aimed at a training exemplar (the "
                "paper's edit alone)");
  cmd->add_flag("--no-cue-guard", args->no_cue_guard,
                "Let the analyser alone steer: no tempo or speed direction from the requested "
                "arousal, no pass rejected for moving a cue the wrong way");
  client::AddCoefficientRangeFlags(cmd, &args->ranges);
  client::AddEditRegionFlags(cmd, &args->region);
  client::AddCurveFlags(cmd, &args->curve);
  cmd->add_flag("--no-pin-feet", args->no_pin_feet, "Let feet move where they touch the ground");
  cmd->add_flag("--no-progress", args->no_progress, "No progress bar");
  cmd->add_option("--plot", args->plot,
                  "Also draw input, target and achieved on the circumplex into this SVG");
  cmd->add_option("--preview", args->preview,
                  "Also write an HTML page playing the input and the edit side by side, with "
                  "both timelines on the circumplex (one file, no network needed to view it)");
  AddUploadFlags(cmd, &args->upload);
  AddBatchFlags(cmd, &args->batch, BatchKind::kStylize);
  SetCommandHelpFooter(cmd, "stylize walk.bvh --to sad -o walk_sad.bvh");
  cmd->callback([args, &connection]() {
    if (IsBatch(args->files, args->batch)) {
      if (!args->output.empty()) {
        throw CLI::ValidationError("--output", "names one output; a batch writes into --out-dir");
      }
      if (!args->plot.empty()) throw CLI::ValidationError("--plot", "draws one clip, not a batch");
      if (!args->preview.empty()) {
        throw CLI::ValidationError("--preview", "shows one clip, not a batch");
      }
      SetExitCode(RunStylizeBatch(*args, connection));
      return;
    }
    if (args->output.empty()) throw CLI::RequiredError("--output");
    args->file = args->files[0];
    // Checked before anything is read or sent: a usage error (exit 2).
    if (client::IsStdio(args->preview)) {
      throw CLI::ValidationError("--preview",
                                 "needs a file name: stdout carries the summary (or the clip)");
    }
    if (connection.json && client::IsStdio(args->output)) {
      throw CLI::ValidationError(
          "--json",
          "cannot go with -o -: stdout carries the edited BVH (write it to a file to "
          "get the JSON summary)");
    }
    SetExitCode(RunStylize(*args, connection));
  });
}

}  // namespace circumplex::cli
