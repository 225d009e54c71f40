// `circumplex info [--json]`: the server's model bundle (hash, training
// data, evaluation), the emotion words a target may name, and the limits it
// enforces (GetModelInfo).
#include <cstdio>
#include <string>

#include "client/cli/commands.h"
#include "client/cli/rpc_calls.h"

namespace circumplex::cli {
namespace {

constexpr double kDefaultDeadlineS = 10.0;

std::string Join(const google::protobuf::RepeatedPtrField<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

void PrintInfo(const pb::GetModelInfoResponse& m) {
  std::printf("server     %s\n", m.server_version().c_str());
  std::printf("bundle     %s, %lld bytes, format %d, feature schema %d\n", m.bundle_hash().c_str(),
              static_cast<long long>(m.bundle_bytes()), m.bundle_format_version(),
              m.feature_schema_version());
  const pb::TrainingSummary& t = m.training();
  std::printf("training   %d clips, %d windows, %d pose clusters, %.0f Hz, %d-frame windows\n",
              t.num_clips(), t.num_windows(), t.num_clusters(), t.analysis_rate_hz(),
              t.window_frames());
  std::printf("  groups   %s\n", Join(t.groups()).c_str());
  std::printf("  labels   %s\n", Join(t.labels()).c_str());
  for (const pb::EmotionCenterInfo& e : m.emotions()) {
    std::printf("  %-10s (%+.2f, %+.2f) from %d clips\n", e.label().c_str(), e.point().valence(),
                e.point().arousal(), e.num_clips());
  }
  if (m.has_evaluation()) {
    const pb::EvaluationSummary& ev = m.evaluation();
    std::printf(
        "evaluation leave-one-group-out, %d folds: mean distance %.3f (baseline %.3f), "
        "quadrant accuracy %.0f%% (baseline %.0f%%)\n",
        ev.num_folds(), ev.overall().mean_distance(), ev.baseline_overall().mean_distance(),
        100 * ev.overall().quadrant_accuracy(), 100 * ev.baseline_overall().quadrant_accuracy());
  }
  std::printf("words      ");
  for (int i = 0; i < m.emotion_words_size(); ++i) {
    std::printf("%s%s", i ? ", " : "", m.emotion_words(i).name().c_str());
  }
  const pb::ServerLimits& l = m.limits();
  std::printf(
      "\nlimits     %d frames, %d joints, %lld values, %.0f s per clip; messages up to "
      "%lld bytes, BVH text up to %lld bytes\n",
      l.max_frames(), l.max_joints(), static_cast<long long>(l.max_values()), l.max_clip_seconds(),
      static_cast<long long>(l.max_message_bytes()),
      static_cast<long long>(l.max_bvh_text_bytes()));
  std::printf("workers    %d engine threads, %d queue slots, default deadline %lld ms\n",
              l.workers(), l.queue_length(), static_cast<long long>(l.default_deadline_ms()));
}

int RunInfo(const ConnectionFlags& connection) {
  auto channel = MakeChannel(connection);
  auto stub = pb::StylizerService::NewStub(channel);
  grpc::ClientContext context;
  const double deadline_s = DeadlineSeconds(connection, kDefaultDeadlineS);
  SetDeadline(&context, deadline_s);
  pb::GetModelInfoResponse info;
  const grpc::Status status = CallGetModelInfo(*stub, &context, &info);
  if (!status.ok()) {
    return ReportRpcError("GetModelInfo", status, channel.get(), connection, deadline_s);
  }
  if (connection.json) {
    std::printf("%s\n", ToJson(info).c_str());
  } else {
    PrintInfo(info);
  }
  return kExitOk;
}

}  // namespace

void AddInfoCommand(CLI::App& app, const ConnectionFlags& connection) {
  CLI::App* cmd = app.add_subcommand(
      "info", "The server's model bundle, emotion words and limits (GetModelInfo)");
  SetCommandHelpFooter(cmd, "info --server localhost:50051");
  cmd->callback([&connection]() { SetExitCode(RunInfo(connection)); });
}

}  // namespace circumplex::cli
