// `circumplex analyze FILE.bvh [--plot FILE.svg] [--json]`: streams the clip
// (FILE "-": read from stdin) to AnalyzeEmotion (header, then frame
// batches) and prints where it sits in the circumplex: point, quadrant,
// nearest word, cluster shares and a sampled timeline (JSON: the whole
// AnalyzeEmotionResponse). --plot draws it.
//
// Many files or a folder (or --out-dir) make a batch: client/cli/batch.h.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "client/cli/batch.h"
#include "client/cli/clip_upload.h"
#include "client/cli/commands.h"
#include "client/cli/plots.h"
#include "client/cli/rpc_calls.h"

namespace circumplex::cli {
namespace {

// Analysis takes about a second per minute of motion; far beyond that the
// server is stuck or overloaded.
constexpr double kDefaultDeadlineS = 120.0;

struct AnalyzeArgs {
  std::vector<std::string> files;  // one file, or a batch
  std::string file;
  int window_stride = 1;
  double timeline_step_s = 0.5;
  std::string plot;
  UploadFlags upload;
  BatchFlags batch;
};

void PrintReport(const pb::AnalyzeEmotionResponse& r, double step_s) {
  std::printf("%s\n", r.clip_id().c_str());
  std::printf("  source     %d frames at %.3f Hz (%.2f s), %s units, body %.2f m\n",
              r.source_frames(), r.source_rate_hz(), r.duration_s(), r.unit_name().c_str(),
              r.body_height_m());
  std::printf("  emotion    valence %+.3f, arousal %+.3f: Q%d %s, nearest word '%s'\n",
              r.point().valence(), r.point().arousal(), static_cast<int>(r.quadrant()),
              r.quadrant_name().c_str(), r.nearest_word().c_str());
  std::printf("  polar      radius %.3f, angle %.1f deg\n", r.radius(), r.angle_deg());
  if (r.has_confidence()) {
    std::printf("  confidence %.2f (novelty %.2f: distance to the nearest training clip, %s)\n",
                r.confidence(), r.novelty(),
                r.novelty() <= 1.5 ? "like the training data" : "unlike the training data");
  }
  std::printf("  clusters  ");
  for (int c = 0; c < r.cluster_occupancy_size(); ++c) {
    std::printf(" %d:%.0f%%", c, 100 * r.cluster_occupancy(c));
  }
  std::printf("\n  timeline   %d windows%s\n", r.timeline_size(), step_s > 0 ? " (sampled)" : "");
  std::printf("  %9s %8s %8s %7s\n", "time_s", "valence", "arousal", "cluster");
  double next_s = -1e300;
  for (const pb::WindowEmotion& w : r.timeline()) {
    if (step_s > 0 && w.time_s() < next_s - 1e-9) continue;
    next_s = w.time_s() + step_s;
    std::printf("  %9.2f %+8.3f %+8.3f %7d\n", w.time_s(), w.point().valence(), w.point().arousal(),
                w.cluster());
  }
}

int RunAnalyze(const AnalyzeArgs& args, const ConnectionFlags& connection) {
  Result<ClipUpload> upload = LoadClipUpload(args.file, args.upload);
  if (!upload.ok()) return ReportLocalError(upload.status());
  const auto requests = AnalyzeRequests(*upload, args.window_stride);

  auto channel = MakeChannel(connection);
  auto stub = pb::StylizerService::NewStub(channel);
  grpc::ClientContext context;
  const double deadline_s = DeadlineSeconds(connection, kDefaultDeadlineS);
  SetDeadline(&context, deadline_s);
  pb::AnalyzeEmotionResponse report;
  const grpc::Status status = CallAnalyze(*stub, &context, requests, &report);
  if (!status.ok()) {
    return ReportRpcError("AnalyzeEmotion", status, channel.get(), connection, deadline_s);
  }
  if (connection.json) {
    std::printf("%s\n", ToJson(report).c_str());
  } else {
    PrintReport(report, args.timeline_step_s);
  }
  if (!args.plot.empty()) {
    const Status written = plot::WriteSvgFile(
        args.plot, plot::RenderCircumplexSvg(AnalysisPlot(report, report.clip_id())));
    if (!written.ok()) return ReportLocalError(written);
    if (!connection.json) std::printf("  plot       %s\n", args.plot.c_str());
  }
  return kExitOk;
}

int RunAnalyzeBatch(const AnalyzeArgs& args, const ConnectionFlags& connection) {
  BatchCall call;
  call.kind = BatchKind::kAnalyze;
  call.window_stride = args.window_stride;
  call.upload = args.upload;
  call.deadline_s = DeadlineSeconds(connection, kDefaultDeadlineS);
  call.progress = !args.batch.no_progress;
  return RunBatch(args.files, call, args.batch, connection);
}

}  // namespace

void AddAnalyzeCommand(CLI::App& app, const ConnectionFlags& connection) {
  auto args = std::make_shared<AnalyzeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "analyze", "Where a clip's motion sits in the circumplex (AnalyzeEmotion)");
  cmd->add_option("file", args->files,
                  "BVH file ('-': read stdin), or several files or folders: a batch")
      ->required();
  cmd->add_option("--window-stride", args->window_stride,
                  "30 Hz frames between timeline windows, 1..1000")
      ->capture_default_str();
  cmd->add_option("--timeline-step", args->timeline_step_s,
                  "Text output: seconds between printed timeline rows (0: every window)")
      ->capture_default_str();
  cmd->add_option("--plot", args->plot, "Also draw the circumplex into this SVG file");
  AddUploadFlags(cmd, &args->upload);
  AddBatchFlags(cmd, &args->batch, BatchKind::kAnalyze);
  SetCommandHelpFooter(cmd, "analyze walk.bvh --plot walk.svg");
  cmd->callback([args, &connection]() {
    if (IsBatch(args->files, args->batch)) {
      if (!args->plot.empty()) throw CLI::ValidationError("--plot", "draws one clip, not a batch");
      SetExitCode(RunAnalyzeBatch(*args, connection));
      return;
    }
    args->file = args->files[0];
    SetExitCode(RunAnalyze(*args, connection));
  });
}

}  // namespace circumplex::cli
