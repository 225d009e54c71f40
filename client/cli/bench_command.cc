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
    case Kind::kCancel: return code == grpc::StatusCode::CANCELLED || code == grpc::StatusCode::OK;
    case Kind::kMalformed: return code == grpc::StatusCode::INVALID_ARGUMENT;
    default: return code == grpc::StatusCode::OK;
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
std::vector<std::vector<pb::AnalyzeEmotionRequest>> MalformedStreams(
    const std::vector<pb::AnalyzeEmotionRequest>& good) {
  std::vector<std::vector<pb::AnalyzeEmotionRequest>> bad;
  bad.emplace_back(good.begin() + 1, good.end());  // frames before any header
  bad.push_back(good);                             // a NaN channel value
  bad.back()[1].mutable_frames()->set_values(0, std::numeric_limits<double>::quiet_NaN());
  bad.push_back(good);  // a batch at the wrong frame
  bad.back()[1].mutable_frames()->set_first_frame(7);
  bad.push_back(good);  // fewer frames than declared
  bad.back().pop_back();
  return bad;
}

// Stylize, cancelled by the client `after` into the call (unless it is over).
grpc::Status CallCancelledStylize(pb::StylizerService::Stub& stub, grpc::ClientContext* context,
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

// The kinds of call each thread cycles through: --mix, else --rpc alone.
std::vector<Kind> CallKinds(const BenchArgs& args) {
  std::vector<Kind> kinds;
  for (const std::string& name : args.mix.empty() ? std::vector<std::string>{args.rpc} : args.mix) {
    const auto* found = std::find(std::begin(kKindNames), std::end(kKindNames), name);
    kinds.push_back(static_cast<Kind>(found - std::begin(kKindNames)));
  }
  return kinds;
}

// What the report (and a connection error) calls the load: the RPC's name,
// or "mix".
std::string RpcName(const BenchArgs& args) {
  if (!args.mix.empty()) return "mix";
  if (args.rpc == "info") return "GetModelInfo";
  return args.rpc == "analyze" ? "AnalyzeEmotion" : "Stylize";
}

// Everything the client threads send, and how, built before the clock
// starts so that the figures measure the server rather than the client.
struct PreparedCalls {
  std::vector<pb::AnalyzeEmotionRequest> analyze;
  std::vector<std::vector<pb::AnalyzeEmotionRequest>> malformed;
  std::vector<pb::StylizeRequest> stylize;
  double deadline_s = 0.0;
  std::chrono::microseconds cancel_after{0};
};

// Loads the clip when any of the `used` kinds needs one (all but info do)
// and builds the requests of those kinds. Errors: no file given, or the
// file does not load.
Result<PreparedCalls> PrepareCalls(const BenchArgs& args, const ConnectionFlags& connection,
                                   const std::set<Kind>& used) {
  PreparedCalls calls;
  const bool needs_clip = used.size() > used.count(Kind::kInfo);
  if (needs_clip) {
    if (args.file.empty()) {
      return InvalidArgumentError((args.mix.empty() ? "--rpc " + args.rpc : std::string("--mix")) +
                                  " needs a BVH file");
    }
    Result<ClipUpload> upload = LoadClipUpload(args.file, args.upload);
    if (!upload.ok()) return upload.status();
    calls.analyze = AnalyzeRequests(*upload, 1);
    if (used.count(Kind::kMalformed)) calls.malformed = MalformedStreams(calls.analyze);
    if (used.count(Kind::kStylize) || used.count(Kind::kCancel)) {
      pb::StylizeHeader options;
      options.set_target_word(args.word);
      calls.stylize = StylizeRequests(*upload, options);
    }
  }
  calls.deadline_s = DeadlineSeconds(
      connection, used.count(Kind::kStylize) || used.count(Kind::kCancel) ? 600.0 : 120.0);
  calls.cancel_after = std::chrono::microseconds(std::llround(args.cancel_after_ms * 1e3));
  return calls;
}

// One connection per client thread, as separate clients would have: a
// distinct channel argument keeps gRPC from sharing the subchannel. Each
// must connect within 5 s; when one does not, reports it and returns false
// with the exit code in *exit_code.
bool OpenChannels(const BenchArgs& args, const ConnectionFlags& connection,
                  const std::string& rpc_name,
                  std::vector<std::shared_ptr<grpc::Channel>>* channels, int* exit_code) {
  for (int i = 0; i < args.concurrency; ++i) {
    grpc::ChannelArguments channel_args;
    channel_args.SetMaxReceiveMessageSize(kMaxReceiveMessageBytes);
    channel_args.SetInt("circumplex.bench_client", i);
    channels->push_back(MakeChannel(connection, channel_args));
    if (!channels->back()->WaitForConnected(std::chrono::system_clock::now() +
                                            std::chrono::seconds(5))) {
      *exit_code = ReportRpcError(
          rpc_name, grpc::Status(grpc::StatusCode::UNAVAILABLE, "no connection within 5 s"),
          channels->back().get(), connection, 5.0);
      return false;
    }
  }
  return true;
}

// One call of `kind`, its reply discarded. Client thread `thread` sends the
// broken streams in rotation, starting at its own index; *malformed_sent
// counts how many it has sent so far.
grpc::Status MakeCall(Kind kind, pb::StylizerService::Stub& stub, grpc::ClientContext* context,
                      const PreparedCalls& calls, int thread, size_t* malformed_sent) {
  if (kind == Kind::kAnalyze) {
    pb::AnalyzeEmotionResponse report;
    return CallAnalyze(stub, context, calls.analyze, &report);
  }
  if (kind == Kind::kStylize) {
    StylizeOutcome outcome;
    return CallStylize(stub, context, calls.stylize, nullptr, &outcome);
  }
  if (kind == Kind::kCancel) {
    return CallCancelledStylize(stub, context, calls.stylize, calls.cancel_after);
  }
  if (kind == Kind::kMalformed) {
    pb::AnalyzeEmotionResponse report;
    const auto& broken = calls.malformed[(thread + (*malformed_sent)++) % calls.malformed.size()];
    return CallAnalyze(stub, context, broken, &report);
  }
  pb::GetModelInfoResponse info;
  return CallGetModelInfo(stub, context, &info);
}

// Client thread `thread`: calls back to back on `channel` until `stop_at`,
// its k-th call of kind (thread + k) mod n so that every kind runs at once.
std::vector<CallRecord> RunClient(int thread, const std::shared_ptr<grpc::Channel>& channel,
                                  const std::vector<Kind>& kinds, const PreparedCalls& calls,
                                  Clock::time_point stop_at) {
  auto stub = pb::StylizerService::NewStub(channel);
  std::vector<CallRecord> mine;
  size_t malformed_sent = 0;
  for (size_t k = 0; Clock::now() < stop_at; ++k) {
    CallRecord r;
    r.kind = kinds[(thread + k) % kinds.size()];
    grpc::ClientContext context;
    SetDeadline(&context, calls.deadline_s);
    r.start = Clock::now();
    const grpc::Status status = MakeCall(r.kind, *stub, &context, calls, thread, &malformed_sent);
    r.finish = Clock::now();
    r.code = status.error_code();
    if (!status.ok()) r.message = status.error_message();
    mine.push_back(std::move(r));
  }
  return mine;
}

// Runs one client thread per channel until `stop_at` and returns every call
// they made, the warm-up's included.
std::vector<CallRecord> RunClients(const std::vector<std::shared_ptr<grpc::Channel>>& channels,
                                   const std::vector<Kind>& kinds, const PreparedCalls& calls,
                                   Clock::time_point stop_at) {
  std::mutex mu;
  std::vector<CallRecord> records;
  std::vector<std::thread> threads;
  for (int i = 0; i < static_cast<int>(channels.size()); ++i) {
    threads.emplace_back([&, i]() {
      std::vector<CallRecord> mine = RunClient(i, channels[i], kinds, calls, stop_at);
      std::lock_guard<std::mutex> lock(mu);
      records.insert(records.end(), mine.begin(), mine.end());
    });
  }
  for (std::thread& t : threads) t.join();
  return records;
}

// Status code name -> how many calls ended with it, and the first message.
using ErrorTally = std::map<std::string, std::pair<int, std::string>>;

// Per kind: every measured call's latency whatever its outcome (how long
// a cancelled or refused call takes matters too), and the outcomes.
struct KindStats {
  int calls = 0, ok = 0, expected_errors = 0, unexpected = 0;
  std::vector<double> latencies_ms;  // sorted
  ErrorTally errors;
};

// The figures of the measured calls (those started after the warm-up).
struct BenchTally {
  std::map<Kind, KindStats> by_kind;
  std::vector<double> latencies_ms;  // successful calls only, sorted
  ErrorTally errors;
  int measured = 0, failed = 0, unexpected = 0;
  double window_s = 0.0;    // from the end of the warm-up to the last call's end
  double throughput = 0.0;  // successful calls per second of the window
  double mean_ms = 0.0;     // of the successful calls
};

// Counts the calls started at or after `measure_from`, overall and per kind.
BenchTally TallyCalls(const std::vector<CallRecord>& records, Clock::time_point measure_from,
                      Clock::time_point stop_at) {
  BenchTally t;
  Clock::time_point last = stop_at;
  for (const CallRecord& r : records) {
    if (r.start < measure_from) continue;
    ++t.measured;
    last = std::max(last, r.finish);
    const double ms = std::chrono::duration<double, std::milli>(r.finish - r.start).count();
    KindStats& k = t.by_kind[r.kind];
    ++k.calls;
    k.latencies_ms.push_back(ms);
    if (r.code == grpc::StatusCode::OK) {
      t.latencies_ms.push_back(ms);
      ++k.ok;
    } else {
      ++t.failed;
      auto& e = t.errors[GrpcCodeName(r.code)];
      if (e.first++ == 0) e.second = r.message;
      auto& ke = k.errors[GrpcCodeName(r.code)];
      if (ke.first++ == 0) ke.second = r.message;
      ++(Expected(r.kind, r.code) ? k.expected_errors : k.unexpected);
    }
    if (!Expected(r.kind, r.code)) ++t.unexpected;
  }
  std::sort(t.latencies_ms.begin(), t.latencies_ms.end());
  for (auto& [kind, k] : t.by_kind) std::sort(k.latencies_ms.begin(), k.latencies_ms.end());
  t.window_s = std::chrono::duration<double>(last - measure_from).count();
  t.throughput = t.window_s > 0 ? t.latencies_ms.size() / t.window_s : 0.0;
  for (const double l : t.latencies_ms) t.mean_ms += l / t.latencies_ms.size();
  return t;
}

// {"CODE": {"count": n, "first": "message"}, ...}
nlohmann::ordered_json ErrorsJson(const ErrorTally& errors) {
  nlohmann::ordered_json by_code = nlohmann::ordered_json::object();
  for (const auto& [code, e] : errors) by_code[code] = {{"count", e.first}, {"first", e.second}};
  return by_code;
}

// The per-kind figures of a --mix run, keyed by kind name.
nlohmann::ordered_json KindsJson(const std::map<Kind, KindStats>& by_kind) {
  nlohmann::ordered_json kinds_json = nlohmann::ordered_json::object();
  for (const auto& [kind, k] : by_kind) {
    kinds_json[kKindNames[static_cast<int>(kind)]] = {{"calls", k.calls},
                                                      {"ok", k.ok},
                                                      {"expected_errors", k.expected_errors},
                                                      {"unexpected_errors", k.unexpected},
                                                      {"latency_ms",
                                                       {{"p50", Percentile(k.latencies_ms, 0.50)},
                                                        {"p90", Percentile(k.latencies_ms, 0.90)},
                                                        {"p99", Percentile(k.latencies_ms, 0.99)}}},
                                                      {"errors_by_code", ErrorsJson(k.errors)}};
  }
  return kinds_json;
}

// The report as one JSON object on stdout (--json).
void PrintJsonReport(const BenchArgs& args, const std::string& rpc_name, const BenchTally& t) {
  nlohmann::ordered_json j;
  j["rpc"] = rpc_name;
  j["file"] = args.file;
  j["concurrency"] = args.concurrency;
  j["duration_s"] = args.duration_s;
  j["warmup_s"] = args.warmup_s;
  j["window_s"] = t.window_s;
  j["calls"] = t.measured;
  j["ok"] = t.latencies_ms.size();
  j["errors"] = t.failed;
  j["unexpected_errors"] = t.unexpected;
  j["throughput_per_s"] = t.throughput;
  j["latency_ms"] = {{"p50", Percentile(t.latencies_ms, 0.50)},
                     {"p90", Percentile(t.latencies_ms, 0.90)},
                     {"p99", Percentile(t.latencies_ms, 0.99)},
                     {"mean", t.mean_ms},
                     {"max", t.latencies_ms.empty() ? 0.0 : t.latencies_ms.back()}};
  j["errors_by_code"] = ErrorsJson(t.errors);
  if (!args.mix.empty()) {
    j["mix"] = args.mix;
    j["cancel_after_ms"] = args.cancel_after_ms;
    j["kinds"] = KindsJson(t.by_kind);
  }
  std::printf("%s\n", j.dump(2).c_str());
}

// The report as text: the run, the totals, per kind for --mix, then errors.
void PrintTextReport(const BenchArgs& args, const ConnectionFlags& connection,
                     const std::string& rpc_name, const BenchTally& t) {
  std::string what = rpc_name;
  if (!args.mix.empty()) {
    what = "mix";
    for (size_t i = 0; i < args.mix.size(); ++i) what += (i ? "," : " ") + args.mix[i];
  }
  std::printf("bench %s %s: concurrency %d, %.1f s (after %.1f s warm-up) against %s\n",
              what.c_str(), args.file.c_str(), args.concurrency, args.duration_s, args.warmup_s,
              connection.server.c_str());
  std::printf("  calls       %d (%zu ok, %d errors, %d unexpected) in %.2f s\n", t.measured,
              t.latencies_ms.size(), t.failed, t.unexpected, t.window_s);
  std::printf("  throughput  %.2f calls/s\n", t.throughput);
  std::printf("  latency     p50 %.1f ms  p90 %.1f ms  p99 %.1f ms  (mean %.1f, max %.1f)\n",
              Percentile(t.latencies_ms, 0.50), Percentile(t.latencies_ms, 0.90),
              Percentile(t.latencies_ms, 0.99), t.mean_ms,
              t.latencies_ms.empty() ? 0.0 : t.latencies_ms.back());
  if (!args.mix.empty()) {
    for (const auto& [kind, k] : t.by_kind) {
      std::printf(
          "  %-10s  %d calls (%d ok, %d expected errors, %d unexpected)  p50 %.1f ms  "
          "p90 %.1f ms  p99 %.1f ms\n",
          kKindNames[static_cast<int>(kind)], k.calls, k.ok, k.expected_errors, k.unexpected,
          Percentile(k.latencies_ms, 0.50), Percentile(k.latencies_ms, 0.90),
          Percentile(k.latencies_ms, 0.99));
    }
  }
  for (const auto& [code, e] : t.errors) {
    std::printf("  error       %s x%d (first: %s)\n", code.c_str(), e.first, e.second.c_str());
  }
}

// Checks the flags, prepares the calls, opens the connections, runs the
// clients for warm-up + duration, and prints the report. Exit code 1 when
// any measured call had an unexpected outcome.
int RunBench(const BenchArgs& args, const ConnectionFlags& connection) {
  if (args.concurrency < 1 || args.duration_s <= 0 || args.warmup_s < 0 ||
      args.cancel_after_ms < 0) {
    return ReportLocalError(InvalidArgumentError(
        "--concurrency must be >= 1, --duration > 0, --warmup >= 0 and --cancel-after-ms >= 0"));
  }
  const std::vector<Kind> kinds = CallKinds(args);
  const std::string rpc_name = RpcName(args);
  const Result<PreparedCalls> calls =
      PrepareCalls(args, connection, std::set<Kind>(kinds.begin(), kinds.end()));
  if (!calls.ok()) return ReportLocalError(calls.status());
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  int exit_code = kExitOk;
  if (!OpenChannels(args, connection, rpc_name, &channels, &exit_code)) return exit_code;

  const Clock::time_point t0 = Clock::now();
  const Clock::time_point measure_from =
      t0 + std::chrono::microseconds(std::llround(args.warmup_s * 1e6));
  const Clock::time_point stop_at =
      measure_from + std::chrono::microseconds(std::llround(args.duration_s * 1e6));
  const BenchTally tally =
      TallyCalls(RunClients(channels, kinds, *calls, stop_at), measure_from, stop_at);
  if (connection.json) {
    PrintJsonReport(args, rpc_name, tally);
  } else {
    PrintTextReport(args, connection, rpc_name, tally);
  }
  return tally.unexpected == 0 ? kExitOk : kExitFailure;
}
}  // namespace

void AddBenchCommand(CLI::App& app, const ConnectionFlags& connection) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Load generator: concurrent calls for a while; throughput and p50/p90/p99");
  cmd->add_option("file", args->file, "BVH file, '-' for stdin (not needed for --rpc info)");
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
  SetCommandHelpFooter(cmd, "bench walk.bvh --rpc analyze --concurrency 2 --duration 10");
  cmd->callback([args, &connection]() { SetExitCode(RunBench(*args, connection)); });
}

}  // namespace circumplex::cli
