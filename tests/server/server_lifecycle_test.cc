// The real binary's life cycle: SIGTERM/SIGINT drain (no longer serving, no
// new calls, the call in flight finishes, exit 0; past --shutdown-grace-ms
// the call is cancelled and the exit is still 0), and hot reload on SIGHUP
// and with --watch (garbage refused while the old bundle serves on; a valid
// bundle swapped in and counted in /metrics and the log).
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "engine/model/manifest.h"
#include "tests/server/health_probe.h"
#include "tests/server/server_child.h"
#include "tests/server/server_test_util.h"

namespace circumplex::testing {
namespace {

std::string SavedBundle(const std::string& dir, const Model& model, const std::string& name) {
  const std::string path = dir + "/" + name;
  const Status saved = SaveBundle(model, path);
  EXPECT_TRUE(saved.ok()) << saved.ToString();
  return path;
}

// Replaces `path` atomically (write aside, rename), as a deploy would.
void ReplaceFile(const std::string& path, const std::string& bytes) {
  WriteWholeFile(path + ".tmp", bytes);
  std::rename((path + ".tmp").c_str(), path.c_str());
}

std::string BundleHash(pb::StylizerService::Stub& stub) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  pb::GetModelInfoResponse info;
  const grpc::Status status = stub.GetModelInfo(&context, pb::GetModelInfoRequest(), &info);
  return status.ok() ? info.bundle_hash() : "error: " + status.error_message();
}

// Polls /metrics until `prefix`'s value reaches `at_least` (10 s at most).
double WaitForMetric(int port, const std::string& prefix, double at_least) {
  double v = -1;
  for (int i = 0; i < 1000; ++i) {
    std::string status_line;
    v = MetricValue(HttpGet(port, "/metrics", &status_line), prefix);
    if (v >= at_least) return v;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return v;
}

class ServerLifecycle : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!FileExists(ServerTool())) GTEST_SKIP() << "no " << ServerTool();
    dir_ = MakeTempDir("lifecycle");
    bundle_ = SavedBundle(dir_, *TestModel(), "serving.bundle");
  }
  std::unique_ptr<ServerChild> Start(std::vector<std::string> flags) {
    flags.insert(flags.end(), {"--bundle", bundle_, "--workers", "1"});
    std::string error;
    auto child = ServerChild::Start(flags, {}, &error);
    EXPECT_NE(child, nullptr) << error;
    return child;
  }
  std::string dir_, bundle_;
};

