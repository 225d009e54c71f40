// `circumplex bench FILE.bvh [--rpc analyze|stylize|info] [--concurrency N]
//  [--duration S] [--warmup S]`: a closed-loop load generator. N client
// threads, each on its own connection, send the same prepared call back to
// back for warm-up + duration seconds; calls started during the warm-up are
// not counted. It prints throughput, latency percentiles (p50/p90/p99,
// nearest rank, of the successful calls) and errors by code.
//
// Requests are built once before the clock starts, so the figures measure
// the server (and the transport), not the client's BVH parsing. Exit code 1
// when any call failed, so scripts notice.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "client/cli/clip_upload.h"
#include "client/cli/commands.h"
#include "client/cli/rpc_calls.h"

namespace circumplex::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct BenchArgs {
  std::string file;
  std::string rpc = "analyze";
  int concurrency = 1;
  double duration_s = 10.0;
  double warmup_s = 1.0;
  std::string word = "happy";  // stylize target
  UploadFlags upload;
};

struct CallRecord {
  Clock::time_point start;
  Clock::time_point finish;
  grpc::StatusCode code = grpc::StatusCode::OK;
  std::string message;
};

double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  // Nearest rank: the smallest value with at least p of the data at or below.
  const size_t rank = static_cast<size_t>(std::ceil(p * sorted.size()));
  return sorted[std::clamp<size_t>(rank, 1, sorted.size()) - 1];
}

