// The in-flight byte budget under a flood, against the real binary: 24
// concurrent uploads of a large valid clip to a server whose budget holds
// two of them. The excess is refused at its header (RESOURCE_EXHAUSTED), the
// rest succeed with the result the clip gets alone, health answers
// throughout, the server's peak resident memory stays under its start +
// the budget + a stated allowance, and after each flood the live heap is
// back where it was (no leak).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "server/inflight_budget.h"
#include "tests/server/health_probe.h"
#include "tests/server/server_child.h"
#include "tests/server/server_test_util.h"
#include "tests/support/error_details.h"

namespace circumplex {
namespace {

namespace pb = ::circumplex::v1;
using testing::BandaiClip;
using testing::LoadRaw;

// GCC says __SANITIZE_*__; clang (scripts/sanitize's ASan tree) says
// __has_feature.
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define CIRCUMPLEX_TEST_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CIRCUMPLEX_TEST_SANITIZED 1
#endif

#if defined(CIRCUMPLEX_TEST_SANITIZED)
// Sanitizers replace the allocator, shadow every byte and slow the engine
// many times over: a shorter clip, and no bounds on memory.
constexpr bool kSanitized = true;
constexpr int kFrames = 3000;
#else
constexpr bool kSanitized = false;
constexpr int kFrames = 20000;  // 2.64 M values, 21 MB decoded
#endif
constexpr int kUploads = 24;
// What the server may hold beyond its start and its budget: the messages of
// uploads being refused (one 4 MiB message each at most, a few at once)
// and the allocator's slack.
constexpr int64_t kAllowanceBytes = int64_t{96} << 20;
// Live heap a flood may leave behind without leaking (0.3 MiB measured);
// one leaked clip of this test would be 21 MB decoded, far more resident.
constexpr int64_t kHeapAllowanceBytes = int64_t{8} << 20;
// Resident memory a flood may leave behind without leaking: the engine's
// allocator tuning keeps the free tops of the worker threads' arenas
// (malloc_trim does not return them), up to 80 MiB more than the start
// here, run to run, while the live heap is back to within 0.3 MiB.
constexpr int64_t kRetainedAllowanceBytes = int64_t{128} << 20;

// /proc/PID/status's "<key>:" in bytes, -1 when unreadable.
int64_t ProcBytes(pid_t pid, const std::string& key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::stoll(line.substr(key.size() + 1)) * 1024;
  }
  return -1;
}

// The clip's frames repeated to `frames`.
RawBvh Tiled(const RawBvh& raw, int frames) {
  RawBvh out{raw.skeleton, raw.frame_time_s, frames, {}};
  const size_t channels = static_cast<size_t>(raw.skeleton.num_channels());
  out.values.reserve(channels * frames);
  for (int f = 0; f < frames; ++f) {
    const auto row =
        raw.values.begin() + static_cast<std::ptrdiff_t>((f % raw.num_frames) * channels);
    out.values.insert(out.values.end(), row, row + static_cast<std::ptrdiff_t>(channels));
  }
  return out;
}

// Resident memory once the server has been idle long enough to trim.
int64_t SettledResident(pid_t pid) {
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  return ProcBytes(pid, "VmRSS");
}

struct FloodResult {
  int served = 0, refused = 0;
  int64_t start = 0, peak = 0, end = 0;  // resident bytes
  int64_t heap_start = 0, heap_end = 0;  // live heap bytes (circumplex_heap_in_use_bytes)
};

// The server's live heap bytes, from its metrics; -1 when absent.
int64_t HeapInUse(const testing::ServerChild& child) {
  std::string status_line;
  const std::string metrics = testing::HttpGet(child.metrics_port(), "/metrics", &status_line);
  return static_cast<int64_t>(testing::MetricValue(metrics, "circumplex_heap_in_use_bytes"));
}

// The live heap once it is at or under `bound`, or after 15 s: calls and
// connections that ended are torn down a while after their clients saw
// the end (longer on a loaded machine); a leak never comes back.
int64_t HeapSettledUnder(const testing::ServerChild& child, int64_t bound) {
  int64_t heap = HeapInUse(child);
  for (int i = 0; i < 60 && heap > bound; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    heap = HeapInUse(child);
  }
  return heap;
}

// kUploads concurrent uploads, each on its own channel (as separate
// clients' connections would be), while another thread probes health.
// Every call either matches `alone` or is refused for the budget.
FloodResult Flood(const testing::ServerChild& child, const std::shared_ptr<grpc::Channel>& channel,
                  const std::vector<pb::AnalyzeEmotionRequest>& requests,
                  const testing::AnalyzeOutcome& alone) {
  FloodResult r;
  r.start = SettledResident(child.pid());
  r.heap_start = HeapInUse(child);
  std::ofstream("/proc/" + std::to_string(child.pid()) + "/clear_refs") << "5";
  std::atomic<bool> flooding{true};
  std::atomic<int> health_ok{0}, health_failed{0};
  std::thread health([&] {
    while (flooding) {
      (testing::ProbeHealth(channel, "", std::chrono::seconds(5)) == 1 ? health_ok
                                                                       : health_failed)++;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  std::vector<testing::AnalyzeOutcome> outcomes(kUploads);
  std::vector<std::thread> uploads;
  for (int i = 0; i < kUploads; ++i) {
    uploads.emplace_back([&, i] {
      // A connection of its own (a distinct channel argument keeps gRPC
      // from sharing one), closed when the upload ends. Under TSan about
      // one run in ten had one of its 48 connections fail to come up
      // ("failed to connect to all addresses"), at the session's start as
      // after; the call then waits for a connection, as a client retrying
      // UNAVAILABLE would, and what is checked is what the server answers.
      grpc::ChannelArguments args;
      args.SetInt("circumplex.test_upload", i);
      auto own = pb::StylizerService::NewStub(
          grpc::CreateCustomChannel(child.address(), grpc::InsecureChannelCredentials(), args));
      outcomes[i] = testing::Analyze(*own, requests, std::chrono::seconds(300),
                                     /*wait_for_ready=*/true);
    });
  }
  for (std::thread& t : uploads) t.join();
  flooding = false;
  health.join();
  r.peak = ProcBytes(child.pid(), "VmHWM");
  for (const testing::AnalyzeOutcome& o : outcomes) {
    if (o.status.ok()) {
      ++r.served;
      EXPECT_EQ(o.report.point().valence(), alone.report.point().valence());
      EXPECT_EQ(o.report.point().arousal(), alone.report.point().arousal());
      EXPECT_EQ(o.report.timeline_size(), alone.report.timeline_size());
    } else {
      ++r.refused;
      EXPECT_EQ(o.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
          << o.status.error_message();
      EXPECT_NE(o.status.error_message().find("in-flight budget is full"), std::string::npos)
          << o.status.error_message();
      const testing::ErrorDetails details = testing::DecodeErrorDetails(o.status);
      EXPECT_EQ(details.reason, "MEMORY_BUDGET_FULL");
      EXPECT_DOUBLE_EQ(details.retry_delay_s, 0.5);
    }
  }
  EXPECT_GE(r.served, 2);
  EXPECT_GE(r.refused, 1);
  EXPECT_GT(health_ok.load(), 0);
  EXPECT_EQ(health_failed.load(), 0);
  r.heap_end = HeapSettledUnder(child, r.heap_start + kHeapAllowanceBytes);
  r.end = SettledResident(child.pid());
  return r;
}

TEST(MemoryBudget, AFloodOfLargeUploadsIsRefusedPastTheBudget) {
  CIRCUMPLEX_REQUIRE_DATA();
  const RawBvh raw = Tiled(LoadRaw(BandaiClip("dataset-1_walk_normal_001.bvh")), kFrames);
  const int64_t values = static_cast<int64_t>(raw.num_frames) * raw.skeleton.num_channels();
  const int64_t charge = server::ChargedBytes(server::CallKind::kAnalyze, values);
  const int64_t budget = 2 * charge + charge / 2;  // two calls fit, a third does not
  std::string error;
  auto child = testing::ServerChild::Start(
      {"--bundle", testing::DefaultBundlePath(), "--workers", "2", "--queue-length", "16",
       "--max-inflight-bytes", std::to_string(budget), "--max-clip-seconds", "3600",
       "--idle-trim-ms", "200", "--metrics-port", "0", "--metrics-host", "127.0.0.1"},
      {}, &error);
  ASSERT_NE(child, nullptr) << error;
  auto channel = testing::Connect(child->port());
  auto stub = pb::StylizerService::NewStub(channel);
  const std::vector<pb::AnalyzeEmotionRequest> requests = testing::AnalyzeRequestsFor(raw, 2000);
  const testing::AnalyzeOutcome alone = testing::Analyze(*stub, requests);
  ASSERT_TRUE(alone.status.ok()) << alone.status.error_message();

  // Nothing leaks: after each flood the live heap comes back to where it
  // was before; the resident set, less closely (kRetainedAllowanceBytes).
  const FloodResult first = Flood(*child, channel, requests, alone);
  const FloodResult second = Flood(*child, channel, requests, alone);
  for (const FloodResult* f : {&first, &second}) {
    std::printf(
        "memory budget flood: %d served, %d refused; resident start %.1f MiB, peak %.1f MiB "
        "(budget %.1f MiB), end %.1f MiB; live heap %.1f -> %.1f MiB\n",
        f->served, f->refused, f->start / 1048576.0, f->peak / 1048576.0, budget / 1048576.0,
        f->end / 1048576.0, f->heap_start / 1048576.0, f->heap_end / 1048576.0);
    if (!kSanitized) {  // sanitizers replace the allocator and shadow memory
      ASSERT_GT(f->heap_start, 0);
      EXPECT_LT(f->heap_end, f->heap_start + kHeapAllowanceBytes);
      EXPECT_LT(f->peak, f->start + budget + kAllowanceBytes);
      EXPECT_LT(f->end, f->start + f->start / 10 + kRetainedAllowanceBytes);
    }
  }

  std::string status_line;
  const std::string metrics = testing::HttpGet(child->metrics_port(), "/metrics", &status_line);
  EXPECT_EQ(
      testing::MetricValue(metrics, "circumplex_admission_refusals_total{reason=\"budget_full\"}"),
      first.refused + second.refused)
      << status_line;
  EXPECT_EQ(testing::MetricValue(metrics, "circumplex_inflight_budget_bytes"), budget);
  EXPECT_EQ(testing::MetricValue(metrics, "circumplex_inflight_bytes"), 0);
  // Nothing crashed: the server still serves.
  EXPECT_TRUE(testing::Analyze(*stub, requests).status.ok());
}

}  // namespace
}  // namespace circumplex
