// `circumplex bench FILE.bvh [--rpc analyze|stylize|info] [--concurrency N]
//  [--duration S] [--warmup S] [--mix analyze,stylize,info,cancel,malformed]`:
// a closed-loop load generator. N client threads, each on its own
// connection, send prepared calls back to back for warm-up + duration
// seconds; calls started during the warm-up are not counted. It prints
// throughput, latency percentiles (p50/p90/p99, nearest rank, of the
// successful calls) and errors by code.
//
// --mix is the soak test's load: each thread cycles through the listed kinds
// (thread i's k-th call is kind (i + k) mod n, so every kind runs at once).
// Two kinds exist to fail: `cancel` is a Stylize the client cancels after
// --cancel-after-ms (expected CANCELLED, or OK had it already finished), and
// `malformed` rotates through broken AnalyzeEmotion streams (no header, a
// NaN value, a batch at the wrong frame, frames missing; expected
// INVALID_ARGUMENT). Any other outcome is an unexpected error; the figures
// are also given per kind.
//
// Requests are built once before the clock starts, so the figures measure
// the server (and the transport), not the client's BVH parsing. Exit code 1
// when any call had an unexpected outcome, so scripts notice.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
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
  std::vector<std::string> mix;  // overrides --rpc when set
  int concurrency = 1;
  double duration_s = 10.0;
  double warmup_s = 1.0;
  double cancel_after_ms = 200.0;
  std::string word = "happy";  // stylize target
  UploadFlags upload;
};

// What one call does and which outcomes are normal for it.
enum class Kind { kAnalyze, kStylize, kInfo, kCancel, kMalformed };
const char* const kKindNames[] = {"analyze", "stylize", "info", "cancel", "malformed"};

bool Expected(Kind kind, grpc::StatusCode code) {
  switch (kind) {
    case Kind::kCancel:
      return code == grpc::StatusCode::CANCELLED || code == grpc::StatusCode::OK;
    case Kind::kMalformed:
      return code == grpc::StatusCode::INVALID_ARGUMENT;
    default:
      return code == grpc::StatusCode::OK;
  }
}

struct CallRecord {
  Kind kind = Kind::kAnalyze;
  Clock::time_point start;
  Clock::time_point finish;
  grpc::StatusCode code = grpc::StatusCode::OK;
  std::string message;
};

// Broken AnalyzeEmotion streams built from a good one (header + >= 1 batch),
// each one a mistake a client could make; the server must refuse each with
// INVALID_ARGUMENT and keep serving.
std::vector<std::vector<pb::AnalyzeRequest>> MalformedStreams(
    const std::vector<pb::AnalyzeRequest>& good) {
  std::vector<std::vector<pb::AnalyzeRequest>> bad;
  bad.emplace_back(good.begin() + 1, good.end());  // frames before any header
  bad.push_back(good);                             // a NaN channel value
  bad.back()[1].mutable_frames()->set_values(0, std::numeric_limits<double>::quiet_NaN());
  bad.push_back(good);                             // a batch at the wrong frame
  bad.back()[1].mutable_frames()->set_first_frame(7);
  bad.push_back(good);                             // fewer frames than declared
  bad.back().pop_back();
  return bad;
}

// Stylize, cancelled by the client `after` into the call (unless it is over).
grpc::Status CallCancelledStylize(pb::Stylizer::Stub& stub, grpc::ClientContext* context,
                                  const std::vector<pb::StylizeRequest>& requests,
                                  std::chrono::microseconds after) {
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  std::thread canceller([&]() {
    std::unique_lock<std::mutex> lock(mu);
    if (!cv.wait_for(lock, after, [&]() { return done; })) context->TryCancel();
  });
  StylizeOutcome outcome;
  const grpc::Status status = CallStylize(stub, context, requests, nullptr, &outcome);
  {
    std::lock_guard<std::mutex> lock(mu);
    done = true;
  }
  cv.notify_one();
  canceller.join();
  return status;
}


double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  // Nearest rank: the smallest value with at least p of the data at or below.
  const size_t rank = static_cast<size_t>(std::ceil(p * sorted.size()));
  return sorted[std::clamp<size_t>(rank, 1, sorted.size()) - 1];
}