int RunBench(const BenchArgs& args, const ConnectionFlags& connection) {
  if (args.concurrency < 1 || args.duration_s <= 0 || args.warmup_s < 0) {
    return ReportLocalError(InvalidArgumentError(
        "--concurrency must be >= 1, --duration > 0 and --warmup >= 0"));
  }
  std::vector<pb::AnalyzeRequest> analyze;
  std::vector<pb::StylizeRequest> stylize;
  std::string rpc_name;
  if (args.rpc == "info") {
    rpc_name = "GetModelInfo";
  } else {
    if (args.file.empty()) {
      return ReportLocalError(InvalidArgumentError("--rpc " + args.rpc + " needs a BVH file"));
    }
    Result<ClipUpload> upload = LoadClipUpload(args.file, args.upload);
    if (!upload.ok()) return ReportLocalError(upload.status());
    if (args.rpc == "analyze") {
      rpc_name = "AnalyzeEmotion";
      analyze = AnalyzeRequests(*upload, 1);
    } else {
      rpc_name = "Stylize";
      pb::StylizeHeader options;
      options.set_target_word(args.word);
      stylize = StylizeRequests(*upload, options);
    }
  }
  const double deadline_s = DeadlineSeconds(connection, args.rpc == "stylize" ? 600.0 : 120.0);

  // One connection per client thread, as separate clients would have: a
  // distinct channel argument keeps gRPC from sharing the subchannel.
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  for (int i = 0; i < args.concurrency; ++i) {
    grpc::ChannelArguments channel_args;
    channel_args.SetMaxReceiveMessageSize(kMaxReceiveMessageBytes);
    channel_args.SetInt("circumplex.bench_client", i);
    channels.push_back(grpc::CreateCustomChannel(
        connection.server, grpc::InsecureChannelCredentials(), channel_args));
    if (!channels.back()->WaitForConnected(std::chrono::system_clock::now() +
                                           std::chrono::seconds(5))) {
      return ReportRpcError(
          rpc_name, grpc::Status(grpc::StatusCode::UNAVAILABLE, "no connection within 5 s"),
          channels.back().get(), connection, 5.0);
    }
  }

  const Clock::time_point t0 = Clock::now();
  const Clock::time_point measure_from =
      t0 + std::chrono::microseconds(std::llround(args.warmup_s * 1e6));
  const Clock::time_point stop_at =
      measure_from + std::chrono::microseconds(std::llround(args.duration_s * 1e6));
  std::mutex mu;
  std::vector<CallRecord> records;
  std::vector<std::thread> threads;
  for (int i = 0; i < args.concurrency; ++i) {
    threads.emplace_back([&, i]() {
      auto stub = pb::Stylizer::NewStub(channels[i]);
      std::vector<CallRecord> mine;
      while (Clock::now() < stop_at) {
        CallRecord r;
        grpc::ClientContext context;
        SetDeadline(&context, deadline_s);
        r.start = Clock::now();
        grpc::Status status;
        if (args.rpc == "analyze") {
          pb::EmotionReport report;
          status = CallAnalyze(*stub, &context, analyze, &report);
        } else if (args.rpc == "stylize") {
          StylizeOutcome outcome;
          status = CallStylize(*stub, &context, stylize, nullptr, &outcome);
        } else {
          pb::ModelInfo info;
          status = CallGetModelInfo(*stub, &context, &info);
        }
        r.finish = Clock::now();
        r.code = status.error_code();
        if (!status.ok()) r.message = status.error_message();
        mine.push_back(std::move(r));
      }
      std::lock_guard<std::mutex> lock(mu);
      records.insert(records.end(), mine.begin(), mine.end());
    });
  }
  for (std::thread& t : threads) t.join();

  std::vector<double> latencies_ms;
  std::map<std::string, std::pair<int, std::string>> errors;  // code -> count, first message
  Clock::time_point last = stop_at;
  int measured = 0, failed = 0;
  for (const CallRecord& r : records) {
    if (r.start < measure_from) continue;
    ++measured;
    last = std::max(last, r.finish);
    if (r.code == grpc::StatusCode::OK) {
      latencies_ms.push_back(std::chrono::duration<double, std::milli>(r.finish - r.start).count());
    } else {
      ++failed;
      auto& e = errors[GrpcCodeName(r.code)];
      if (e.first++ == 0) e.second = r.message;
    }
  }
  std::sort(latencies_ms.begin(), latencies_ms.end());
  const double window_s = std::chrono::duration<double>(last - measure_from).count();
  const double throughput = window_s > 0 ? latencies_ms.size() / window_s : 0.0;
  double mean_ms = 0;
  for (const double l : latencies_ms) mean_ms += l / latencies_ms.size();

  if (connection.json) {
    nlohmann::ordered_json j;
    j["rpc"] = rpc_name;
    j["file"] = args.file;
    j["concurrency"] = args.concurrency;
    j["duration_s"] = args.duration_s;
    j["warmup_s"] = args.warmup_s;
    j["window_s"] = window_s;
    j["calls"] = measured;
    j["ok"] = latencies_ms.size();
    j["errors"] = failed;
    j["throughput_per_s"] = throughput;
    j["latency_ms"] = {{"p50", Percentile(latencies_ms, 0.50)},
                       {"p90", Percentile(latencies_ms, 0.90)},
                       {"p99", Percentile(latencies_ms, 0.99)},
                       {"mean", mean_ms},
                       {"max", latencies_ms.empty() ? 0.0 : latencies_ms.back()}};
    nlohmann::ordered_json by_code = nlohmann::ordered_json::object();
    for (const auto& [code, e] : errors) by_code[code] = {{"count", e.first}, {"first", e.second}};
    j["errors_by_code"] = by_code;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("bench %s %s: concurrency %d, %.1f s (after %.1f s warm-up) against %s\n",
                rpc_name.c_str(), args.file.c_str(), args.concurrency, args.duration_s,
                args.warmup_s, connection.server.c_str());
    std::printf("  calls       %d (%zu ok, %d errors) in %.2f s\n", measured,
                latencies_ms.size(), failed, window_s);
    std::printf("  throughput  %.2f calls/s\n", throughput);
    std::printf("  latency     p50 %.1f ms  p90 %.1f ms  p99 %.1f ms  (mean %.1f, max %.1f)\n",
                Percentile(latencies_ms, 0.50), Percentile(latencies_ms, 0.90),
                Percentile(latencies_ms, 0.99), mean_ms,
                latencies_ms.empty() ? 0.0 : latencies_ms.back());
    for (const auto& [code, e] : errors) {
      std::printf("  error       %s x%d (first: %s)\n", code.c_str(), e.first, e.second.c_str());
    }
  }
  return failed == 0 ? kExitOk : kExitRefused;
}

}  // namespace

void AddBenchCommand(CLI::App& app, const ConnectionFlags& connection) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Load generator: concurrent calls for a while; throughput and p50/p90/p99");
  cmd->add_option("file", args->file, "BVH file (not needed for --rpc info)");
  cmd->add_option("--rpc", args->rpc, "analyze, stylize or info")
      ->check(CLI::IsMember({"analyze", "stylize", "info"}))
      ->capture_default_str();
  cmd->add_option("-c,--concurrency", args->concurrency, "Client threads, each one call at a time")
      ->capture_default_str();
  cmd->add_option("-d,--duration", args->duration_s, "Seconds measured")->capture_default_str();
  cmd->add_option("--warmup", args->warmup_s, "Seconds run first and not counted")
      ->capture_default_str();
  cmd->add_option("--to", args->word, "Stylize target word")->capture_default_str();
  AddUploadFlags(cmd, &args->upload);
  cmd->callback([args, &connection]() { SetExitCode(RunBench(*args, connection)); });
}

}  // namespace circumplex::cli
