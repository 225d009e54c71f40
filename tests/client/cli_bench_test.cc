// `circumplex bench`, the load generator, against real servers: its figures
// are consistent, overload shows up as counted errors, and (opt-in, since
// the figure depends on the machine being otherwise idle) two engine
// workers give at least 1.7x the throughput of one on two cores.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/client/server_process.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::ClientTool;
using testing::RunCommand;
using testing::SampleClip;

nlohmann::json Bench(const testing::ServerProcess& server, const std::string& args,
                     int* exit_code = nullptr) {
  const auto r =
      RunCommand(ClientTool() + " bench --json " + args + " --server " + server.address());
  if (exit_code != nullptr) *exit_code = r.exit_code;
  try {
    return nlohmann::json::parse(r.out);
  } catch (const std::exception&) {
    ADD_FAILURE() << "not JSON: " << r.out;
    return {};
  }
}

TEST(CliBenchValidity, RefusesBadSettingsAndSaysWhenTheServerIsDown) {
  const auto zero = RunCommand(ClientTool() + " bench " + SampleClip() + " -c 0");
  EXPECT_EQ(zero.exit_code, 1) << zero.out;
  EXPECT_NE(zero.out.find("--concurrency must be >= 1"), std::string::npos) << zero.out;
  const auto no_file = RunCommand(ClientTool() + " bench --rpc analyze");
  EXPECT_EQ(no_file.exit_code, 1) << no_file.out;
  EXPECT_NE(no_file.out.find("needs a BVH file"), std::string::npos) << no_file.out;
  const auto rpc = RunCommand(ClientTool() + " bench --rpc fly " + SampleClip());
  EXPECT_EQ(rpc.exit_code, 2) << rpc.out;  // not one of CLI11's choices: usage
  const auto down = RunCommand(ClientTool() + " bench " + SampleClip() +
                               " -d 1 --server 127.0.0.1:" + std::to_string(testing::UnusedPort()));
  EXPECT_EQ(down.exit_code, 75) << down.out;
  EXPECT_NE(down.out.find("error: cannot reach the circumplex server"), std::string::npos)
      << down.out;
}

TEST(CliBench, FiguresAreConsistent) {
  std::string error;
  auto server = testing::ServerProcess::Start({"--workers", "2"}, &error);
  ASSERT_NE(server, nullptr) << error;
  int code = -1;
  const auto j = Bench(*server, SampleClip() + " -c 2 -d 1.5 --warmup 0.3", &code);
  EXPECT_EQ(code, 0) << j.dump(2);
  EXPECT_EQ(j["rpc"], "AnalyzeEmotion");
  EXPECT_EQ(j["concurrency"], 2);
  EXPECT_EQ(j["errors"], 0) << j.dump(2);
  const int ok = j["ok"];
  EXPECT_GE(ok, 2);
  EXPECT_EQ(j["calls"], ok);
  const auto& l = j["latency_ms"];
  EXPECT_GT(l["p50"].get<double>(), 0.0);
  EXPECT_LE(l["p50"].get<double>(), l["p90"].get<double>());
  EXPECT_LE(l["p90"].get<double>(), l["p99"].get<double>());
  EXPECT_LE(l["p99"].get<double>(), l["max"].get<double>());
  EXPECT_NEAR(j["throughput_per_s"].get<double>(), ok / j["window_s"].get<double>(), 1e-9);
  EXPECT_GE(j["window_s"].get<double>(), 1.5);

  // Text output names the percentiles.
  const auto text = RunCommand(ClientTool() + " bench --rpc info -c 1 -d 0.5 --warmup 0 --server " +
                               server->address());
  EXPECT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("bench GetModelInfo"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("  latency     p50 "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find(" p90 "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find(" p99 "), std::string::npos) << text.out;
}

TEST(CliBench, OverloadIsCountedByCode) {
  // One worker and no queue: with four clients, most calls are refused.
  std::string error;
  auto server = testing::ServerProcess::Start({"--workers", "1", "--queue-length", "0"}, &error);
  ASSERT_NE(server, nullptr) << error;
  int code = -1;
  const auto j = Bench(*server, SampleClip() + " -c 4 -d 1.5 --warmup 0", &code);
  EXPECT_EQ(code, 1) << j.dump(2);
  EXPECT_GT(j["errors"].get<int>(), 0) << j.dump(2);
  ASSERT_TRUE(j["errors_by_code"].contains("RESOURCE_EXHAUSTED")) << j.dump(2);
  EXPECT_NE(j["errors_by_code"]["RESOURCE_EXHAUSTED"]["first"].get<std::string>().find("busy"),
            std::string::npos);
  EXPECT_EQ(j["calls"].get<int>(), j["ok"].get<int>() + j["errors"].get<int>());
}

// Opt-in: CIRCUMPLEX_PERF_TESTS=1 (needs the two cores to itself).
// Stylize calls, so the engine's pool is what scales: analyze calls of the
// sample take ~2.5 ms, and there the client and gRPC threads sharing the
// same two cores dominate (measured 402 vs 442 calls/s, 1.1x).
TEST(CliBenchScaling, TwoWorkersGiveAtLeast1Point7TimesOne) {
  const char* perf = std::getenv("CIRCUMPLEX_PERF_TESTS");
  if (perf == nullptr || std::string(perf) != "1") {
    GTEST_SKIP() << "set CIRCUMPLEX_PERF_TESTS=1 to measure worker scaling (needs an idle "
                    "machine)";
  }
  if (std::thread::hardware_concurrency() < 2) GTEST_SKIP() << "needs 2 cores";
  double throughput[3] = {0, 0, 0};
  for (const int workers : {1, 2}) {
    std::string error;
    auto server = testing::ServerProcess::Start({"--workers", std::to_string(workers)}, &error);
    ASSERT_NE(server, nullptr) << error;
    const auto j = Bench(*server, SampleClip() + " --rpc stylize -c 2 -d 10 --warmup 2");
    EXPECT_EQ(j["errors"], 0) << j.dump(2);
    throughput[workers] = j["throughput_per_s"].get<double>();
    std::printf("workers %d: %.2f calls/s, p50 %.1f ms, p90 %.1f ms, p99 %.1f ms\n", workers,
                throughput[workers], j["latency_ms"]["p50"].get<double>(),
                j["latency_ms"]["p90"].get<double>(), j["latency_ms"]["p99"].get<double>());
  }
  EXPECT_GE(throughput[2], 1.7 * throughput[1])
      << "1 worker " << throughput[1] << "/s, 2 workers " << throughput[2] << "/s";
}

}  // namespace
}  // namespace circumplex