TEST_F(ServerLifecycle, SigtermDrainsTheCallInFlightThenExitsZero) {
  CIRCUMPLEX_REQUIRE_DATA();
  auto child = Start({"--shutdown-grace-ms", "30000"});
  ASSERT_NE(child, nullptr);
  auto channel = Connect(child->port());
  auto stub = pb::StylizerService::NewStub(channel);
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  const auto requests = AnalyzeRequestsFor(raw, 16, "in-flight");
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  pb::AnalyzeEmotionResponse report;
  auto writer = stub->AnalyzeEmotion(&context, &report);
  const size_t half = requests.size() / 2;
  for (size_t i = 0; i < half; ++i) ASSERT_TRUE(writer->Write(requests[i]));
  ASSERT_EQ(ProbeHealth(channel, server::ServiceName()), 1);
  // A watcher (a balancer or probe) sees SERVING, then NOT_SERVING as soon
  // as the signal arrives, while the call in flight is still open.
  auto watch = std::make_unique<HealthWatch>(channel, server::ServiceName());
  ASSERT_EQ(watch->Next(), 1);

  child->Signal(SIGTERM);
  EXPECT_EQ(watch->Next(std::chrono::seconds(20)), 2);
  watch.reset();  // cancelled: the drain waits for the upload only
  // New calls are refused once the server stops listening, which follows
  // NOT_SERVING at once; a slow (sanitizer) build can still let a call in
  // between, so poll for the refusal, while the upload stays open.
  std::string fresh;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  do {
    fresh = BundleHash(*MakeStub(child->port()));
    if (fresh.rfind("error: ", 0) == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  } while (std::chrono::steady_clock::now() < until);
  EXPECT_EQ(fresh.rfind("error: ", 0), 0u) << "a new call was still served: " << fresh;

  // The upload in flight completes and is answered.
  for (size_t i = half; i < requests.size(); ++i) ASSERT_TRUE(writer->Write(requests[i]));
  writer->WritesDone();
  const grpc::Status status = writer->Finish();
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(report.clip_id(), "in-flight");
  EXPECT_EQ(child->WaitExit(std::chrono::seconds(30)), 0) << child->Log();
  const std::string log = child->Log();
  EXPECT_NE(log.find("shutdown signal=SIGTERM"), std::string::npos) << log;
  EXPECT_NE(log.find("clip=in-flight"), std::string::npos) << log;
}

TEST_F(ServerLifecycle, PastTheGraceTheCallIsCancelledAndTheExitIsStillZero) {
  auto child = Start({"--shutdown-grace-ms", "300", "--stream-idle-timeout-ms", "0"});
  ASSERT_NE(child, nullptr);
  auto stub = MakeStub(child->port());
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  pb::AnalyzeEmotionResponse report;
  auto writer = stub->AnalyzeEmotion(&context, &report);  // opens, never finishes
  ASSERT_EQ(ProbeHealth(Connect(child->port()), server::ServiceName()), 1);
  const auto start = std::chrono::steady_clock::now();
  child->Signal(SIGTERM);
  EXPECT_EQ(child->WaitExit(std::chrono::seconds(30)), 0) << child->Log();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
  EXPECT_FALSE(writer->Finish().ok());
}

TEST_F(ServerLifecycle, SigintAlsoExitsZero) {
  auto child = Start({});
  ASSERT_NE(child, nullptr);
  child->Signal(SIGINT);
  EXPECT_EQ(child->WaitExit(std::chrono::seconds(30)), 0) << child->Log();
  EXPECT_NE(child->Log().find("shutdown signal=SIGINT"), std::string::npos);
}

TEST_F(ServerLifecycle, SighupRefusesGarbageKeepsServingThenSwapsInAValidBundle) {
  CIRCUMPLEX_REQUIRE_DATA();
  auto child = Start({"--metrics-port", "0", "--metrics-host", "127.0.0.1"});
  ASSERT_NE(child, nullptr);
  auto stub = MakeStub(child->port());
  const std::string old_hash = BundleHash(*stub);
  ASSERT_EQ(old_hash, FormatHash(Fnv1a64(ReadWholeFile(bundle_))));
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  const AnalyzeOutcome before = Analyze(*stub, AnalyzeRequestsFor(raw, 32));
  ASSERT_TRUE(before.status.ok()) << before.status.error_message();

  ReplaceFile(bundle_, "this is not a bundle\n");
  child->Signal(SIGHUP);
  EXPECT_EQ(
      WaitForMetric(child->metrics_port(), "circumplex_bundle_reloads_total{result=\"failed\"}", 1),
      1);
  EXPECT_EQ(BundleHash(*stub), old_hash);
  const AnalyzeOutcome during = Analyze(*stub, AnalyzeRequestsFor(raw, 32));
  ASSERT_TRUE(during.status.ok()) << during.status.error_message();
  EXPECT_EQ(during.report.point().valence(), before.report.point().valence());
  EXPECT_EQ(ProbeHealth(Connect(child->port()), server::ServiceName()), 1);

  // A different valid bundle (the tiny hand-built model).
  const std::string tiny = SavedBundle(dir_, TinyModel(), "tiny.bundle");
  const std::string tiny_bytes = ReadWholeFile(tiny);
  ReplaceFile(bundle_, tiny_bytes);
  child->Signal(SIGHUP);
  EXPECT_EQ(
      WaitForMetric(child->metrics_port(), "circumplex_bundle_reloads_total{result=\"ok\"}", 1), 1);
  EXPECT_EQ(BundleHash(*stub), FormatHash(Fnv1a64(tiny_bytes)));
  std::string status_line;
  const std::string text = HttpGet(child->metrics_port(), "/metrics", &status_line);
  EXPECT_EQ(
      MetricValue(text, "circumplex_bundle_info{hash=\"" + FormatHash(Fnv1a64(tiny_bytes)) + "\""),
      1)
      << text;
  child->Signal(SIGTERM);
  EXPECT_EQ(child->WaitExit(std::chrono::seconds(30)), 0);
  const std::string log = child->Log();
  EXPECT_NE(log.find("reload bundle="), std::string::npos) << log;
  EXPECT_NE(log.find("result=refused"), std::string::npos) << log;
  EXPECT_NE(log.find("result=ok"), std::string::npos) << log;
}

TEST_F(ServerLifecycle, WatchReloadsWhenTheFileChanges) {
  auto child = Start({"--watch", "--watch-interval-ms", "50", "--metrics-port", "0",
                      "--metrics-host", "127.0.0.1"});
  ASSERT_NE(child, nullptr);
  auto stub = MakeStub(child->port());
  const std::string tiny_bytes = ReadWholeFile(SavedBundle(dir_, TinyModel(), "tiny.bundle"));
  if (BundleHash(*stub) == FormatHash(Fnv1a64(tiny_bytes))) {
    GTEST_SKIP() << "the test model is the tiny one: no second bundle to swap in";
  }
  ReplaceFile(bundle_, tiny_bytes);
  EXPECT_GE(
      WaitForMetric(child->metrics_port(), "circumplex_bundle_reloads_total{result=\"ok\"}", 1), 1);
  EXPECT_EQ(BundleHash(*stub), FormatHash(Fnv1a64(tiny_bytes)));
}

}  // namespace
}  // namespace circumplex::testing
