// Prometheus metrics: scraped over HTTP from a real server after some
// calls, the counts must be those calls; and the exposition format itself
// (cumulative buckets, label escaping).
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "engine/model/manifest.h"
#include "server/metrics.h"
#include "tests/server/server_child.h"
#include "tests/server/server_test_util.h"

namespace circumplex::testing {
namespace {

TEST(ServerMetrics, ScrapeCountsTheCallsMadeAndDescribesTheBundle) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string bundle = MakeTempDir("metrics") + "/model.bundle";
  ASSERT_TRUE(SaveBundle(*TestModel(), bundle).ok());
  Server::Options o = TestOptions();
  o.metrics_port = 0;
  o.metrics_host = "127.0.0.1";
  auto server = StartServer(o, /*with_model=*/false);
  ASSERT_NE(server, nullptr);
  ASSERT_TRUE(server->LoadBundle(bundle).ok());
  ASSERT_GT(server->metrics_port(), 0);
  auto stub = MakeStub(server->port());

  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  for (int i = 0; i < 2; ++i) {
    const AnalyzeOutcome ok = Analyze(*stub, AnalyzeRequestsFor(raw, 32));
    ASSERT_TRUE(ok.status.ok()) << ok.status.error_message();
  }
  auto bad = AnalyzeRequestsFor(raw, 32);
  bad[1].mutable_frames()->set_first_frame(7);
  ASSERT_EQ(Analyze(*stub, bad).status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  for (int i = 0; i < 3; ++i) {
    grpc::ClientContext context;
    pb::GetModelInfoResponse info;
    ASSERT_TRUE(stub->GetModelInfo(&context, pb::GetModelInfoRequest(), &info).ok());
  }
  pb::StylizeHeader header;
  header.set_target_word("happy");
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::minutes(10));
  const StylizeOutcome styled = RunStylize(*stub, StylizeRequestsFor(raw, 32, header), &context);
  ASSERT_TRUE(styled.status.ok()) << styled.status.error_message();
  ASSERT_EQ(styled.headers.size(), 1u);
  const int frames_out = styled.headers[0].clip().num_frames();