int RunBench(const BenchArgs& args, const ConnectionFlags& connection) {
  if (args.concurrency < 1 || args.duration_s <= 0 || args.warmup_s < 0 ||
      args.cancel_after_ms < 0) {
    return ReportLocalError(InvalidArgumentError(
        "--concurrency must be >= 1, --duration > 0, --warmup >= 0 and --cancel-after-ms >= 0"));
  }
  std::vector<Kind> kinds;
  for (const std::string& name : args.mix.empty() ? std::vector<std::string>{args.rpc} : args.mix) {
    const auto* found = std::find(std::begin(kKindNames), std::end(kKindNames), name);
    kinds.push_back(static_cast<Kind>(found - std::begin(kKindNames)));
  }
  const std::set<Kind> used(kinds.begin(), kinds.end());
  const bool needs_clip = used.size() > used.count(Kind::kInfo);
  std::vector<pb::AnalyzeRequest> analyze;
  std::vector<std::vector<pb::AnalyzeRequest>> malformed;
  std::vector<pb::StylizeRequest> stylize;
  std::string rpc_name;
  if (!args.mix.empty()) {
    rpc_name = "mix";
  } else if (args.rpc == "info") {
    rpc_name = "GetModelInfo";
  } else {
    rpc_name = args.rpc == "analyze" ? "AnalyzeEmotion" : "Stylize";
  }
  if (needs_clip) {
    if (args.file.empty()) {
      return ReportLocalError(InvalidArgumentError(
          (args.mix.empty() ? "--rpc " + args.rpc : std::string("--mix")) + " needs a BVH file"));
    }
    Result<ClipUpload> upload = LoadClipUpload(args.file, args.upload);
    if (!upload.ok()) return ReportLocalError(upload.status());
    analyze = AnalyzeRequests(*upload, 1);
    if (used.count(Kind::kMalformed)) malformed = MalformedStreams(analyze);
    if (used.count(Kind::kStylize) || used.count(Kind::kCancel)) {
      pb::StylizeHeader options;
      options.set_target_word(args.word);
      stylize = StylizeRequests(*upload, options);
    }
  }
  const double deadline_s =
      DeadlineSeconds(connection, used.count(Kind::kStylize) || used.count(Kind::kCancel) ? 600.0
                                                                                          : 120.0);
  const auto cancel_after = std::chrono::microseconds(std::llround(args.cancel_after_ms * 1e3));

  // One connection per client thread, as separate clients would have: a
  // distinct channel argument keeps gRPC from sharing the subchannel.
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  for (int i = 0; i < args.concurrency; ++i) {
    grpc::ChannelArguments channel_args;
    channel_args.SetMaxReceiveMessageSize(kMaxReceiveMessageBytes);
    channel_args.SetInt("circumplex.bench_client", i);
    channels.push_back(MakeChannel(connection, channel_args));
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
      size_t malformed_sent = 0;  // rotates through the broken streams
      for (size_t k = 0; Clock::now() < stop_at; ++k) {
        CallRecord r;
        r.kind = kinds[(i + k) % kinds.size()];
        grpc::ClientContext context;
        SetDeadline(&context, deadline_s);
        r.start = Clock::now();
        grpc::Status status;
        if (r.kind == Kind::kAnalyze) {
          pb::EmotionReport report;
          status = CallAnalyze(*stub, &context, analyze, &report);
        } else if (r.kind == Kind::kStylize) {
          StylizeOutcome outcome;
          status = CallStylize(*stub, &context, stylize, nullptr, &outcome);
        } else if (r.kind == Kind::kCancel) {
          status = CallCancelledStylize(*stub, &context, stylize, cancel_after);
        } else if (r.kind == Kind::kMalformed) {
          pb::EmotionReport report;
          const auto& broken = malformed[(i + malformed_sent++) % malformed.size()];
          status = CallAnalyze(*stub, &context, broken, &report);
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

  // Per kind: every measured call's latency whatever its outcome (how long
  // a cancelled or refused call takes matters too), and the outcomes.
  struct KindStats {
    int calls = 0, ok = 0, expected_errors = 0, unexpected = 0;
    std::vector<double> latencies_ms;
    std::map<std::string, std::pair<int, std::string>> errors;  // code -> count, first message
  };
  std::map<Kind, KindStats> by_kind;
  std::vector<double> latencies_ms;  // successful calls only
  std::map<std::string, std::pair<int, std::string>> errors;  // code -> count, first message
  Clock::time_point last = stop_at;
  int measured = 0, failed = 0, unexpected = 0;
  for (const CallRecord& r : records) {
    if (r.start < measure_from) continue;
    ++measured;
    last = std::max(last, r.finish);
    const double ms = std::chrono::duration<double, std::milli>(r.finish - r.start).count();
    KindStats& k = by_kind[r.kind];
    ++k.calls;
    k.latencies_ms.push_back(ms);
    if (r.code == grpc::StatusCode::OK) {
      latencies_ms.push_back(ms);
      ++k.ok;
    } else {
      ++failed;
      auto& e = errors[GrpcCodeName(r.code)];
      if (e.first++ == 0) e.second = r.message;
      auto& ke = k.errors[GrpcCodeName(r.code)];
      if (ke.first++ == 0) ke.second = r.message;
      ++(Expected(r.kind, r.code) ? k.expected_errors : k.unexpected);
    }
    if (!Expected(r.kind, r.code)) ++unexpected;
  }
  std::sort(latencies_ms.begin(), latencies_ms.end());
  for (auto& [kind, k] : by_kind) std::sort(k.latencies_ms.begin(), k.latencies_ms.end());
  const double window_s = std::chrono::duration<double>(last - measure_from).count();
  const double throughput = window_s > 0 ? latencies_ms.size() / window_s : 0.0;
  double mean_ms = 0;
  for (const double l : latencies_ms) mean_ms += l / latencies_ms.size();

  if (connection.json) {
    auto errors_json = [](const std::map<std::string, std::pair<int, std::string>>& m) {
      nlohmann::ordered_json by_code = nlohmann::ordered_json::object();
      for (const auto& [code, e] : m) by_code[code] = {{"count", e.first}, {"first", e.second}};
      return by_code;
    };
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
    j["unexpected_errors"] = unexpected;
    j["throughput_per_s"] = throughput;
    j["latency_ms"] = {{"p50", Percentile(latencies_ms, 0.50)},
                       {"p90", Percentile(latencies_ms, 0.90)},
                       {"p99", Percentile(latencies_ms, 0.99)},
                       {"mean", mean_ms},
                       {"max", latencies_ms.empty() ? 0.0 : latencies_ms.back()}};
    j["errors_by_code"] = errors_json(errors);
    if (!args.mix.empty()) {
      j["mix"] = args.mix;
      j["cancel_after_ms"] = args.cancel_after_ms;
      nlohmann::ordered_json kinds_json = nlohmann::ordered_json::object();
      for (const auto& [kind, k] : by_kind) {
        kinds_json[kKindNames[static_cast<int>(kind)]] = {
            {"calls", k.calls},
            {"ok", k.ok},
            {"expected_errors", k.expected_errors},
            {"unexpected_errors", k.unexpected},
            {"latency_ms",
             {{"p50", Percentile(k.latencies_ms, 0.50)},
              {"p90", Percentile(k.latencies_ms, 0.90)},
              {"p99", Percentile(k.latencies_ms, 0.99)}}},
            {"errors_by_code", errors_json(k.errors)}};
      }
      j["kinds"] = kinds_json;
    }
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::string what = rpc_name;
    if (!args.mix.empty()) {
      what = "mix";
      for (size_t i = 0; i < args.mix.size(); ++i) what += (i ? "," : " ") + args.mix[i];
    }
    std::printf("bench %s %s: concurrency %d, %.1f s (after %.1f s warm-up) against %s\n",
                what.c_str(), args.file.c_str(), args.concurrency, args.duration_s,
                args.warmup_s, connection.server.c_str());
    std::printf("  calls       %d (%zu ok, %d errors, %d unexpected) in %.2f s\n", measured,
                latencies_ms.size(), failed, unexpected, window_s);
    std::printf("  throughput  %.2f calls/s\n", throughput);
    std::printf("  latency     p50 %.1f ms  p90 %.1f ms  p99 %.1f ms  (mean %.1f, max %.1f)\n",
                Percentile(latencies_ms, 0.50), Percentile(latencies_ms, 0.90),
                Percentile(latencies_ms, 0.99), mean_ms,
                latencies_ms.empty() ? 0.0 : latencies_ms.back());
    if (!args.mix.empty()) {
      for (const auto& [kind, k] : by_kind) {
        std::printf("  %-10s  %d calls (%d ok, %d expected errors, %d unexpected)  p50 %.1f ms  "
                    "p90 %.1f ms  p99 %.1f ms\n",
                    kKindNames[static_cast<int>(kind)], k.calls, k.ok, k.expected_errors,
                    k.unexpected, Percentile(k.latencies_ms, 0.50),
                    Percentile(k.latencies_ms, 0.90), Percentile(k.latencies_ms, 0.99));
      }
    }
    for (const auto& [code, e] : errors) {
      std::printf("  error       %s x%d (first: %s)\n", code.c_str(), e.first, e.second.c_str());
    }
  }
  return unexpected == 0 ? kExitOk : kExitRefused;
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
  cmd->add_option("--mix", args->mix,
                  "Kinds of call each thread cycles through instead of --rpc: analyze, "
                  "stylize, info, cancel (a Stylize cancelled mid-call), malformed (broken "
                  "AnalyzeEmotion streams)")
      ->delimiter(',')
      ->check(CLI::IsMember({"analyze", "stylize", "info", "cancel", "malformed"}));
  cmd->add_option("--cancel-after-ms", args->cancel_after_ms,
                  "When --mix has cancel: how long into the call the client cancels")
      ->capture_default_str();
  cmd->add_option("--to", args->word, "Stylize target word")->capture_default_str();
  AddUploadFlags(cmd, &args->upload);
  cmd->callback([args, &connection]() { SetExitCode(RunBench(*args, connection)); });
}

}  // namespace circumplex::cli
