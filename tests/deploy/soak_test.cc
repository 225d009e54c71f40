// Soak: `circumplex bench` with 8 concurrent streams mixing analyze,
// stylize, client-cancelled and malformed calls against one server for
// CIRCUMPLEX_SOAK_SECONDS (default 60, the figure; CI runs the
// default). Zero unexpected outcomes, no crash, a clean SIGTERM exit, and
// the server's resident memory (VmRSS) at the end within 10% of its value
// after a warm-up of the same load (CIRCUMPLEX_SOAK_WARMUP_SECONDS, default
// 30), both read as the load stops: memory that grows with the number of
// calls served is a leak, even one that is freed at exit and so invisible
// to LeakSanitizer. The warm-up is long because glibc's per-thread arenas
// keep growing for a while (VmRSS 97, 110, 116 MB at 5, 10, 30 s of this
// load, then 119 MB at 85 s); the test runs alone (RUN_SERIAL), since under
// other tests' load it once measured +10.04%. What the server holds once
// idle, after returning its free memory, is printed beside it.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/client/server_process.h"
#include "tests/support/child_process.h"
#include "tests/support/run_command.h"
#include "tests/support/time_scale.h"

namespace circumplex {
namespace {

using testing::ChildProcess;

double EnvSeconds(const char* name, double fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  char* end = nullptr;
  const double s = std::strtod(v, &end);
  if (end == v || *end != '\0' || !(s > 0)) {
    ADD_FAILURE() << name << " must be a positive number of seconds, got '" << v << "'";
    return fallback;
  }
  return s;
}

// ASan's quarantine and shadow memory grow with the number of allocations
// for a long while, so the memory bound means nothing there.
constexpr bool kUnderAsan = testing::kUnderAsan;

constexpr char kMix[] = "analyze,stylize,cancel,malformed";

nlohmann::json Bench(const std::string& address, double seconds, int* exit_code) {
  const auto r =
      testing::RunCommand(testing::ClientTool() + " bench --json --mix " + kMix +
                          " -c 8 --warmup 0 --cancel-after-ms 150 -d " + std::to_string(seconds) +
                          " " + testing::SampleClip() + " --server " + address);
  *exit_code = r.exit_code;
  try {
    return nlohmann::json::parse(r.out);
  } catch (const std::exception&) {
    ADD_FAILURE() << "bench did not print JSON (exit " << r.exit_code << "):\n" << r.out;
    return {};
  }
}

// The server returns free memory to the kernel once idle this long
// (--idle-trim-ms, server/idle_memory_trimmer.h); the idle figures are
// printed, not checked: what malloc_trim can release depends on where live
// blocks sit (73 to 87 MB over runs of this load).
constexpr int kIdleTrimMs = 300;

// VmRSS once the load has stopped and the server has trimmed.
long IdleResidentKiB(testing::ChildProcess& server) {
  std::this_thread::sleep_for(std::chrono::milliseconds(6 * kIdleTrimMs));
  return server.ResidentKiB();
}

TEST(Soak, MixedLoadForMinutesWithoutErrorsCrashOrGrowth) {
  const double seconds = EnvSeconds("CIRCUMPLEX_SOAK_SECONDS", 60);
  const double warmup = EnvSeconds("CIRCUMPLEX_SOAK_WARMUP_SECONDS", 30);
  std::string error;
  int port = 0;
  const std::string log =
      ::testing::TempDir() + "/soak-server-" + std::to_string(getpid()) + ".log";
  auto server =
      testing::StartServerProcess({"--workers", "2", "--idle-trim-ms", std::to_string(kIdleTrimMs)},
                                  log, std::chrono::seconds(120), &port, &error);
  ASSERT_NE(server, nullptr) << error;
  const std::string address = "127.0.0.1:" + std::to_string(port);
  const long rss_start = server->ResidentKiB();

  int code = -1;
  const nlohmann::json warm = Bench(address, warmup, &code);
  ASSERT_EQ(code, 0) << warm.dump(2);
  ASSERT_TRUE(server->Running()) << server->Stderr();
  const long rss_warm = server->ResidentKiB();
  const long idle_warm = IdleResidentKiB(*server);

  const nlohmann::json soak = Bench(address, seconds, &code);
  ASSERT_TRUE(server->Running()) << "the server died under load:\n" << server->Stderr();
  const long rss_end = server->ResidentKiB();
  const long idle_end = IdleResidentKiB(*server);
  EXPECT_EQ(code, 0) << soak.dump(2);
  ASSERT_TRUE(soak.contains("kinds")) << soak.dump(2);
  EXPECT_EQ(soak["unexpected_errors"], 0) << soak.dump(2);
  for (const char* kind : {"analyze", "stylize", "cancel", "malformed"}) {
    ASSERT_TRUE(soak["kinds"].contains(kind)) << soak.dump(2);
    const auto& k = soak["kinds"][kind];
    EXPECT_GT(k["calls"].get<int>(), 0) << kind;
    EXPECT_EQ(k["unexpected_errors"], 0) << kind << ": " << k.dump(2);
  }
  // The failures were real refusals, not something else that happens to be
  // expected: malformed calls never succeed, cancelled ones mostly do not.
  EXPECT_EQ(soak["kinds"]["malformed"]["ok"], 0);
  EXPECT_GT(soak["kinds"]["malformed"]["expected_errors"].get<int>(), 0);
  EXPECT_GT(soak["kinds"]["cancel"]["expected_errors"].get<int>(), 0);
  EXPECT_GT(soak["kinds"]["analyze"]["ok"].get<int>(), 0);
  EXPECT_GT(soak["kinds"]["stylize"]["ok"].get<int>(), 0);

  const double growth = rss_warm > 0 ? double(rss_end - rss_warm) / rss_warm : 0.0;
  std::printf(
      "soak %.0f s (after %.0f s warm-up), 8 streams, mix %s: %d calls (%d ok, %d "
      "expected errors, %d unexpected), p50 %.1f ms p90 %.1f ms p99 %.1f ms of the "
      "successful calls\n",
      seconds, warmup, kMix, soak["calls"].get<int>(), soak["ok"].get<int>(),
      soak["errors"].get<int>() - soak["unexpected_errors"].get<int>(),
      soak["unexpected_errors"].get<int>(), soak["latency_ms"]["p50"].get<double>(),
      soak["latency_ms"]["p90"].get<double>(), soak["latency_ms"]["p99"].get<double>());
  for (const auto& [kind, k] : soak["kinds"].items()) {
    std::printf("  %-9s %4d calls %4d ok %4d expected errors  p50 %.1f p90 %.1f p99 %.1f ms\n",
                kind.c_str(), k["calls"].get<int>(), k["ok"].get<int>(),
                k["expected_errors"].get<int>(), k["latency_ms"]["p50"].get<double>(),
                k["latency_ms"]["p90"].get<double>(), k["latency_ms"]["p99"].get<double>());
  }
  std::printf("  VmRSS: %ld KiB at start, %ld KiB after warm-up, %ld KiB at the end (%+.1f%%)\n",
              rss_start, rss_warm, rss_end, 100.0 * growth);
  std::printf(
      "  VmRSS once idle (free memory returned): %ld KiB after warm-up, %ld KiB at the "
      "end\n",
      idle_warm, idle_end);
  ASSERT_GT(rss_warm, 0);
  if (kUnderAsan) {
    std::printf("  (ASan build: the 10%% memory bound is not checked)\n");
  } else {
    EXPECT_LE(std::abs(growth), 0.10)
        << "VmRSS " << rss_warm << " KiB after warm-up, " << rss_end << " KiB at the end";
  }
  // No crash, and a clean exit: SIGTERM shuts down gracefully with exit 0
  // (under ASan, LeakSanitizer runs at exit and fails it on a leak).
  EXPECT_EQ(server->Kill(SIGTERM), 0) << server->Stderr();
}

}  // namespace
}  // namespace circumplex