  // Calls are counted in OnDone, which may run just after the client has
  // its status: wait for the last one.
  for (int i = 0; i < 500 && server->metrics().RequestCount("Stylize", "OK") < 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::string status_line;
  const std::string text = HttpGet(server->metrics_port(), "/metrics", &status_line);
  ASSERT_NE(status_line.find("200"), std::string::npos) << status_line;
  auto value = [&text](const std::string& prefix) { return MetricValue(text, prefix); };
  EXPECT_EQ(value("circumplex_requests_total{method=\"AnalyzeEmotion\",code=\"OK\"}"), 2) << text;
  EXPECT_EQ(value("circumplex_requests_total{method=\"AnalyzeEmotion\",code=\"INVALID_ARGUMENT\"}"),
            1);
  EXPECT_EQ(value("circumplex_requests_total{method=\"GetModelInfo\",code=\"OK\"}"), 3);
  EXPECT_EQ(value("circumplex_requests_total{method=\"Stylize\",code=\"OK\"}"), 1);
  EXPECT_EQ(value("circumplex_request_duration_seconds_count{method=\"AnalyzeEmotion\"}"), 3);
  EXPECT_EQ(
      value("circumplex_request_duration_seconds_bucket{method=\"AnalyzeEmotion\",le=\"+Inf\"}"),
      3);
  // Stages only for calls that reached a worker.
  EXPECT_EQ(
      value("circumplex_stage_duration_seconds_count{method=\"AnalyzeEmotion\",stage=\"queue\"}"),
      2);
  EXPECT_EQ(
      value(
          "circumplex_stage_duration_seconds_count{method=\"AnalyzeEmotion\",stage=\"analysis\"}"),
      2);
  EXPECT_EQ(value("circumplex_stage_duration_seconds_count{method=\"Stylize\",stage=\"ik\"}"), 1);
  EXPECT_EQ(value("circumplex_frames_received_total{method=\"AnalyzeEmotion\"}"),
            2 * raw.num_frames);
  EXPECT_EQ(value("circumplex_frames_received_total{method=\"Stylize\"}"), raw.num_frames);
  EXPECT_EQ(value("circumplex_frames_sent_total{method=\"Stylize\"}"), frames_out);
  EXPECT_GT(frames_out, 0);
  EXPECT_EQ(value("circumplex_workers "), 2);
  EXPECT_EQ(value("circumplex_busy_workers "), 0);
  EXPECT_EQ(value("circumplex_queue_depth "), 0);
  EXPECT_EQ(value("circumplex_queue_length "), 8);
  const std::string hash = FormatHash(Fnv1a64(ReadWholeFile(bundle)));
  EXPECT_EQ(value("circumplex_bundle_info{hash=\"" + hash + "\""), 1) << text;
  EXPECT_GT(value("circumplex_bundle_load_duration_seconds "), 0);
  EXPECT_GT(value("circumplex_bundle_loaded_timestamp_seconds "), 1.6e9);
  EXPECT_EQ(value("circumplex_bundle_reloads_total{result=\"ok\"}"), 0);
  EXPECT_NE(text.find("# TYPE circumplex_request_duration_seconds histogram"), std::string::npos);

  HttpGet(server->metrics_port(), "/other", &status_line);
  EXPECT_NE(status_line.find("404"), std::string::npos) << status_line;
}

TEST(ServerMetrics, OffByDefaultAndABusyPortFailsStartUp) {
  auto off = StartServer();
  ASSERT_NE(off, nullptr);
  EXPECT_EQ(off->metrics_port(), 0);
  Server::Options o = TestOptions();
  o.metrics_port = 0;
  o.metrics_host = "127.0.0.1";
  auto first = StartServer(o);
  ASSERT_NE(first, nullptr);
  Server::Options clash = TestOptions();
  clash.metrics_port = first->metrics_port();
  clash.metrics_host = "127.0.0.1";
  auto second = Server::BuildAndStart(clash);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.status().message().find("metrics"), std::string::npos);
}

TEST(MetricsExposition, HistogramBucketsAreCumulativeAndLabelsEscaped) {
  server::Metrics metrics;
  server::RequestRecord r;
  r.method = "Analyze\"Emotion\\";
  r.code = grpc::StatusCode::OK;
  r.frames_in = 10;
  r.duration_ms = 3;  // 0.003 s: in le=0.005 and above
  r.stages = {{"queue", 0.0005}};
  metrics.ObserveRequest(r);
  r.duration_ms = 2000;  // 2 s
  metrics.ObserveRequest(r);
  const std::string text = metrics.Render(nullptr);
  const std::string m = "method=\"Analyze\\\"Emotion\\\\\"";
  EXPECT_EQ(MetricValue(text, "circumplex_requests_total{" + m + ",code=\"OK\"}"), 2) << text;
  auto bucket = [&](const std::string& le) {
    return MetricValue(text,
                       "circumplex_request_duration_seconds_bucket{" + m + ",le=\"" + le + "\"}");
  };
  EXPECT_EQ(bucket("0.0025"), 0);
  EXPECT_EQ(bucket("0.005"), 1);
  EXPECT_EQ(bucket("1"), 1);
  EXPECT_EQ(bucket("2.5"), 2);
  EXPECT_EQ(bucket("+Inf"), 2);
  EXPECT_NEAR(MetricValue(text, "circumplex_request_duration_seconds_sum{" + m + "}"), 2.003, 1e-9);
  EXPECT_EQ(MetricValue(text, "circumplex_stage_duration_seconds_count{" + m + ",stage=\"queue\"}"),
            2);
  EXPECT_EQ(MetricValue(text, "circumplex_frames_received_total{" + m + "}"), 20);
  metrics.CountReload(false);
  EXPECT_EQ(
      MetricValue(metrics.Render(nullptr), "circumplex_bundle_reloads_total{result=\"failed\"}"),
      1);
  EXPECT_EQ(server::EscapeLabelValue("a\nb"), "a\\nb");
}

}  // namespace
}  // namespace circumplex::testing
