// AnalyzeEmotion round trip over loopback against an in-process server, next
// to the offline engine on the same clip, so the difference is the service's
// cost (proto conversion, transfer, validation, pool hand-off).
//
// Stylize likewise: the round trip (upload, engine, streamed reply) next to
// Stylize() on the same clip and target (happy), so the ratio is the
// service's overhead (goal: at most 20% above the engine's own time).
//
// The clip is the first 680 frames (22.7 s at 30 Hz, 132 channels, 0.7 MiB
// of values) of Bandai-Namco's dance-short_normal_001, sent in batches of 128
// frames. The model is models/default.bundle when present, else the tests'
// TinyModel (analysis cost is dominated by feature extraction either way).
// Counters p50_ms / p90_ms are per-call latencies over all iterations.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>

#include "circumplex/v1/stylizer.grpc.pb.h"
#include "engine/model/analyzer.h"
#include "engine/model/bundle.h"
#include "engine/model/emotion_space.h"
#include "engine/motion/bvh.h"
#include "engine/synthesis/stylize.h"
#include "server/request_log.h"
#include "server/server.h"
#include "tests/engine/model/tiny_model.h"
#include "wire/clip_codec.h"

namespace circumplex {
namespace {

namespace pb = ::circumplex::v1;

std::shared_ptr<const Model> BenchModel() {
  const std::string path = std::string(CIRCUMPLEX_SOURCE_DIR) + "/models/default.bundle";
  if (std::filesystem::exists(path)) {
    auto m = LoadBundle(path);
    if (m.ok()) return *m;
  }
  return std::make_shared<Model>(testing::TinyModel());
}

RawBvh BenchClip() {
  auto raw = ReadBvhFile(std::string(CIRCUMPLEX_DEFAULT_DATA_DIR) +
                         "/bandai-namco-1/bvh/dataset-1_dance-short_normal_001.bvh");
  if (!raw.ok()) {
    JointDesc root;
    root.name = "root";
    return RawBvh{Skeleton::Create({root}).value(), 1.0 / 30, 0, {}};
  }
  RawBvh out = std::move(raw).value();
  out.num_frames = std::min(out.num_frames, 680);
  out.values.resize(static_cast<size_t>(out.num_frames) * out.skeleton.num_channels());
  return out;
}

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// The clip's frames as upload messages of `per_batch` frames each.
template <typename Request>
void AppendFrameBatches(const RawBvh& raw, int per_batch, std::vector<Request>* requests) {
  for (int f = 0; f < raw.num_frames; f += per_batch) {
    requests->emplace_back();
    server::FramesToProto(raw, f, std::min(per_batch, raw.num_frames - f),
                          requests->back().mutable_frames());
  }
}

void SetPercentiles(benchmark::State& state, std::vector<double> ms) {
  if (ms.empty()) return;
  std::sort(ms.begin(), ms.end());
  state.counters["p50_ms"] = ms[ms.size() / 2];
  state.counters["p90_ms"] = ms[ms.size() * 9 / 10];
}

void BM_AnalyzeOffline(benchmark::State& state) {
  const auto model = BenchModel();
  const RawBvh raw = BenchClip();
  if (raw.num_frames == 0) return state.SkipWithError("no shared data");
  std::vector<double> ms;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    auto clip = BuildClip(raw);
    auto report = AnalyzeClip(*model, *clip);
    benchmark::DoNotOptimize(report);
    ms.push_back(MillisecondsSince(start));
  }
  SetPercentiles(state, ms);
}
BENCHMARK(BM_AnalyzeOffline)->Unit(benchmark::kMillisecond)->UseRealTime();

// One in-process server with the bench model on a loopback port.
struct BenchServer {
  std::unique_ptr<server::Server> server;
  std::unique_ptr<pb::StylizerService::Stub> stub;
  std::string error;
};

BenchServer StartBenchServer() {
  BenchServer out;
  (void)server::ConfigureLogging(server::LogFormat::kText, "warn");  // no line per call
  server::Server::Options options;
  options.listen_address = "127.0.0.1:0";
  options.workers = 2;
  options.start_without_model = true;
  auto started = server::Server::BuildAndStart(options);
  if (!started.ok()) {
    out.error = std::string(started.status().message());
    return out;
  }
  out.server = std::move(started).value();
  out.server->SetModel(BenchModel(), server::BundleInfo{});
  out.stub = pb::StylizerService::NewStub(grpc::CreateChannel(
      "127.0.0.1:" + std::to_string(out.server->port()), grpc::InsecureChannelCredentials()));
  return out;
}

pb::ClipHeader BenchClipHeader(const RawBvh& raw) {
  pb::ClipHeader h;
  server::SkeletonToProto(raw.skeleton, h.mutable_skeleton());
  h.set_frame_time_s(raw.frame_time_s);
  h.set_num_frames(raw.num_frames);
  return h;
}

void BM_AnalyzeRoundTrip(benchmark::State& state) {
  const RawBvh raw = BenchClip();
  if (raw.num_frames == 0) return state.SkipWithError("no shared data");
  BenchServer bench = StartBenchServer();
  if (!bench.error.empty()) return state.SkipWithError(bench.error.c_str());
  std::vector<pb::AnalyzeEmotionRequest> requests(1);
  *requests[0].mutable_header()->mutable_clip() = BenchClipHeader(raw);
  AppendFrameBatches(raw, 128, &requests);
  std::vector<double> ms;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    grpc::ClientContext context;
    pb::AnalyzeEmotionResponse report;
    auto writer = bench.stub->AnalyzeEmotion(&context, &report);
    for (const auto& r : requests) writer->Write(r);
    writer->WritesDone();
    const grpc::Status status = writer->Finish();
    if (!status.ok()) return state.SkipWithError(status.error_message().c_str());
    ms.push_back(MillisecondsSince(start));
  }
  SetPercentiles(state, ms);
}
BENCHMARK(BM_AnalyzeRoundTrip)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StylizeOffline(benchmark::State& state) {
  const auto model = BenchModel();
  const RawBvh raw = BenchClip();
  if (raw.num_frames == 0) return state.SkipWithError("no shared data");
  StylizeOptions options;
  options.target = WordPoint(*FindWord("happy"));
  std::vector<double> ms;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    auto clip = BuildClip(raw);
    auto result = Stylize(*model, *clip, options);
    if (!result.ok()) return state.SkipWithError(result.status().ToString().c_str());
    benchmark::DoNotOptimize(result);
    ms.push_back(MillisecondsSince(start));
  }
  SetPercentiles(state, ms);
}
BENCHMARK(BM_StylizeOffline)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StylizeRoundTrip(benchmark::State& state) {
  const RawBvh raw = BenchClip();
  if (raw.num_frames == 0) return state.SkipWithError("no shared data");
  BenchServer bench = StartBenchServer();
  if (!bench.error.empty()) return state.SkipWithError(bench.error.c_str());
  std::vector<pb::StylizeRequest> requests(1);
  pb::StylizeHeader* header = requests[0].mutable_header();
  *header->mutable_clip() = BenchClipHeader(raw);
  header->set_target_word("happy");
  AppendFrameBatches(raw, 128, &requests);
  std::vector<double> ms;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    grpc::ClientContext context;
    auto stream = bench.stub->Stylize(&context);
    for (const auto& r : requests) stream->Write(r);
    stream->WritesDone();
    pb::StylizeResponse response;
    int frames = 0;  // values received
    while (stream->Read(&response)) {
      if (response.has_frames()) frames += response.frames().values_size();
    }
    const grpc::Status status = stream->Finish();
    if (!status.ok()) return state.SkipWithError(status.error_message().c_str());
    benchmark::DoNotOptimize(frames);
    ms.push_back(MillisecondsSince(start));
  }
  SetPercentiles(state, ms);
}
BENCHMARK(BM_StylizeRoundTrip)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace circumplex

// main(): bench/support/bench_main.cc (the allocator tuned as in the server
// and the CLIs, then Google Benchmark).
